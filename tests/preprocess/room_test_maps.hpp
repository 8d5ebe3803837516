// room_test_maps.hpp: tiny synthetic floor plans (0.05 m cells) for the room segmentation and
// room graph tests, drawn cell by cell so that the expected rooms are known exactly.
#pragma once

#include "reasonnavi/core/grid.hpp"

namespace reasonnavi::testmaps {

class Canvas {
 public:
  Canvas(int rows, int cols, CellState fill = CellState::kOccupied)
      : rows_(rows),
        cols_(cols),
        cells_(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), fill) {}

  void Set(int r0, int c0, int h, int w, CellState s) {
    for (int r = r0; r < r0 + h; ++r) {
      for (int c = c0; c < c0 + w; ++c) {
        cells_[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_) +
               static_cast<std::size_t>(c)] = s;
      }
    }
  }
  void Free(int r0, int c0, int h, int w) { Set(r0, c0, h, w, CellState::kFree); }
  void Wall(int r0, int c0, int h, int w) { Set(r0, c0, h, w, CellState::kOccupied); }
  // A walled room: the outer ring of 2 cells is wall, the inside free.
  void Room(int r0, int c0, int h, int w) {
    Wall(r0, c0, h, w);
    Free(r0 + 2, c0 + 2, h - 4, w - 4);
  }

  OccupancyGrid Grid() const {
    return OccupancyGrid{.frame = GridFrame{.rows = rows_, .cols = cols_, .resolution_m = 0.05},
                         .cells = cells_};
  }

 private:
  int rows_;
  int cols_;
  std::vector<CellState> cells_;
};

// 5 m x 10 m, split at x = 5 m by a 0.15 m wall with a 0.9 m door (rows 41..58).
inline OccupancyGrid TwoRooms() {
  Canvas c(100, 200);
  c.Free(2, 2, 96, 196);
  c.Wall(0, 99, 100, 3);
  c.Free(41, 99, 18, 3);
  return c.Grid();
}

// An L of two 3 m wide arms, 10 m long each.
inline OccupancyGrid LShape() {
  Canvas c(200, 200);
  c.Free(2, 2, 60, 196);
  c.Free(2, 2, 196, 60);
  return c.Grid();
}

// Four 3.9 m x 3.85 m rooms in a row above a 1.5 m corridor, each with a 0.9 m door.
inline OccupancyGrid CorridorWithRooms() {
  Canvas c(114, 320);
  for (int k = 0; k < 4; ++k) {
    c.Free(2, 2 + 80 * k, 78, 77);
    c.Free(80, 20 + 80 * k, 2, 18);
  }
  c.Free(82, 2, 30, 316);
  return c.Grid();
}

}  // namespace reasonnavi::testmaps
