// Approach points on another side of a detected target (see approach.hpp).
#include "reasonnavi/executor/approach.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace reasonnavi::executor {

Status Validate(const SideRetryConfig& c) {
  auto bad = [](const char* field, double value) {
    return MakeError(ErrorCode::kInvalidArgument, "SideRetryConfig.", field, " = ", value,
                     " is out of range");
  };
  if (c.max_retries < 0 || c.max_retries > 8) return bad("max_retries", c.max_retries);
  if (!std::isfinite(c.radius_m) || c.radius_m <= 0.0) return bad("radius_m", c.radius_m);
  if (!std::isfinite(c.separation_m) || c.separation_m < 0.0)
    return bad("separation_m", c.separation_m);
  return OkStatus();
}

std::optional<Point2> ApproachFromAnotherSide(const CostMap& cost, const BinaryMask& reachable,
                                              const std::vector<Point2>& surface,
                                              const std::vector<Point2>& tried,
                                              const SideRetryConfig& config) {
  const GridFrame& f = cost.frame();
  if (surface.empty() || reachable.rows != f.rows || reachable.cols != f.cols) return std::nullopt;
  Box2 box{surface.front(), surface.front()};
  for (const Point2& q : surface) {
    box.min = {std::min(box.min.x, q.x), std::min(box.min.y, q.y)};
    box.max = {std::max(box.max.x, q.x), std::max(box.max.y, q.y)};
  }
  const Cell a = f.WorldToCellUnchecked({box.min.x - config.radius_m, box.max.y + config.radius_m});
  const Cell b = f.WorldToCellUnchecked({box.max.x + config.radius_m, box.min.y - config.radius_m});
  std::optional<Point2> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int r = std::max(0, std::min(a.row, b.row));
       r <= std::min(f.rows - 1, std::max(a.row, b.row)); ++r) {
    for (int c = std::max(0, std::min(a.col, b.col));
         c <= std::min(f.cols - 1, std::max(a.col, b.col)); ++c) {
      if (reachable.at(Cell{r, c}) == 0) continue;
      const Point2 p = f.CellCenter({r, c});
      double d = std::numeric_limits<double>::infinity();
      for (const Point2& q : surface) d = std::min(d, Distance(p, q));
      if (d > config.radius_m || d >= best_d) continue;
      const bool near_tried = std::any_of(tried.begin(), tried.end(), [&](const Point2& t) {
        return Distance(p, t) <= config.separation_m;
      });
      if (near_tried) continue;
      best_d = d;
      best = p;
    }
  }
  return best;
}

}  // namespace reasonnavi::executor
