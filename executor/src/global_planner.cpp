// OMPL 1.5.2 global planner behind a pimpl (see global_planner.hpp and
// docs/reference/local_planning.md §2 for the traps avoided here: motion-check resolution,
// a cost-aware simplifier, exactSoln termination, per-query seeding).
#include "reasonnavi/executor/global_planner.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/StateCostIntegralObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/datastructures/NearestNeighborsSqrtApprox.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>

#include "reasonnavi/executor/grid_geodesic.hpp"

namespace reasonnavi::executor {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// Seeds OMPL's global seed generator once, before this module creates any OMPL object, and
// silences its INFO chatter. Per-query determinism comes from SeededSampler below.
void InitOmplOnce(std::uint64_t seed) {
  static std::once_flag once;
  std::call_once(once, [seed] {
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed == 0 ? 1 : seed));
  });
}

class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(static_cast<std::uint_fast32_t>(seed));
  }
};

class CostObjective : public ob::StateCostIntegralObjective {
 public:
  CostObjective(const ob::SpaceInformationPtr& si, const CostMap* cost)
      : ob::StateCostIntegralObjective(si, true), cost_(cost) {}
  ob::Cost stateCost(const ob::State* s) const override {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    const double c = cost_->StateCost({v->values[0], v->values[1]});
    return ob::Cost(std::isfinite(c) ? c : 1e6);
  }
  ob::Cost motionCostHeuristic(const ob::State* a, const ob::State* b) const override {
    return ob::Cost(si_->distance(a, b));
  }

 private:
  const CostMap* cost_;
};

double PathLength(const std::vector<Point2>& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += Distance(p[i - 1], p[i]);
  return l;
}

double PathCost(const CostMap& cost, const std::vector<Point2>& p) {
  double c = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) c += cost.SegmentCost(p[i - 1], p[i]);
  return c;
}

std::vector<Point2> Densify(const std::vector<Point2>& p, double step) {
  std::vector<Point2> out;
  if (p.empty()) return out;
  out.push_back(p.front());
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double len = Distance(p[i - 1], p[i]);
    const int n = std::max(1, static_cast<int>(std::ceil(len / step - 1e-9)));
    for (int k = 1; k <= n; ++k) out.push_back(p[i - 1] + (p[i] - p[i - 1]) * (double(k) / n));
  }
  return out;
}

// Deterministic cost-aware shortcutting: from each kept vertex i jump to the farthest later
// vertex within `reach_m` of path length whose straight segment is valid and no costlier than
// the path it replaces. The reach bounds the scan: scanning back from the path's end costs
// O(n) segment checks per kept vertex (seconds on a 150 m Moving AI path).
std::vector<Point2> Shortcut(const CostMap& cost, const std::vector<Point2>& in, double reach_m) {
  if (in.size() < 3) return in;
  std::vector<double> cum(in.size(), 0.0), arc(in.size(), 0.0);
  for (std::size_t i = 1; i < in.size(); ++i) {
    cum[i] = cum[i - 1] + cost.SegmentCost(in[i - 1], in[i]);
    arc[i] = arc[i - 1] + Distance(in[i - 1], in[i]);
  }
  std::vector<Point2> out{in.front()};
  std::size_t i = 0;
  std::size_t far = 0;  // The last vertex within reach of i.
  while (i + 1 < in.size()) {
    while (far + 1 < in.size() && arc[far + 1] - arc[i] <= reach_m) ++far;
    std::size_t next = i + 1;
    for (std::size_t j = far; j > i + 1; --j) {
      if (!SegmentValidTraced(cost, in[i], in[j])) continue;
      if (cost.SegmentCost(in[i], in[j]) <= cum[j] - cum[i] + 1e-9) {
        next = j;
        break;
      }
    }
    out.push_back(in[next]);
    i = next;
  }
  return out;
}

}  // namespace

Status Validate(const PlannerConfig& c) {
  auto bad = [](const char* field, double value) {
    return MakeError(ErrorCode::kInvalidArgument, "PlannerConfig.", field, " = ", value,
                     " is out of range");
  };
  if (!std::isfinite(c.time_limit_s) || c.time_limit_s <= 0.0 || c.time_limit_s > 60.0)
    return bad("time_limit_s", c.time_limit_s);
  if (!std::isfinite(c.quality_time_s) || c.quality_time_s <= 0.0 || c.quality_time_s > 60.0)
    return bad("quality_time_s", c.quality_time_s);
  if (c.max_iterations < 1) return bad("max_iterations", c.max_iterations);
  if (c.attempts < 1 || c.attempts > 64) return bad("attempts", c.attempts);
  if (!std::isfinite(c.goal_tolerance_m) || c.goal_tolerance_m <= 0.0)
    return bad("goal_tolerance_m", c.goal_tolerance_m);
  if (!std::isfinite(c.interpolation_step_m) || c.interpolation_step_m <= 0.0)
    return bad("interpolation_step_m", c.interpolation_step_m);
  if (!std::isfinite(c.motion_check_step_cells) || c.motion_check_step_cells <= 0.0 ||
      c.motion_check_step_cells > 1.0)
    return bad("motion_check_step_cells", c.motion_check_step_cells);
  if (c.shortcut_passes < 0 || c.shortcut_passes > 16)
    return bad("shortcut_passes", c.shortcut_passes);
  if (!std::isfinite(c.shortcut_spacing_m) || c.shortcut_spacing_m <= 0.0)
    return bad("shortcut_spacing_m", c.shortcut_spacing_m);
  if (std::isnan(c.shortcut_reach_m) || c.shortcut_reach_m < c.shortcut_spacing_m)
    return bad("shortcut_reach_m", c.shortcut_reach_m);
  if (!std::isfinite(c.corridor_m) || c.corridor_m <= 0.0) return bad("corridor_m", c.corridor_m);
  if (!std::isfinite(c.corridor_iterations_per_m) || c.corridor_iterations_per_m <= 0.0)
    return bad("corridor_iterations_per_m", c.corridor_iterations_per_m);
  if (std::isnan(c.max_length_excess) || c.max_length_excess < 0.0)
    return bad("max_length_excess", c.max_length_excess);
  if (c.blend_steps < 0 || c.blend_steps > 8) return bad("blend_steps", c.blend_steps);
  return OkStatus();
}

struct GlobalPlanner::Impl {
  PlannerConfig config;
  std::uint64_t query = 0;
};

GlobalPlanner::GlobalPlanner(const PlannerConfig& config) : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
}
GlobalPlanner::~GlobalPlanner() = default;
GlobalPlanner::GlobalPlanner(GlobalPlanner&&) noexcept = default;
GlobalPlanner& GlobalPlanner::operator=(GlobalPlanner&&) noexcept = default;
const PlannerConfig& GlobalPlanner::config() const { return impl_->config; }

namespace {

// A solution path ending this close to the goal already ends at it [m].
constexpr double kSamePointTolerance_m = 1e-9;

// The warm start's homotopy corridor: its cells, and RRTConnect's iteration cap inside it.
struct PlanCorridor {
  BinaryMask mask;
  int iteration_cap = 0;
};

PlanCorridor MakeCorridor(const PlannerConfig& cfg, const CostMap& cost,
                          const std::vector<Cell>& cells, double geodesic_m) {
  const double cap = std::ceil(cfg.corridor_iterations_per_m * geodesic_m);
  return PlanCorridor{
      .mask = Corridor(cost.frame(), cells, cfg.corridor_m),
      .iteration_cap = static_cast<int>(std::clamp(cap, 1.0, double(cfg.max_iterations)))};
}

// The 2-D state space over the cost map's bounds, seeded sampling, cost-map validity (and
// inside the corridor when given).
ob::SpaceInformationPtr MakeSpaceInformation(const PlannerConfig& cfg, const CostMap& cost,
                                             std::uint64_t seed, const PlanCorridor* corridor) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  const Box2 box = cost.frame().WorldBounds();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, box.min.x);
  bounds.setHigh(0, box.max.x);
  bounds.setLow(1, box.min.y);
  bounds.setHigh(1, box.max.y);
  space->setBounds(bounds);
  space->setStateSamplerAllocator([seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, seed);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const CostMap* cm = &cost;
  si->setStateValidityChecker([cm, corridor](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    const Point2 p{v->values[0], v->values[1]};
    if (!cm->IsValidAt(p)) return false;
    if (corridor == nullptr) return true;
    const Cell c = cm->frame().WorldToCellUnchecked(p);
    return cm->frame().Contains(c) && corridor->mask.at(c) != 0;
  });
  si->setStateValidityCheckingResolution(cfg.motion_check_step_cells * cost.frame().resolution_m /
                                         space->getMaximumExtent());
  si->setup();
  return si;
}

ob::ProblemDefinitionPtr MakeProblem(const PlannerConfig& cfg, const ob::SpaceInformationPtr& si,
                                     const CostMap& cost, Point2 start, Point2 goal) {
  const ob::StateSpacePtr& space = si->getStateSpace();
  ob::ScopedState<ob::RealVectorStateSpace> s(space), g(space);
  s->values[0] = start.x;
  s->values[1] = start.y;
  g->values[0] = goal.x;
  g->values[1] = goal.y;
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s, g, cfg.goal_tolerance_m);
  pdef->setOptimizationObjective(std::make_shared<CostObjective>(si, &cost));
  return pdef;
}

ob::PlannerPtr MakePlanner(PlannerKind kind, const ob::SpaceInformationPtr& si) {
  switch (kind) {
    case PlannerKind::kRrtConnect: {
      auto rrt = std::make_shared<og::RRTConnect>(si);
      rrt->setNearestNeighbors<ompl::NearestNeighborsSqrtApprox>();  // No RNG inside.
      return rrt;
    }
    case PlannerKind::kPrmStar:
      return std::make_shared<og::PRMstar>(si);
    case PlannerKind::kInformedRrtStar:
      return std::make_shared<og::InformedRRTstar>(si);
  }
  return nullptr;
}

// RRTConnect stops at the first exact solution, the time limit or `iteration_cap`; the
// asymptotically optimal planners use their whole quality budget.
ob::PlannerTerminationCondition Termination(const PlannerConfig& cfg,
                                            const ob::ProblemDefinitionPtr& pdef,
                                            const ob::PlannerTerminationCondition& iteration_cap) {
  switch (cfg.kind) {
    case PlannerKind::kRrtConnect:
      if (cfg.warm_start) {  // No clock: the warm start already guarantees a path.
        return ob::plannerOrTerminationCondition(ob::exactSolnPlannerTerminationCondition(pdef),
                                                 iteration_cap);
      }
      return ob::plannerOrTerminationCondition(
          ob::plannerOrTerminationCondition(ob::timedPlannerTerminationCondition(cfg.time_limit_s),
                                            ob::exactSolnPlannerTerminationCondition(pdef)),
          iteration_cap);
    case PlannerKind::kPrmStar:
    case PlannerKind::kInformedRrtStar:
      return ob::timedPlannerTerminationCondition(cfg.quality_time_s);
  }
  return ob::plannerAlwaysTerminatingCondition();
}

// The solution's states, ending exactly at `goal`.
std::vector<Point2> SolutionPoints(const ob::ProblemDefinitionPtr& pdef, Point2 goal) {
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  std::vector<Point2> pts;
  for (std::size_t i = 0; i < path->getStateCount(); ++i) {
    const auto* v =
        path->getState(static_cast<unsigned int>(i))->as<ob::RealVectorStateSpace::StateType>();
    pts.push_back({v->values[0], v->values[1]});
  }
  if (pts.empty() || Distance(pts.back(), goal) > kSamePointTolerance_m) pts.push_back(goal);
  return pts;
}

PlanResult SolvedPlan(const PlannerConfig& cfg, const CostMap& cost, std::vector<Point2> pts) {
  if (cfg.simplify) {
    for (int pass = 0; pass < cfg.shortcut_passes; ++pass) {
      pts = Shortcut(cost, Densify(pts, cfg.shortcut_spacing_m), cfg.shortcut_reach_m);
    }
  }
  PlanResult result;
  result.path = Densify(pts, cfg.interpolation_step_m);
  result.length_m = PathLength(result.path);
  result.cost = PathCost(cost, result.path);
  result.status = PlanStatus::kSolved;
  return result;
}

Result<PlanResult> PlanOnce(const PlannerConfig& cfg, const CostMap& cost, Point2 start,
                            Point2 goal, std::uint64_t seed, const PlanCorridor* corridor) {
  PlanResult result;
  if (!cost.IsValidAt(start)) {
    result.status = PlanStatus::kStartInvalid;
    return result;
  }
  if (!cost.IsValidAt(goal)) {
    result.status = PlanStatus::kGoalInvalid;
    return result;
  }
  InitOmplOnce(cfg.random_seed);
  try {
    // Construction order matters: OMPL seeds each new RNG from a global sequence.
    const ob::SpaceInformationPtr si = MakeSpaceInformation(cfg, cost, seed, corridor);
    const ob::ProblemDefinitionPtr pdef = MakeProblem(cfg, si, cost, start, goal);
    const ob::PlannerPtr planner = MakePlanner(cfg.kind, si);
    ob::IterationTerminationCondition iterations(static_cast<unsigned int>(
        corridor != nullptr ? corridor->iteration_cap : cfg.max_iterations));
    const ob::PlannerTerminationCondition ptc = Termination(cfg, pdef, iterations);
    planner->setProblemDefinition(pdef);
    planner->setup();
    const ob::PlannerStatus status = planner->solve(ptc);
    const int used = static_cast<int>(iterations.getTimesCalled());
    if (status != ob::PlannerStatus::EXACT_SOLUTION) {
      result.status = PlanStatus::kNoPath;
      result.iterations = used;
      return result;
    }
    result = SolvedPlan(cfg, cost, SolutionPoints(pdef, goal));
    result.iterations = used;
    return result;
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::kInternal, "OMPL planning failed: ", e.what());
  }
}

// The warm start: the cheapest shortcut grid geodesic no longer than the length bound, and
// its cells (the corridor's spine).
struct WarmStartPlan {
  PlanResult plan;
  std::vector<Cell> cells;
  double geodesic_length_m = 0.0;  // Of the geodesic's polyline, before shortcutting [m].
  double length_bound_m = std::numeric_limits<double>::infinity();
};

// A grid geodesic's polyline, shortcut like an RRTConnect path.
WarmStartPlan CandidateOf(const PlannerConfig& cfg, const CostMap& cost, Point2 start, Point2 goal,
                          GridGeodesic g) {
  std::vector<Point2> polyline = GeodesicPolyline(cost.frame(), g.cells, start, goal);
  const double polyline_m = PathLength(polyline);
  WarmStartPlan w{.plan = SolvedPlan(cfg, cost, std::move(polyline)),
                  .cells = std::move(g.cells),
                  .geodesic_length_m = polyline_m};
  w.plan.warm_start_won = true;
  return w;
}

// The geodesic blended by `cost_share` (grid_geodesic.hpp) as a candidate.
std::optional<WarmStartPlan> BlendedCandidate(const PlannerConfig& cfg, const CostMap& cost,
                                              Point2 start, Point2 goal, double cost_share) {
  std::optional<GridGeodesic> g = ShortestBlendedGridPath(cost, start, goal, cost_share);
  if (!g) return std::nullopt;
  return CandidateOf(cfg, cost, start, goal, std::move(*g));
}

// The cost geodesic (cost_share 1) if its shortcut path is within the bound (the shortest
// geodesic's polyline length x (1 + max_length_excess)), else a bisection over cost_share
// between 0 (within the bound but hugging walls) and 1: each step keeps the side that fits,
// and the cheapest fitting candidate wins. The shortest geodesic itself is shortcut only when
// nothing else fits.
std::optional<WarmStartPlan> WarmStart(const PlannerConfig& cfg, const CostMap& cost, Point2 start,
                                       Point2 goal) {
  std::optional<WarmStartPlan> best = BlendedCandidate(cfg, cost, start, goal, 1.0);
  if (!best || !std::isfinite(cfg.max_length_excess)) return best;
  std::optional<GridGeodesic> shortest = ShortestBlendedGridPath(cost, start, goal, 0.0);
  if (!shortest) return best;
  const double bound = (1.0 + cfg.max_length_excess) *
                       PathLength(GeodesicPolyline(cost.frame(), shortest->cells, start, goal));
  auto fits = [bound](const WarmStartPlan& w) { return w.plan.length_m <= bound; };
  if (fits(*best)) {
    best->length_bound_m = bound;
    return best;
  }
  std::optional<WarmStartPlan> chosen;
  double lo = 0.0, hi = 1.0;
  for (int step = 0; step < cfg.blend_steps; ++step) {
    const double mid = 0.5 * (lo + hi);
    std::optional<WarmStartPlan> w = BlendedCandidate(cfg, cost, start, goal, mid);
    if (w && fits(*w)) {
      lo = mid;
      if (!chosen || w->plan.cost < chosen->plan.cost) chosen = std::move(w);
    } else {
      hi = mid;
    }
  }
  if (!chosen) chosen = CandidateOf(cfg, cost, start, goal, std::move(*shortest));
  chosen->length_bound_m = bound;
  return chosen;
}

}  // namespace

Result<PlanResult> GlobalPlanner::Plan(const CostMap& cost, Point2 start, Point2 goal) {
  const PlannerConfig& cfg = impl_->config;
  RN_RETURN_IF_ERROR(Validate(cfg));
  const bool rrt = cfg.kind == PlannerKind::kRrtConnect;
  ++impl_->query;
  std::optional<PlanResult> best;
  PlanCorridor corridor;
  double length_bound_m = std::numeric_limits<double>::infinity();
  if (rrt && cfg.warm_start && cost.IsValidAt(start) && cost.IsValidAt(goal)) {
    std::optional<WarmStartPlan> warm = WarmStart(cfg, cost, start, goal);
    if (!warm) return PlanResult{};  // Not connected on the grid: no path.
    corridor = MakeCorridor(cfg, cost, warm->cells, warm->geodesic_length_m);
    length_bound_m = warm->length_bound_m;
    best = std::move(warm->plan);
  }
  const PlanCorridor* in_corridor = corridor.mask.rows > 0 ? &corridor : nullptr;
  const int attempts = rrt ? cfg.attempts : 1;
  int iterations = 0;
  for (int i = 0; i < attempts; ++i) {
    RN_ASSIGN_OR_RETURN(PlanResult r,
                        PlanOnce(cfg, cost, start, goal,
                                 cfg.random_seed + static_cast<std::uint64_t>(i), in_corridor));
    iterations += r.iterations;
    if (r.status == PlanStatus::kStartInvalid || r.status == PlanStatus::kGoalInvalid) return r;
    if (r.status == PlanStatus::kSolved && r.length_m <= length_bound_m &&
        (!best || r.cost < best->cost))
      best = std::move(r);
  }
  PlanResult out = best ? std::move(*best) : PlanResult{};
  out.iterations = iterations;
  return out;
}

}  // namespace reasonnavi::executor
