// reasonnavi/executor/global_planner.hpp
//
// Global path on a CostMap with OMPL 1.5.2 (behind a private implementation): a point robot in
// RealVectorStateSpace(2) over the map bounds, validity from the distance field, a
// state-cost-integral objective (length + inflation penalty), motion checks every half cell.
// Default: the cost-weighted 8-connected grid geodesic (grid_geodesic.hpp) fixes the homotopy
// class, unless its shortcut path is longer than (1 + max_length_excess) x the shortest
// 8-connected path: then a bisection over the geodesic's cost share (blend_steps A* runs) finds
// the clearance that still fits, down to the shortest path itself. RRTConnect plans inside a
// corridor around the chosen geodesic (its states kept within corridor_m of its cells, at most
// corridor_iterations_per_m iterations per metre of it), then our own deterministic cost-aware
// shortcutting (OMPL's SimpleSetup simplifier shortcuts by length and draws random numbers). The
// shortcut geodesic itself (the warm start) competes with the RRTConnect attempts; the cheapest
// path within the length bound wins. Without the warm start, RRTConnect's homotopy class is
// arbitrary (it may pick the far door). Quality mode: PRM* or informed RRT* with a time budget
// (anytime; not deterministic).
//
// Determinism: the default mode seeds its sampler per query from `random_seed`, uses an
// RNG-free nearest-neighbour structure and (with the warm start) stops RRTConnect by its
// iteration cap, never by the clock, so the same map, start, goal and config give the same
// path. Without the warm start that holds as long as a solution is found before the wall-clock
// safety limit.
//
// Example:
//   GlobalPlanner planner;  // default config
//   RN_ASSIGN_OR_RETURN(PlanResult plan, planner.Plan(cost_map, start, goal));
//   if (plan.status == PlanStatus::kSolved) Follow(plan.path);
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/cost_map.hpp"

namespace reasonnavi::executor {

enum class PlannerKind : std::uint8_t { kRrtConnect, kPrmStar, kInformedRrtStar };

struct PlannerConfig {
  PlannerKind kind = PlannerKind::kRrtConnect;
  double time_limit_s = 0.2;    // Wall-clock safety limit (RRTConnect without warm start) [s].
  double quality_time_s = 0.1;  // Budget of PRM* / informed RRT* [s].
  int max_iterations = 20000;   // RRTConnect iteration cap (deterministic termination).
  // With the warm start, RRTConnect's cap is also this many iterations per metre of the
  // geodesic: in a long corridor RRTConnect grows slowly and rarely beats the warm start.
  double corridor_iterations_per_m = 50.0;
  std::uint64_t random_seed = 1;
  // RRTConnect runs this many times (seeds random_seed + i) and the cheapest simplified path
  // wins.
  int attempts = 2;
  // Geodesic warm start and corridor (RRTConnect only). Off: free RRTConnect, as before.
  bool warm_start = true;
  double corridor_m = 0.6;  // RRTConnect's states stay this close to the geodesic [m].
  // Length bound (warm start only): no path longer than (1 + this) x the shortest 8-connected
  // path (its polyline) is returned; within it the cheapest wins. +infinity: no bound.
  double max_length_excess = 0.05;
  // Bisection steps over the geodesic's cost share when the cost geodesic is too long.
  int blend_steps = 2;
  double goal_tolerance_m = 0.05;
  bool simplify = true;              // Cost-aware shortcutting.
  int shortcut_passes = 2;           // Densify-then-shortcut passes when simplifying.
  double shortcut_spacing_m = 0.25;  // Densification before each shortcut pass [m].
  // A shortcut replaces at most this much path length [m] (>= shortcut_spacing_m; +infinity:
  // unbounded). Bounds the shortcut's cost on long paths: O(n x reach / spacing) checks.
  double shortcut_reach_m = 20.0;
  // Motion validity is checked every this many cost-map cells along a motion [cells].
  double motion_check_step_cells = 0.5;
  double interpolation_step_m = 0.05;  // Output path spacing [m].
};

// Errors: kInvalidArgument naming the field.
Status Validate(const PlannerConfig& config);

enum class PlanStatus : std::uint8_t {
  kSolved,
  kStartInvalid,  // The start is not a valid state (relocate it first).
  kGoalInvalid,
  kNoPath,  // No solution within the budget.
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;
  std::vector<Point2> path;  // Start to goal, world [m], ~interpolation_step_m apart.
  double cost = 0.0;         // Objective cost of `path` (length weighted by state cost).
  double length_m = 0.0;
  int iterations = 0;           // Planner iterations used (0 if unknown).
  bool warm_start_won = false;  // The shortcut geodesic beat every RRTConnect attempt.
};

// Not thread-safe; one instance per thread.
class GlobalPlanner {
 public:
  explicit GlobalPlanner(const PlannerConfig& config = {});
  ~GlobalPlanner();
  GlobalPlanner(GlobalPlanner&&) noexcept;
  GlobalPlanner& operator=(GlobalPlanner&&) noexcept;

  // Errors: kInvalidArgument (bad config); kInternal if OMPL throws. Planning failures are a
  // PlanStatus, not an error.
  Result<PlanResult> Plan(const CostMap& cost, Point2 start, Point2 goal);
  const PlannerConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reasonnavi::executor
