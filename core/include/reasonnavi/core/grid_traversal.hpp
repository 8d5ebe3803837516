// reasonnavi/core/grid_traversal.hpp
//
// The one grid segment walk: the cells a straight segment between two world points crosses on a
// `GridFrame`, in order from the start point's cell to the end point's cell.
//
// Semantics (half-open supercover): a cell is visited exactly when some point of the closed
// segment lies in it under `GridFrame::WorldToCellUnchecked`'s convention (cell m covers
// [origin + m*res, origin + (m+1)*res) on each map axis). So every cell the segment passes
// through is visited, a cell the segment only grazes at its lower/left border is visited, and
// where the segment passes exactly through a cell corner the cell owning the corner point is
// visited too. A zero-length segment visits one cell; a segment with a non-finite end visits none.
// Cells may lie outside the frame (the walk only converts coordinates); the visitor decides what to
// do with them.
//
// Example:
//   bool clear = TraverseSegment(frame, a, b, [&](const CellSpan& s) {
//     return frame.Contains(s.cell) && grid.at(s.cell) == CellState::kFree;  // false: stop.
//   });
#pragma once

#include <optional>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"

namespace reasonnavi {

// One visited cell and the part of the segment inside it, as segment parameters
// t_enter <= t_exit in [0, 1] (the point a + (b - a) * t). On an exact corner crossing the
// corner's own cell has t_enter == t_exit.
struct CellSpan {
  Cell cell;
  double t_enter = 0.0;
  double t_exit = 0.0;
};

// The walk's state, one cell at a time (TraverseSegment wraps it; use this where a loop reads
// better than a callback).
class SegmentCells {
 public:
  SegmentCells(const GridFrame& frame, Point2 a, Point2 b);
  // The next cell; nullopt once the end point's cell has been returned.
  std::optional<CellSpan> Next();

 private:
  int rows_ = 0;
  int col_ = 0, my_ = 0;                       // Current cell; my_ counts map rows from the bottom.
  int end_col_ = 0, end_my_ = 0;               // The end point's cell.
  int step_col_ = 0, step_my_ = 0;             // -1, 0 or +1 per axis.
  double t_next_col_ = 0.0, t_next_my_ = 0.0;  // t of the next border crossing per axis.
  double t_delta_col_ = 0.0, t_delta_my_ = 0.0;  // t between two borders per axis.
  double t_ = 0.0;                               // t where the current cell is entered.
  bool done_ = false;
};

// Calls `visit(const CellSpan&)` for each cell in order; `visit` returns false to stop early.
// Returns true when every cell was visited (the visitor never stopped the walk).
template <typename Visit>
bool TraverseSegment(const GridFrame& frame, Point2 a, Point2 b, Visit&& visit) {
  SegmentCells cells(frame, a, b);
  while (const std::optional<CellSpan> span = cells.Next()) {
    if (!visit(*span)) return false;
  }
  return true;
}

}  // namespace reasonnavi
