// reasonnavi/executor/path_tracker.hpp
//
// Continuous control (ControlMode::kContinuous): a regulated pure pursuit tracker on the global
// path (after Nav2's RegulatedPurePursuitController) with VFH* as its safety layer, for a base
// that takes a unicycle command every control period.
//
// Per period: the carrot is the first path point at least the lookahead L away from the robot
// (L = |v| * lookahead_time, clamped to [min, max]; the path end when closer), moved on along
// the path past points that are not valid (a stale path through a new obstacle). If the carrot's
// bearing exceeds rotate_to_heading_min_angle, rotate in place towards it. Otherwise pure
// pursuit: curvature k = 2 y / L^2 (carrot in the robot frame), speed regulated down on tight
// curves (radius below regulated_min_radius), near obstacles (clearance beyond the robot radius
// below cost_scaling_dist) and near the path end (approach_scaling_dist), w = v k. The command is
// then limited in speed, angular rate and (frame to frame) acceleration. Safety: the commanded
// arc, held for collision_horizon_s, must stay valid in the cost map (a rotation in place: the
// straight line towards what it turns to); if not, VFH* picks a free
// heading towards the carrot and the tracker steers there; if VFH* finds none or that arc is not
// valid either, the base brakes (as hard as the limits allow) and turns towards the carrot.
//
// Example:
//   PathTracker tracker(config.tracker, config.vfh);
//   TrackCommand c = tracker.Track(pose, remaining_path, map, cost);
//   base.Send(c.velocity);
#pragma once

#include <string_view>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/cost_map.hpp"
#include "reasonnavi/executor/occupancy_map.hpp"
#include "reasonnavi/executor/vfh_star.hpp"

namespace reasonnavi::executor {

// Defaults: Nav2 RPP's (desired_linear_vel 0.5, lookahead 0.3-0.9 at 1.5 s, rotate above
// 0.785 rad, regulated radius 0.9 m, min speed 0.25, approach 0.6 m / 0.05 m/s), with the
// period and angular rate chosen so that one period covers one Habitat action (0.25 m, 30 deg).
struct PathTrackerConfig {
  double control_period_s = 0.5;          // Must equal the base's period [s].
  double max_linear_mps = 0.5;            // [m/s]
  double max_angular_radps = 1.05;        // [rad/s]
  double max_linear_accel_mps2 = 1.0;     // [m/s^2]
  double max_angular_accel_radps2 = 3.2;  // [rad/s^2]
  double lookahead_time_s = 1.5;          // L = |v| * this [s].
  double min_lookahead_m = 0.3;           // [m]
  double max_lookahead_m = 0.9;           // [m]
  double rotate_to_heading_min_angle_rad = 0.785;
  double regulated_min_radius_m = 0.9;    // Below this turning radius speed scales down [m].
  double regulated_min_speed_mps = 0.25;  // Floor of curvature/obstacle regulation [m/s].
  double cost_scaling_dist_m = 0.3;       // Clearance beyond the radius that slows [m].
  double cost_scaling_gain = 1.0;
  double approach_scaling_dist_m = 0.6;   // Slow down within this of the path end [m].
  double min_approach_linear_mps = 0.05;  // [m/s]
  double collision_horizon_s = 1.0;       // The commanded arc must be valid this long [s].
  double arc_sample_m = 0.05;             // Arc collision-check spacing [m].
};

// Errors: kInvalidArgument naming the field (e.g. "tracker.max_linear_mps").
Status Validate(const PathTrackerConfig& config);

enum class TrackMode : std::uint8_t {
  kPursuit,   // Regulated pure pursuit.
  kRotate,    // Rotate to heading (the carrot is too far off the bow).
  kVfh,       // The pursuit arc was blocked; steering to VFH*'s heading.
  kBlocked,   // No valid arc: braking, turning towards the carrot.
  kTurn,      // A commanded turn in place (Turn).
  kStraight,  // A commanded straight move (Straight).
  kStop,
};
std::string_view ToString(TrackMode mode);

struct TrackCommand {
  VelocityCommand velocity;
  TrackMode mode = TrackMode::kStop;
  Point2 carrot;  // World [m] (kPursuit, kRotate, kVfh, kBlocked).
};

// Keeps the previous command (for the acceleration limits) and VFH*'s state. Not thread-safe;
// one per episode.
class PathTracker {
 public:
  // `config` must pass Validate.
  PathTracker(const PathTrackerConfig& config, const VfhConfig& vfh);

  // Tracks `path` (world [m], at least one point; its last point is the goal) from `pose`.
  // `relax_m` relaxes the cost map's validity like the planner's.
  TrackCommand Track(const Pose2& pose, const std::vector<Point2>& path, const OccupancyMap& map,
                     const CostMap& cost, double relax_m = 0.0);
  // A turn in place by `angle_rad` within one period (rate- and acceleration-limited).
  TrackCommand Turn(double angle_rad);
  // A straight move of `distance_m` within one period; brakes if the arc is not valid.
  TrackCommand Straight(double distance_m, const Pose2& pose, const CostMap& cost,
                        double relax_m = 0.0);
  // Zero velocity (a terminal stop: the base brakes at its own limit).
  TrackCommand Stop();

  const VelocityCommand& last() const { return last_; }
  const PathTrackerConfig& config() const { return config_; }

 private:
  VelocityCommand Limit(VelocityCommand wanted) const;
  VelocityCommand Brake(double angular_radps) const;
  bool ArcValid(const Pose2& pose, const VelocityCommand& v, const CostMap& cost,
                double relax_m) const;
  bool Safe(const Pose2& pose, const VelocityCommand& v, Point2 aim, const CostMap& cost,
            double relax_m) const;
  VelocityCommand Pursue(const Pose2& pose, Point2 carrot, double remaining_m,
                         const CostMap& cost) const;
  TrackCommand Emit(TrackCommand c);

  PathTrackerConfig config_;
  VfhStar vfh_;
  VelocityCommand last_;
};

}  // namespace reasonnavi::executor
