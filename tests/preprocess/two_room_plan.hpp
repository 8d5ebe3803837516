// two_room_plan.hpp: a tiny synthetic floor plan shared by the pipeline tests.
#pragma once

#include "reasonnavi/core/site.hpp"

namespace reasonnavi::preprocess {

// 8 m x 5 m at 0.05 m with 0.1 m walls: two rooms joined by a 0.9 m door; "KITCHEN" label.
inline FloorPlan TwoRoomPlan() {
  FloorPlan plan;
  const int rows = 100, cols = 160;
  plan.grid.frame = GridFrame{.rows = rows, .cols = cols, .resolution_m = 0.05, .origin = {0, 0}};
  plan.grid.cells.assign(plan.grid.frame.size(), CellState::kFree);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const bool outer = r < 2 || c < 2 || r >= rows - 2 || c >= cols - 2;
      const bool inner = (c == 80 || c == 81) && !(r >= 41 && r < 59);
      if (outer || inner) plan.grid.cells[plan.grid.frame.Index({r, c})] = CellState::kOccupied;
    }
  }
  plan.labels = {TextLabel{.text = "KITCHEN", .position = {2.0, 2.5}, .height_m = 0.2}};
  plan.source_kind = MapSourceKind::kImage;
  plan.source_path = "synthetic.png";
  return plan;
}

}  // namespace reasonnavi::preprocess
