#include "reasonnavi/core/grid.hpp"

#include <cmath>

namespace reasonnavi {

Point2 GridFrame::CellCenter(Cell cell) const {
  return {.x = origin.x + (cell.col + 0.5) * resolution_m,
          .y = origin.y + (rows - cell.row - 0.5) * resolution_m};
}

// As nav2_costmap_2d worldToMap: map cell (mx, my) covers [origin + m*res, origin + (m+1)*res)
// with my counted from the bottom; image row = rows - 1 - my.
Cell GridFrame::WorldToCellUnchecked(Point2 world) const {
  const double mx = std::floor((world.x - origin.x) / resolution_m);
  const double my = std::floor((world.y - origin.y) / resolution_m);
  return {.row = rows - 1 - static_cast<int>(my), .col = static_cast<int>(mx)};
}

std::optional<Cell> GridFrame::WorldToCell(Point2 world) const {
  if (!std::isfinite(world.x) || !std::isfinite(world.y)) return std::nullopt;
  const double mx = std::floor((world.x - origin.x) / resolution_m);
  const double my = std::floor((world.y - origin.y) / resolution_m);
  if (mx < 0.0 || my < 0.0 || mx >= cols || my >= rows) return std::nullopt;
  return Cell{.row = rows - 1 - static_cast<int>(my), .col = static_cast<int>(mx)};
}

Point2 GridFrame::WorldToImage(Point2 world) const {
  return {.x = (world.x - origin.x) / resolution_m,
          .y = rows - (world.y - origin.y) / resolution_m};
}

Point2 GridFrame::ImageToWorld(Point2 image) const {
  return {.x = origin.x + image.x * resolution_m, .y = origin.y + (rows - image.y) * resolution_m};
}

Affine2 GridFrame::ImageToWorldTransform() const {
  return Affine2{.m00 = resolution_m,
                 .m01 = 0.0,
                 .m02 = origin.x,
                 .m10 = 0.0,
                 .m11 = -resolution_m,
                 .m12 = origin.y + rows * resolution_m};
}

Box2 GridFrame::WorldBounds() const {
  return {.min = origin, .max = {.x = origin.x + width_m(), .y = origin.y + height_m()}};
}

Status Validate(const GridFrame& frame) {
  if (frame.rows <= 0)
    return MakeError(ErrorCode::kInvalidArgument, "GridFrame.rows must be > 0, got ", frame.rows);
  if (frame.cols <= 0)
    return MakeError(ErrorCode::kInvalidArgument, "GridFrame.cols must be > 0, got ", frame.cols);
  if (!std::isfinite(frame.resolution_m) || frame.resolution_m <= 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "GridFrame.resolution_m must be a positive number, got ", frame.resolution_m);
  }
  if (!std::isfinite(frame.origin.x) || !std::isfinite(frame.origin.y)) {
    return MakeError(ErrorCode::kInvalidArgument, "GridFrame.origin must be finite");
  }
  return OkStatus();
}

Status Validate(const OccupancyGrid& grid) {
  RN_RETURN_IF_ERROR(Validate(grid.frame));
  if (grid.cells.size() != grid.frame.size()) {
    return MakeError(ErrorCode::kInvalidArgument, "OccupancyGrid has ", grid.cells.size(),
                     " cells but its frame is ", grid.frame.rows, "x", grid.frame.cols);
  }
  return OkStatus();
}

}  // namespace reasonnavi
