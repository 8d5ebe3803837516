// Line-of-sight path following with a quantised action set (see path_smoothing.hpp).
#include "reasonnavi/executor/path_smoothing.hpp"

#include <cmath>

namespace reasonnavi::executor {
namespace {

constexpr double kAngleEps = 1e-6;  // [rad]

Error Bad(const char* field, double value) {
  return MakeError(ErrorCode::kInvalidArgument, "SmoothingConfig.", field, " = ", value,
                   " is out of range");
}

}  // namespace

Status Validate(const SmoothingConfig& c) {
  if (!std::isfinite(c.max_lookahead_m) || c.max_lookahead_m <= 0.0)
    return Bad("max_lookahead_m", c.max_lookahead_m);
  if (!std::isfinite(c.clearance_m) || c.clearance_m < 0.0 || c.clearance_m > 1.0)
    return Bad("clearance_m", c.clearance_m);
  if (c.stride_points < 1) return Bad("stride_points", c.stride_points);
  return OkStatus();
}

std::size_t LineOfSightTarget(const CostMap& cost, const std::vector<Point2>& path,
                              std::size_t from, Point2 robot, const SmoothingConfig& config,
                              double relax_m) {
  // Negative relaxation: the sight line needs clearance_m more than the robot radius, except
  // where the robot itself stands (it may graze a wall after a collision).
  const double relax = relax_m - config.clearance_m;
  std::size_t best = from;
  double arc = 0.0;
  const auto stride = static_cast<std::size_t>(config.stride_points);
  for (std::size_t i = from + 1; i < path.size(); ++i) {
    arc += Distance(path[i - 1], path[i]);
    if (arc > config.max_lookahead_m) break;
    if ((i - from) % stride != 0 && i + 1 != path.size()) continue;
    if (!cost.SegmentValid(robot, path[i], relax) && !cost.SegmentValid(path[i], robot, relax)) {
      break;
    }
    best = i;
  }
  return best;
}

Action ActionTowards(const Pose2& pose, Point2 target, double turn_angle_rad, double forward_step_m,
                     const std::function<bool(double)>& forward_ok) {
  const Point2 p = pose.position();
  const double turn = turn_angle_rad;
  const double err = NormalizeAngle(std::atan2(target.y - p.y, target.x - p.x) - pose.yaw);
  const Action towards = err > 0.0 ? Action::kTurnLeft : Action::kTurnRight;
  if (std::abs(err) >= turn - kAngleEps) return towards;  // Facing outside the cone.
  if (Distance(p, target) <= forward_step_m) {
    // The last step: forward only if it ends nearer the target than turning would leave it.
    return std::abs(err) <= 0.5 * turn + kAngleEps && forward_ok(pose.yaw) ? Action::kMoveForward
                                                                           : towards;
  }
  const Point2 q{p.x + forward_step_m * std::cos(pose.yaw),
                 p.y + forward_step_m * std::sin(pose.yaw)};
  const double err_after = NormalizeAngle(std::atan2(target.y - q.y, target.x - q.x) - pose.yaw);
  // Still inside the cone after the step (same side, within one turn): the step costs no
  // length over the shortest staircase.
  const bool stays = std::abs(err_after) <= turn + kAngleEps && err_after * err >= 0.0;
  // Near the target no heading keeps the cone: the nearest heading moves (a turn first would
  // only be undone by the next one).
  const bool nearest = std::abs(err) <= 0.5 * turn + kAngleEps;
  if ((stays || nearest) && forward_ok(pose.yaw)) return Action::kMoveForward;
  return towards;
}

}  // namespace reasonnavi::executor
