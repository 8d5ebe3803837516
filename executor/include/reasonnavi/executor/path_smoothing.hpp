// reasonnavi/executor/path_smoothing.hpp
//
// Following a global path with the discrete action set (forward by a fixed step, turn by a fixed
// angle) at as little extra length as the action set forces:
//   - the line-of-sight target: the furthest point of the remaining path that the robot sees
//     over valid cells (with a clearance margin), so the robot drives the taut string of the
//     path instead of every wiggle a short lookahead would copy;
//   - the action towards it: with headings quantised to the turn angle, the shortest way to a
//     point at bearing b uses only the two headings h- <= b <= h+ that bracket it, and any order
//     of steps on them has the same length. So the robot keeps going forward while the target
//     stays inside the cone of its heading and the neighbouring one, and turns (a turn costs a
//     step, no length) only when the next step would leave the cone or when it faces outside.
//
// Example:
//   std::size_t t = LineOfSightTarget(cost, path, index, robot, config);
//   Action a = ActionTowards(pose, path[t], turn_rad, step_m, forward_ok);
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/cost_map.hpp"

namespace reasonnavi::executor {

struct SmoothingConfig {
  bool enabled = true;           // Off: the navigator heads for the waypoint d0 ahead, as before.
  double max_lookahead_m = 4.0;  // Path arc searched for the line-of-sight target [m].
  double clearance_m = 0.05;     // Sight lines keep this much more than the robot radius [m].
  int stride_points = 2;         // Every n-th path point is tested.
};

// Errors: kInvalidArgument naming the field.
Status Validate(const SmoothingConfig& config);

// Index (>= from) of the furthest path point within max_lookahead_m of arc past `from` such that
// the straight segments from `robot` to it and to every tested point before it are valid with
// clearance_m to spare (`relax_m` relaxes validity as in CostMap). `from` if none is visible.
// Precondition: from < path.size().
std::size_t LineOfSightTarget(const CostMap& cost, const std::vector<Point2>& path,
                              std::size_t from, Point2 robot, const SmoothingConfig& config,
                              double relax_m = 0.0);

// The action towards `target` (see the header comment) for an action set that turns by
// `turn_angle_rad` (in (0, pi/2]) and steps `forward_step_m` (> 0); `forward_ok(yaw)` says
// whether a forward step at heading `yaw` is feasible. Never kStop: at the target it still moves
// or turns.
Action ActionTowards(const Pose2& pose, Point2 target, double turn_angle_rad, double forward_step_m,
                     const std::function<bool(double)>& forward_ok);

}  // namespace reasonnavi::executor
