// Amanatides-Woo voxel traversal in map-cell units, with the tie rule of the half-open cell
// convention (see grid_traversal.hpp).
#include "reasonnavi/core/grid_traversal.hpp"

#include <cmath>
#include <limits>

namespace reasonnavi {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Axis {
  int step = 0;
  double t_next = kInf;
  double t_delta = kInf;
};

// `from`, `to` in cell units along one map axis; `cell` = floor(from).
Axis MakeAxis(double from, double to, int cell) {
  const double d = to - from;
  if (d > 0.0) return {.step = 1, .t_next = (cell + 1 - from) / d, .t_delta = 1.0 / d};
  if (d < 0.0) return {.step = -1, .t_next = (cell - from) / d, .t_delta = -1.0 / d};
  return {};
}

}  // namespace

SegmentCells::SegmentCells(const GridFrame& frame, Point2 a, Point2 b) : rows_(frame.rows) {
  if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y) ||
      !(frame.resolution_m > 0.0)) {
    done_ = true;
    return;
  }
  // The same expressions as GridFrame::WorldToCellUnchecked, so the end cells agree with it.
  const double ua = (a.x - frame.origin.x) / frame.resolution_m;
  const double wa = (a.y - frame.origin.y) / frame.resolution_m;
  const double ub = (b.x - frame.origin.x) / frame.resolution_m;
  const double wb = (b.y - frame.origin.y) / frame.resolution_m;
  col_ = static_cast<int>(std::floor(ua));
  my_ = static_cast<int>(std::floor(wa));
  end_col_ = static_cast<int>(std::floor(ub));
  end_my_ = static_cast<int>(std::floor(wb));
  const Axis x = MakeAxis(ua, ub, col_);
  const Axis y = MakeAxis(wa, wb, my_);
  step_col_ = x.step;
  step_my_ = y.step;
  t_next_col_ = x.t_next;
  t_next_my_ = y.t_next;
  t_delta_col_ = x.t_delta;
  t_delta_my_ = y.t_delta;
}

std::optional<CellSpan> SegmentCells::Next() {
  if (done_) return std::nullopt;
  CellSpan span{.cell = {.row = rows_ - 1 - my_, .col = col_}, .t_enter = t_, .t_exit = 1.0};
  if (col_ == end_col_ && my_ == end_my_) {
    done_ = true;
    return span;
  }
  // Never step past the end cell on an axis: that bounds the walk to |d col| + |d row| steps
  // whatever the rounding of the crossing parameters.
  double tc = kInf;
  double tm = kInf;
  if (col_ != end_col_) tc = t_next_col_;
  if (my_ != end_my_) tm = t_next_my_;
  bool step_col = tc < tm;
  bool step_my = tm < tc;
  if (!step_col && !step_my) {
    // Exactly through a corner. A border point belongs to the cell above/right of it, so the
    // walk moves diagonally when both axes go the same way; otherwise it first steps the axis
    // that moves up/right, and visits the corner's own cell (for an instant) on the way.
    if (step_col_ == step_my_) {
      step_col = step_my = true;
    } else {
      step_col = step_col_ > 0;
      step_my = !step_col;
    }
  }
  const double t = std::min(std::max(step_col ? tc : tm, t_), 1.0);
  span.t_exit = t;
  t_ = t;
  if (step_col) {
    col_ += step_col_;
    t_next_col_ += t_delta_col_;
  }
  if (step_my) {
    my_ += step_my_;
    t_next_my_ += t_delta_my_;
  }
  return span;
}

}  // namespace reasonnavi
