// reasonnavi/core/grid.hpp
//
// Rasters and the one place where grid cells and world metres meet: `GridFrame`, which follows
// ROS map_server. `origin` is the world position of the outer (lower-left) corner of the
// lower-left pixel; image row 0 is the top. Cell (row, col) has its centre at
//   x = origin.x + (col + 0.5) * res,   y = origin.y + (rows - row - 0.5) * res.
// Origin yaw is not supported: loaders reject a non-zero yaw. No other code converts.
//
// Example:
//   GridFrame frame{.rows = 100, .cols = 200, .resolution_m = 0.05, .origin = {-5.0, -2.5}};
//   std::optional<Cell> c = frame.WorldToCell({0.0, 0.0});   // {row 50, col 100}
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi {

struct Cell {
  int row = 0;
  int col = 0;

  auto operator<=>(const Cell&) const = default;
};

struct GridFrame {
  int rows = 0;
  int cols = 0;
  double resolution_m = 0.05;  // Cell edge [m/cell].
  Point2 origin;               // World position of the lower-left corner of the map [m].

  bool Contains(Cell cell) const {
    return cell.row >= 0 && cell.col >= 0 && cell.row < rows && cell.col < cols;
  }
  std::size_t Index(Cell cell) const {  // Row-major, row 0 at the top. Precondition: Contains.
    return static_cast<std::size_t>(cell.row) * static_cast<std::size_t>(cols) +
           static_cast<std::size_t>(cell.col);
  }
  std::size_t size() const {
    return static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  }
  double width_m() const { return cols * resolution_m; }
  double height_m() const { return rows * resolution_m; }

  Point2 CellCenter(Cell cell) const;                   // World [m]; any cell, even outside.
  std::optional<Cell> WorldToCell(Point2 world) const;  // nullopt outside the map.
  Cell WorldToCellUnchecked(Point2 world) const;        // May lie outside the map.
  // Continuous image coordinates: u = column, v = row, (0, 0) the top-left corner of the image.
  Point2 WorldToImage(Point2 world) const;
  Point2 ImageToWorld(Point2 image) const;
  Affine2 ImageToWorldTransform() const;  // The affine form of ImageToWorld.
  Box2 WorldBounds() const;

  bool operator==(const GridFrame&) const = default;
};

// Errors: kInvalidArgument naming the field (rows, cols, resolution_m, origin).
Status Validate(const GridFrame& frame);

// A row-major raster of `rows` x `cols` values; row 0 is the top (image order).
template <typename T>
struct Raster {
  int rows = 0;
  int cols = 0;
  std::vector<T> data;

  Raster() = default;
  Raster(int r, int c, T fill = T{})
      : rows(r), cols(c), data(static_cast<std::size_t>(r) * static_cast<std::size_t>(c), fill) {}

  bool Contains(Cell cell) const {
    return cell.row >= 0 && cell.col >= 0 && cell.row < rows && cell.col < cols;
  }
  T& at(Cell cell) { return data[static_cast<std::size_t>(cell.row) * cols + cell.col]; }
  const T& at(Cell cell) const {
    return data[static_cast<std::size_t>(cell.row) * cols + cell.col];
  }
  T& at(int row, int col) { return data[static_cast<std::size_t>(row) * cols + col]; }
  const T& at(int row, int col) const { return data[static_cast<std::size_t>(row) * cols + col]; }
  bool operator==(const Raster&) const = default;
};

using BinaryMask = Raster<std::uint8_t>;  // 0 or 1.
using LabelImage = Raster<std::int32_t>;  // 0 = no label; rooms use RoomId + 1.

enum class CellState : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

// The static map: what is free, wall/obstacle, or never observed. Unknown is never free.
struct OccupancyGrid {
  GridFrame frame;
  std::vector<CellState> cells;  // frame.size() values, row-major, row 0 at the top.

  CellState at(Cell cell) const { return cells[frame.Index(cell)]; }
  bool IsFree(Cell cell) const { return frame.Contains(cell) && at(cell) == CellState::kFree; }
  bool operator==(const OccupancyGrid&) const = default;
};

// Errors: kInvalidArgument if the frame is invalid or the cell count differs from the frame.
Status Validate(const OccupancyGrid& grid);

}  // namespace reasonnavi
