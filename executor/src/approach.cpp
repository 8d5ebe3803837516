// Approach points for a waypoint and on another side of a target (see approach.hpp).
#include "reasonnavi/executor/approach.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <queue>
#include <utility>

#include "reasonnavi/core/grid_traversal.hpp"

namespace reasonnavi::executor {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Error Bad(const char* type, const char* field, double value) {
  return MakeError(ErrorCode::kInvalidArgument, type, ".", field, " = ", value, " is out of range");
}

bool SameSize(const GridFrame& f, const BinaryMask& m) {
  return m.rows == f.rows && m.cols == f.cols;
}

// The straight line from the cell's centre to `point` crosses no wall cell, except the wall
// `point` lies in (entered and not left before the point).
bool SeesPast(const GridFrame& f, const BinaryMask& walls, Cell from, Point2 point) {
  bool in_wall = false;
  return TraverseSegment(f, f.CellCenter(from), point, [&](const CellSpan& span) {
    const bool wall = !f.Contains(span.cell) || walls.at(span.cell) != 0;
    if (in_wall && !wall) return false;
    in_wall = in_wall || wall;
    return true;
  });
}

// The A* of ApproachWaypoint and NearestByRoute: g = path length from the robot, key g +
// max(0, |cell - waypoint| - slack) (a consistent heuristic, and a lower bound of every route
// through the cell to a goal within `slack` of the waypoint).
class RouteSearch {
 public:
  RouteSearch(const GridFrame& f, const BinaryMask& reachable, Point2 waypoint,
              double slack_m = 0.0)
      : f_(f), reachable_(reachable), waypoint_(waypoint), slack_m_(slack_m), g_(f.size(), kInf) {}

  // Seeds the robot's cell, or (off the reachable cells) those within `radius_m` of it.
  bool Seed(Point2 robot, double radius_m) {
    const Cell c0 = f_.WorldToCellUnchecked(robot);
    if (f_.Contains(c0) && reachable_.at(c0) != 0) {
      Push(c0, 0.0);
      return true;
    }
    const int rc = static_cast<int>(std::ceil(radius_m / f_.resolution_m));
    bool any = false;
    for (int dr = -rc; dr <= rc; ++dr) {
      for (int dc = -rc; dc <= rc; ++dc) {
        const Cell c{c0.row + dr, c0.col + dc};
        if (!f_.Contains(c) || reachable_.at(c) == 0) continue;
        const double d = Distance(f_.CellCenter(c), robot);
        if (d > radius_m) continue;
        Push(c, d);
        any = true;
      }
    }
    return any;
  }

  // The next closed cell and its path length; nullopt when the open set is empty.
  std::optional<std::pair<Cell, double>> Pop() {
    while (!open_.empty()) {
      const auto [key, index] = open_.top();
      open_.pop();
      const Cell c{static_cast<int>(index / static_cast<std::size_t>(f_.cols)),
                   static_cast<int>(index % static_cast<std::size_t>(f_.cols))};
      const double g = g_[index];
      if (key > g + Heuristic(c) + 1e-9) continue;  // A stale entry.
      last_key_ = key;
      Expand(c, g);
      return std::make_pair(c, g);
    }
    return std::nullopt;
  }
  double last_key() const { return last_key_; }

 private:
  double Heuristic(Cell c) const {
    return std::max(0.0, Distance(f_.CellCenter(c), waypoint_) - slack_m_);
  }
  bool Open(Cell c) const { return f_.Contains(c) && reachable_.at(c) != 0; }
  void Push(Cell c, double g) {
    const std::size_t i = f_.Index(c);
    if (g >= g_[i]) return;
    g_[i] = g;
    open_.emplace(g + Heuristic(c), i);
  }
  void Expand(Cell c, double g) {
    const double res = f_.resolution_m;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if (dr == 0 && dc == 0) continue;
        const Cell n{c.row + dr, c.col + dc};
        if (!Open(n)) continue;
        const bool diagonal = dr != 0 && dc != 0;
        if (diagonal && (!Open({c.row + dr, c.col}) || !Open({c.row, c.col + dc}))) continue;
        Push(n, g + (diagonal ? std::numbers::sqrt2 * res : res));
      }
    }
  }

  using Entry = std::pair<double, std::size_t>;  // (key, cell index): ties by index.
  const GridFrame& f_;
  const BinaryMask& reachable_;
  Point2 waypoint_;
  double slack_m_;
  std::vector<double> g_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open_;
  double last_key_ = 0.0;
};

}  // namespace

Status Validate(const SideRetryConfig& c) {
  if (c.max_retries < 0 || c.max_retries > 8)
    return Bad("SideRetryConfig", "max_retries", c.max_retries);
  if (!std::isfinite(c.radius_m) || c.radius_m <= 0.0)
    return Bad("SideRetryConfig", "radius_m", c.radius_m);
  if (!std::isfinite(c.separation_m) || c.separation_m < 0.0)
    return Bad("SideRetryConfig", "separation_m", c.separation_m);
  return OkStatus();
}

Status Validate(const WaypointApproachConfig& c) {
  const char* type = "WaypointApproachConfig";
  if (!std::isfinite(c.radius_m) || c.radius_m <= 0.0) return Bad(type, "radius_m", c.radius_m);
  if (!std::isfinite(c.hysteresis_m) || c.hysteresis_m < 0.0)
    return Bad(type, "hysteresis_m", c.hysteresis_m);
  if (!std::isfinite(c.seed_radius_m) || c.seed_radius_m < 0.0)
    return Bad(type, "seed_radius_m", c.seed_radius_m);
  return OkStatus();
}

std::optional<Point2> ApproachWaypoint(const CostMap& cost, const BinaryMask& reachable,
                                       const BinaryMask& walls, Point2 robot, Point2 waypoint,
                                       std::optional<Point2> current,
                                       const WaypointApproachConfig& config) {
  const GridFrame& f = cost.frame();
  if (!SameSize(f, reachable) || !SameSize(f, walls)) return std::nullopt;
  RouteSearch search(f, reachable, waypoint);
  if (!search.Seed(robot, config.seed_radius_m)) return std::nullopt;
  const Cell waypoint_cell = f.WorldToCellUnchecked(waypoint);
  const Cell current_cell = f.WorldToCellUnchecked(current.value_or(waypoint));
  std::optional<Cell> best;
  double best_route = kInf;
  double waypoint_route = kInf;
  double current_route = kInf;
  // Every route through a cell popped later is at least its key: stop once none can compete.
  while (std::optional<std::pair<Cell, double>> next = search.Pop()) {
    if (search.last_key() > best_route + config.hysteresis_m) break;
    const auto [c, g] = *next;
    const double sight = Distance(f.CellCenter(c), waypoint);
    if (sight > config.radius_m || !SeesPast(f, walls, c, waypoint)) continue;
    const double route = g + sight;
    if (c == waypoint_cell) waypoint_route = g;
    if (current && c == current_cell) current_route = route;
    if (route < best_route) {
      best_route = route;
      best = c;
    }
  }
  if (!best) return std::nullopt;
  if (waypoint_route <= best_route + config.hysteresis_m) return waypoint;
  if (current_route <= best_route + config.hysteresis_m) return current;
  return f.CellCenter(*best);
}

std::optional<Point2> ApproachFromAnotherSide(const CostMap& cost, const BinaryMask& reachable,
                                              const std::vector<Point2>& surface,
                                              const std::vector<Point2>& tried,
                                              const SideRetryConfig& config) {
  const GridFrame& f = cost.frame();
  if (surface.empty() || !SameSize(f, reachable)) return std::nullopt;
  Box2 box{surface.front(), surface.front()};
  for (const Point2& q : surface) {
    box.min = {std::min(box.min.x, q.x), std::min(box.min.y, q.y)};
    box.max = {std::max(box.max.x, q.x), std::max(box.max.y, q.y)};
  }
  const Cell a = f.WorldToCellUnchecked({box.min.x - config.radius_m, box.max.y + config.radius_m});
  const Cell b = f.WorldToCellUnchecked({box.max.x + config.radius_m, box.min.y - config.radius_m});
  std::optional<Point2> best;
  double best_d = kInf;
  for (int r = std::max(0, std::min(a.row, b.row));
       r <= std::min(f.rows - 1, std::max(a.row, b.row)); ++r) {
    for (int c = std::max(0, std::min(a.col, b.col));
         c <= std::min(f.cols - 1, std::max(a.col, b.col)); ++c) {
      if (reachable.at(Cell{r, c}) == 0) continue;
      const Point2 p = f.CellCenter({r, c});
      double d = kInf;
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

std::optional<Point2> WaypointFromAnotherSide(const CostMap& cost, const BinaryMask& reachable,
                                              const BinaryMask& walls, Point2 waypoint,
                                              const std::vector<Point2>& tried,
                                              const SideRetryConfig& config) {
  const GridFrame& f = cost.frame();
  if (!SameSize(f, reachable) || !SameSize(f, walls)) return std::nullopt;
  const Cell c0 = f.WorldToCellUnchecked(waypoint);
  const int rc = static_cast<int>(std::ceil(config.radius_m / f.resolution_m));
  std::optional<Cell> best;
  double best_d = kInf;
  for (int r = std::max(0, c0.row - rc); r <= std::min(f.rows - 1, c0.row + rc); ++r) {
    for (int c = std::max(0, c0.col - rc); c <= std::min(f.cols - 1, c0.col + rc); ++c) {
      if (reachable.at(r, c) == 0) continue;
      const Point2 p = f.CellCenter({r, c});
      const double d = Distance(p, waypoint);
      if (d > config.radius_m || d >= best_d) continue;
      const bool near_tried = std::any_of(tried.begin(), tried.end(), [&](const Point2& t) {
        return Distance(p, t) <= config.separation_m;
      });
      if (near_tried || !SeesPast(f, walls, {r, c}, waypoint)) continue;
      best_d = d;
      best = Cell{r, c};
    }
  }
  if (!best) return std::nullopt;
  return f.CellCenter(*best);
}

std::optional<Point2> NearestByRoute(const CostMap& cost, const BinaryMask& reachable, Point2 robot,
                                     Point2 centre, double radius_m,
                                     const std::function<bool(Point2)>& inside,
                                     double seed_radius_m) {
  const GridFrame& f = cost.frame();
  if (!SameSize(f, reachable)) return std::nullopt;
  RouteSearch search(f, reachable, centre, radius_m);
  if (!search.Seed(robot, seed_radius_m)) return std::nullopt;
  // With a consistent heuristic the first goal cell closed has the shortest route.
  while (std::optional<std::pair<Cell, double>> next = search.Pop()) {
    const Point2 p = f.CellCenter(next->first);
    if (Distance(p, centre) <= radius_m && inside(p)) return p;
  }
  return std::nullopt;
}

}  // namespace reasonnavi::executor
