// Regulated pure pursuit with VFH* as the safety layer (path_tracker.hpp).
#include "reasonnavi/executor/path_tracker.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "camera_geometry.hpp"
#include "reasonnavi/core/unicycle.hpp"

namespace reasonnavi::executor {
namespace {

Eigen::Vector2d Vec(Point2 p) { return {p.x, p.y}; }

double Sign(double x) { return x < 0.0 ? -1.0 : 1.0; }

// Index of the path point closest to `p`.
std::size_t Closest(const std::vector<Point2>& path, Point2 p) {
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < path.size(); ++i) {
    const double d = Distance(path[i], p);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

}  // namespace

Status Validate(const PathTrackerConfig& c) {
  auto positive = [](double v, const char* field) -> Status {
    if (std::isfinite(v) && v > 0.0) return OkStatus();
    return MakeError(ErrorCode::kInvalidArgument, "tracker.", field, ": must be > 0 (got ", v, ")");
  };
  RN_RETURN_IF_ERROR(positive(c.control_period_s, "control_period_s"));
  RN_RETURN_IF_ERROR(positive(c.max_linear_mps, "max_linear_mps"));
  RN_RETURN_IF_ERROR(positive(c.max_angular_radps, "max_angular_radps"));
  RN_RETURN_IF_ERROR(positive(c.max_linear_accel_mps2, "max_linear_accel_mps2"));
  RN_RETURN_IF_ERROR(positive(c.max_angular_accel_radps2, "max_angular_accel_radps2"));
  RN_RETURN_IF_ERROR(positive(c.lookahead_time_s, "lookahead_time_s"));
  RN_RETURN_IF_ERROR(positive(c.min_lookahead_m, "min_lookahead_m"));
  RN_RETURN_IF_ERROR(
      positive(c.rotate_to_heading_min_angle_rad, "rotate_to_heading_min_angle_rad"));
  RN_RETURN_IF_ERROR(positive(c.regulated_min_radius_m, "regulated_min_radius_m"));
  RN_RETURN_IF_ERROR(positive(c.cost_scaling_dist_m, "cost_scaling_dist_m"));
  RN_RETURN_IF_ERROR(positive(c.cost_scaling_gain, "cost_scaling_gain"));
  RN_RETURN_IF_ERROR(positive(c.approach_scaling_dist_m, "approach_scaling_dist_m"));
  RN_RETURN_IF_ERROR(positive(c.collision_horizon_s, "collision_horizon_s"));
  RN_RETURN_IF_ERROR(positive(c.arc_sample_m, "arc_sample_m"));
  if (!(c.max_lookahead_m >= c.min_lookahead_m) || !std::isfinite(c.max_lookahead_m)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "tracker.max_lookahead_m: must be >= min_lookahead_m (got ", c.max_lookahead_m,
                     ")");
  }
  if (!(c.regulated_min_speed_mps >= 0.0 && c.regulated_min_speed_mps <= c.max_linear_mps)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "tracker.regulated_min_speed_mps: must be in [0, max_linear_mps] (got ",
                     c.regulated_min_speed_mps, ")");
  }
  if (!(c.min_approach_linear_mps >= 0.0 && c.min_approach_linear_mps <= c.max_linear_mps)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "tracker.min_approach_linear_mps: must be in [0, max_linear_mps] (got ",
                     c.min_approach_linear_mps, ")");
  }
  return OkStatus();
}

std::string_view ToString(TrackMode mode) {
  switch (mode) {
    case TrackMode::kPursuit:
      return "pursuit";
    case TrackMode::kRotate:
      return "rotate";
    case TrackMode::kVfh:
      return "vfh*";
    case TrackMode::kBlocked:
      return "blocked";
    case TrackMode::kTurn:
      return "turn";
    case TrackMode::kStraight:
      return "straight";
    case TrackMode::kStop:
      return "stop";
  }
  return "?";
}

PathTracker::PathTracker(const PathTrackerConfig& config, const VfhConfig& vfh)
    : config_(config), vfh_(vfh) {}

// Speed, rate and frame-to-frame acceleration limits, keeping the arc's curvature when the
// angular rate saturates.
VelocityCommand PathTracker::Limit(VelocityCommand wanted) const {
  const PathTrackerConfig& c = config_;
  const double dv = c.max_linear_accel_mps2 * c.control_period_s;
  const double dw = c.max_angular_accel_radps2 * c.control_period_s;
  const double curvature =
      wanted.linear_mps != 0.0 ? wanted.angular_radps / wanted.linear_mps : 0.0;
  VelocityCommand v;
  v.linear_mps = std::clamp(wanted.linear_mps, 0.0, c.max_linear_mps);
  v.linear_mps = std::clamp(v.linear_mps, last_.linear_mps - dv, last_.linear_mps + dv);
  v.angular_radps = wanted.linear_mps != 0.0 ? v.linear_mps * curvature : wanted.angular_radps;
  const double w_lo = std::max(-c.max_angular_radps, last_.angular_radps - dw);
  const double w_hi = std::min(c.max_angular_radps, last_.angular_radps + dw);
  if (v.angular_radps > w_hi || v.angular_radps < w_lo) {
    v.angular_radps = std::clamp(v.angular_radps, w_lo, w_hi);
    // Slow down to stay on the arc, as far as the deceleration limit allows.
    if (curvature != 0.0) {
      v.linear_mps = std::max(std::min(v.linear_mps, std::abs(v.angular_radps / curvature)),
                              std::max(0.0, last_.linear_mps - dv));
    }
  }
  return v;
}

// The hardest braking the limits allow, with a (limited) turn.
VelocityCommand PathTracker::Brake(double angular_radps) const {
  const PathTrackerConfig& c = config_;
  const double dw = c.max_angular_accel_radps2 * c.control_period_s;
  VelocityCommand v;
  v.linear_mps = std::max(0.0, last_.linear_mps - c.max_linear_accel_mps2 * c.control_period_s);
  v.angular_radps =
      std::clamp(angular_radps, std::max(-c.max_angular_radps, last_.angular_radps - dw),
                 std::min(c.max_angular_radps, last_.angular_radps + dw));
  return v;
}

// Whether holding `v` for the collision horizon keeps the robot valid. Starting inside the
// inflated band (grazing), the arc is valid if it never gets closer to an obstacle.
bool PathTracker::ArcValid(const Pose2& pose, const VelocityCommand& v, const CostMap& cost,
                           double relax_m) const {
  if (v.linear_mps <= 0.0) return true;
  const double t = std::max(config_.collision_horizon_s, config_.control_period_s);
  const int n = std::max(1, static_cast<int>(std::ceil(v.linear_mps * t / config_.arc_sample_m)));
  const bool grazing = !cost.IsValidAt(pose.position(), relax_m);
  const double start_clearance = cost.DistanceAt(pose.position());
  Point2 prev = pose.position();
  for (int i = 1; i <= n; ++i) {
    const Point2 q = IntegrateArc(pose, v.linear_mps, v.angular_radps, t * i / n).position();
    if (grazing ? cost.DistanceAt(q) < start_clearance : !cost.SegmentValid(prev, q, relax_m)) {
      return false;
    }
    prev = q;
  }
  return true;
}

// Regulated pure pursuit towards `carrot`; `remaining_m` is the path length left.
VelocityCommand PathTracker::Pursue(const Pose2& pose, Point2 carrot, double remaining_m,
                                    const CostMap& cost) const {
  const PathTrackerConfig& c = config_;
  const Eigen::Vector2d local = WorldToBase(pose) * Vec(carrot);
  const double bearing = std::atan2(local.y(), local.x());
  if (std::abs(bearing) > c.rotate_to_heading_min_angle_rad) {
    return {.linear_mps = 0.0, .angular_radps = Sign(bearing) * c.max_angular_radps};
  }
  const double l2 = std::max(local.squaredNorm(), 1e-9);
  const double curvature = 2.0 * local.y() / l2;
  double v = c.max_linear_mps;
  const double radius = std::abs(curvature) > 1e-9 ? 1.0 / std::abs(curvature) : 1e9;
  if (radius < c.regulated_min_radius_m) v *= radius / c.regulated_min_radius_m;
  const double clearance = cost.DistanceAt(pose.position()) - cost.config().robot_radius_m;
  if (clearance < c.cost_scaling_dist_m) {
    v *= std::max(0.0, c.cost_scaling_gain * clearance / c.cost_scaling_dist_m);
  }
  v = std::max(v, c.regulated_min_speed_mps);
  if (remaining_m < c.approach_scaling_dist_m) {
    v = std::max(v * remaining_m / c.approach_scaling_dist_m, c.min_approach_linear_mps);
  }
  v = std::min(v, c.max_linear_mps);
  return {.linear_mps = v, .angular_radps = v * curvature};
}

// A drive must keep its arc valid; a turn in place must face `aim` along a valid straight line
// (up to the distance driven in the horizon), or it would turn back into what blocked it.
bool PathTracker::Safe(const Pose2& pose, const VelocityCommand& v, Point2 aim, const CostMap& cost,
                       double relax_m) const {
  if (v.linear_mps > 0.0) return ArcValid(pose, v, cost, relax_m);
  const Point2 p = pose.position();
  const double reach =
      config_.max_linear_mps * std::max(config_.collision_horizon_s, config_.control_period_s);
  const double length = std::min(Distance(p, aim), reach);
  if (length <= 0.0) return true;
  const Pose2 facing{p.x, p.y, std::atan2(aim.y - p.y, aim.x - p.x)};
  const VelocityCommand probe{
      .linear_mps = length / std::max(config_.collision_horizon_s, config_.control_period_s)};
  return ArcValid(facing, probe, cost, relax_m);
}

TrackCommand PathTracker::Emit(TrackCommand c) {
  last_ = c.velocity;
  return c;
}

TrackCommand PathTracker::Track(const Pose2& pose, const std::vector<Point2>& path,
                                const OccupancyMap& map, const CostMap& cost, double relax_m) {
  if (path.empty()) return Stop();
  const PathTrackerConfig& c = config_;
  const Point2 p = pose.position();
  const double lookahead = std::clamp(std::abs(last_.linear_mps) * c.lookahead_time_s,
                                      c.min_lookahead_m, c.max_lookahead_m);
  const std::size_t start = Closest(path, p);
  std::size_t k = start;
  while (k + 1 < path.size() && Distance(path[k], p) < lookahead) ++k;
  // A stale path may cross a new obstacle: aim beyond it.
  while (k + 1 < path.size() && !cost.IsValidAt(path[k], relax_m)) ++k;
  double remaining = Distance(p, path[start]);
  for (std::size_t i = start + 1; i < path.size(); ++i) remaining += Distance(path[i - 1], path[i]);
  TrackCommand out{.mode = TrackMode::kPursuit, .carrot = path[k]};
  const VelocityCommand wanted = Pursue(pose, out.carrot, remaining, cost);
  if (wanted.linear_mps == 0.0) out.mode = TrackMode::kRotate;
  out.velocity = Limit(wanted);
  if (Safe(pose, out.velocity, out.carrot, cost, relax_m)) return Emit(out);
  // Safety layer: a free heading from VFH*, steered to like a carrot at the lookahead.
  const VfhDecision d = vfh_.Select(map, cost, pose, out.carrot, pose.yaw);
  if (d.found) {
    const Point2 aim{p.x + lookahead * std::cos(d.heading_rad),
                     p.y + lookahead * std::sin(d.heading_rad)};
    out.velocity = Limit(Pursue(pose, aim, remaining, cost));
    out.mode = TrackMode::kVfh;
    if (Safe(pose, out.velocity, aim, cost, relax_m)) return Emit(out);
  }
  const Eigen::Vector2d local = WorldToBase(pose) * Vec(out.carrot);
  out.velocity = Brake(Sign(std::atan2(local.y(), local.x())) * c.max_angular_radps);
  out.mode = TrackMode::kBlocked;
  return Emit(out);
}

TrackCommand PathTracker::Turn(double angle_rad) {
  const VelocityCommand wanted{.linear_mps = 0.0,
                               .angular_radps = angle_rad / config_.control_period_s};
  return Emit({.velocity = Limit(wanted), .mode = TrackMode::kTurn});
}

TrackCommand PathTracker::Straight(double distance_m, const Pose2& pose, const CostMap& cost,
                                   double relax_m) {
  const VelocityCommand wanted{.linear_mps = distance_m / config_.control_period_s};
  TrackCommand out{.velocity = Limit(wanted), .mode = TrackMode::kStraight};
  if (!ArcValid(pose, out.velocity, cost, relax_m)) out.velocity = Brake(0.0);
  return Emit(out);
}

TrackCommand PathTracker::Stop() { return Emit({.velocity = {}, .mode = TrackMode::kStop}); }

}  // namespace reasonnavi::executor
