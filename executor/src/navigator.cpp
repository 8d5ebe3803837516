// The Navigator state machine (see navigator.hpp).
#include "reasonnavi/executor/navigator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>

#include "reasonnavi/core/text.hpp"

namespace reasonnavi::executor {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

bool FinitePose(const Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw);
}

}  // namespace

std::string_view ToString(NavStatus s) {
  switch (s) {
    case NavStatus::kRunning:
      return "running";
    case NavStatus::kReached:
      return "reached";
    case NavStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

std::string_view ToString(FailureReason r) {
  switch (r) {
    case FailureReason::kNone:
      return "none";
    case FailureReason::kGoalUnreachable:
      return "goal_unreachable";
    case FailureReason::kTargetNotFound:
      return "target_not_found";
    case FailureReason::kNoProgress:
      return "no_progress";
    case FailureReason::kSensorFailure:
      return "sensor_failure";
    case FailureReason::kLocalizationLost:
      return "localization_lost";
    case FailureReason::kStepLimit:
      return "step_limit";
  }
  return "unknown";
}

std::string_view ToString(NavPhase p) {
  switch (p) {
    case NavPhase::kNavigate:
      return "navigate";
    case NavPhase::kVerifyApproach:
      return "verify_approach";
    case NavPhase::kVerifyScan:
      return "verify_scan";
    case NavPhase::kApproachTarget:
      return "approach_target";
    case NavPhase::kRecovery:
      return "recovery";
    case NavPhase::kDone:
      return "done";
  }
  return "unknown";
}

Status Validate(const NavigatorConfig& c) {
  RN_RETURN_IF_ERROR(Validate(c.map));
  RN_RETURN_IF_ERROR(Validate(c.cost));
  RN_RETURN_IF_ERROR(Validate(c.planner));
  RN_RETURN_IF_ERROR(Validate(c.vfh));
  auto bad = [](const char* field, double value) {
    return MakeError(ErrorCode::kInvalidArgument, "NavigatorConfig.", field, " = ", value,
                     " is out of range");
  };
  const VerificationConfig& v = c.verification;
  if (!(v.second_threshold_m >= 0.0))
    return bad("verification.second_threshold_m", v.second_threshold_m);
  if (!(v.first_threshold_m >= v.second_threshold_m))
    return bad("verification.first_threshold_m", v.first_threshold_m);
  if (!(v.success_distance_m > 0.0))
    return bad("verification.success_distance_m", v.success_distance_m);
  if (!(v.standoff_m > 0.0 && v.standoff_m < v.success_distance_m))
    return bad("verification.standoff_m", v.standoff_m);
  if (!(v.min_score >= 0.0 && v.min_score <= 1.0))
    return bad("verification.min_score", v.min_score);
  if (v.min_mask_pixels < 1) return bad("verification.min_mask_pixels", v.min_mask_pixels);
  if (v.confirmations < 1) return bad("verification.confirmations", v.confirmations);
  if (!(v.confirmation_radius_m > 0.0))
    return bad("verification.confirmation_radius_m", v.confirmation_radius_m);
  if (!(v.max_target_offset_m > 0.0))
    return bad("verification.max_target_offset_m", v.max_target_offset_m);
  const RecoveryConfig& r = c.recovery;
  if (r.progress_window_steps < 2)
    return bad("recovery.progress_window_steps", r.progress_window_steps);
  if (!(r.progress_min_m > 0.0)) return bad("recovery.progress_min_m", r.progress_min_m);
  if (!(r.clear_radius_m >= 0.0)) return bad("recovery.clear_radius_m", r.clear_radius_m);
  if (r.max_rounds < 1) return bad("recovery.max_rounds", r.max_rounds);
  if (!(r.relaxed_clearance_m >= 0.0 && r.relaxed_clearance_m < c.cost.robot_radius_m))
    return bad("recovery.relaxed_clearance_m", r.relaxed_clearance_m);
  if (r.max_bad_frames < 1) return bad("recovery.max_bad_frames", r.max_bad_frames);
  if (!(r.pose_jump_m > c.forward_step_m)) return bad("recovery.pose_jump_m", r.pose_jump_m);
  if (r.max_unreachable_replans < 1)
    return bad("recovery.max_unreachable_replans", r.max_unreachable_replans);
  if (c.replan_period_steps < 1) return bad("replan_period_steps", c.replan_period_steps);
  if (!(c.off_path_m > 0.0)) return bad("off_path_m", c.off_path_m);
  if (!(c.waypoint_lookahead_m > 0.0)) return bad("waypoint_lookahead_m", c.waypoint_lookahead_m);
  if (!(c.goal_tolerance_m > 0.0)) return bad("goal_tolerance_m", c.goal_tolerance_m);
  if (!(c.turn_angle_rad > 0.0 && c.turn_angle_rad < std::numbers::pi))
    return bad("turn_angle_rad", c.turn_angle_rad);
  if (!(c.forward_step_m > 0.0)) return bad("forward_step_m", c.forward_step_m);
  if (!(c.collision_displacement_m >= 0.0 && c.collision_displacement_m < c.forward_step_m))
    return bad("collision_displacement_m", c.collision_displacement_m);
  if (c.max_steps < 1) return bad("max_steps", c.max_steps);
  if (!(c.max_linear_mps > 0.0)) return bad("max_linear_mps", c.max_linear_mps);
  if (!(c.max_angular_radps > 0.0)) return bad("max_angular_radps", c.max_angular_radps);
  const double turns = 2.0 * std::numbers::pi / c.turn_angle_rad;
  if (std::abs(turns - std::round(turns)) > 1e-6 ||
      static_cast<int>(std::round(turns)) != c.vfh.headings) {
    return MakeError(ErrorCode::kInvalidArgument, "NavigatorConfig.vfh.headings = ", c.vfh.headings,
                     " must equal 360 degrees / turn_angle_rad (", turns, ")");
  }
  return OkStatus();
}

struct Navigator::Impl {
  NavigatorConfig config;
  OccupancyMap map;
  CostMap cost;
  std::uint64_t cost_revision = std::numeric_limits<std::uint64_t>::max();
  BinaryMask reachable;
  double reachable_relax_m = 0.0;  // The relaxation `reachable` was computed with.
  GlobalPlanner planner;
  VfhStar vfh;
  std::vector<GoalCandidate> candidates;
  std::string category;

  // Episode state.
  bool started = false;
  double heading_origin = 0.0;
  std::optional<Pose2> last_pose;
  std::optional<Action> last_action;
  NavPhase phase = NavPhase::kNavigate;
  int candidate_index = 0;
  std::optional<Point2> goal;  // Relocated goal of the current phase.
  std::vector<Point2> path;
  std::size_t path_index = 0;
  int steps_since_plan = 0;
  bool force_replan = true;
  int plan_failures = 0;
  int unreachable_count = 0;
  std::deque<Point2> history;
  int rounds_without_progress = 0;
  int total_rounds = 0;
  Point2 recovery_anchor;
  std::deque<Action> recovery_queue;
  double relax_m = 0.0;
  int collision_streak = 0;
  int bad_frames = 0;
  int scan_turns = 0;
  std::optional<Point2> target;        // Centroid of the confirmed target [m].
  std::vector<Point2> target_surface;  // Its back-projected surface points (subsampled) [m].
  bool standoff_is_approach = false;   // The goal only approaches the target (no stand-off yet).
  int out_of_reach_turns = 0;          // Re-observing turns at such an approach point.
  int detections = 0;
  std::vector<Point2> sightings;  // Back-projected detections not yet confirmed.
  bool terminal = false;
  StepResult terminal_result;

  Impl(NavigatorConfig c, OccupancyMap m, std::vector<GoalCandidate> cand, std::string cat)
      : config(std::move(c)),
        map(std::move(m)),
        planner(config.planner),
        vfh(config.vfh),
        candidates(std::move(cand)),
        category(ToLower(std::move(cat))) {}

  StepResult Step(const Observation& obs);

  StepResult Finish(StepResult r, NavStatus status, FailureReason reason, std::string message) {
    r.action = Action::kStop;
    r.status = status;
    r.reason = reason;
    r.message = std::move(message);
    r.debug.phase = NavPhase::kDone;
    if (config.continuous_control) r.velocity = VelocityCommand{};
    terminal = true;
    terminal_result = r;
    terminal_result.debug.path.clear();
    phase = NavPhase::kDone;
    return r;
  }

  void ResetNavigation() {
    path.clear();
    path_index = 0;
    force_replan = true;
    plan_failures = 0;
    unreachable_count = 0;
    out_of_reach_turns = 0;
    history.clear();
    recovery_queue.clear();
    rounds_without_progress = 0;
    relax_m = 0.0;
  }

  // Moves to the next ranked candidate if allowed. Returns false when none is left.
  bool NextCandidate(int step) {
    if (config.paper_mode) return false;
    if (candidate_index + 1 >= static_cast<int>(candidates.size())) return false;
    if (step >= config.max_steps - 2) return false;
    ++candidate_index;
    phase = NavPhase::kNavigate;
    goal.reset();
    target.reset();
    target_surface.clear();
    detections = 0;
    sightings.clear();
    scan_turns = 0;
    ResetNavigation();
    return true;
  }

  // A detection of the target category, back-projected to the world frame.
  struct Sighting {
    Point2 centroid;              // Per-axis median of the masked depth pixels [m].
    std::vector<Point2> surface;  // Up to kSurfacePoints of those pixels [m].
  };
  static constexpr std::size_t kSurfacePoints = 48;
  std::optional<Sighting> BackProject(const Observation& obs) const;
  double DistanceToTarget(Point2 p) const {
    double best = target ? Distance(p, *target) : std::numeric_limits<double>::infinity();
    for (const Point2& q : target_surface) best = std::min(best, Distance(p, q));
    return best;
  }
  std::optional<Point2> StandoffPoint(Point2 robot) const;
  // SemExp's greedy rule (turn if the heading error exceeds half a turn, else forward) with the
  // action guard of local_planning.md §1.5.1: never reverse the previous turn unless the error
  // exceeds a whole turn step, which stops left/right chattering at a 45-degree bearing.
  Action HeadingAction(const Pose2& pose, double heading) const {
    const double err = NormalizeAngle(heading - pose.yaw);
    const double half = 0.5 * config.turn_angle_rad + 1e-6;
    if (std::abs(err) <= half && ForwardFeasible(pose)) return Action::kMoveForward;
    const Action turn = err > 0.0 ? Action::kTurnLeft : Action::kTurnRight;
    const bool reverses = (turn == Action::kTurnLeft && last_action == Action::kTurnRight) ||
                          (turn == Action::kTurnRight && last_action == Action::kTurnLeft);
    if (reverses && std::abs(err) <= config.turn_angle_rad + 1e-6 && ForwardFeasible(pose)) {
      return Action::kMoveForward;
    }
    if (std::abs(err) <= half) {
      // Aligned but blocked ahead: keep turning the way we were turning.
      return last_action == Action::kTurnRight ? Action::kTurnRight : Action::kTurnLeft;
    }
    return turn;
  }
  void StartRecovery(const Pose2& pose, StepDebug& debug);
  void UpdateReachable(Point2 robot) {
    reachable = cost.ReachableMask(robot, 0.5, relax_m);
    reachable_relax_m = relax_m;
  }
  // Depth-made obstacles may close a gap the robot fits through by a few centimetres: relax the
  // clearance (kept for this candidate) and recompute the reachable cells. False if already
  // relaxed.
  bool RelaxClearanceOnce(Point2 robot) {
    if (relax_m != 0.0) return false;
    relax_m = config.recovery.relaxed_clearance_m;
    UpdateReachable(robot);
    return true;
  }
  bool ForwardFeasible(const Pose2& pose) const {
    const Point2 p = pose.position();
    const Point2 q{p.x + config.forward_step_m * std::cos(pose.yaw),
                   p.y + config.forward_step_m * std::sin(pose.yaw)};
    // Starting inside the inflated band (grazing a wall): allow moving if it does not get worse.
    if (!cost.IsValidAt(p, relax_m))
      return cost.DistanceAt(q) > cost.DistanceAt(p) &&
             cost.IsValidAt(q, config.cost.robot_radius_m * 0.5);
    return cost.SegmentValid(p, q, relax_m);
  }
  // The global path leads where the straight segment to the waypoint is blocked (door jambs,
  // furniture corners): among the reachable headings whose forward step is feasible, the one
  // that advances furthest along the path, penalised by the lateral error from it. nullopt if
  // no heading advances (VFH* takes over).
  std::optional<double> PathFollowingHeading(const Pose2& pose) const {
    if (path.size() < 2) return std::nullopt;
    const Point2 p = pose.position();
    const std::size_t end = std::min(path.size(), path_index + 80);
    auto progress = [&](Point2 q) {
      double best = -std::numeric_limits<double>::infinity();
      double arc = 0.0;
      for (std::size_t i = path_index; i < end; ++i) {
        if (i > path_index) arc += Distance(path[i - 1], path[i]);
        best = std::max(best, arc - 2.0 * Distance(q, path[i]));
      }
      return best;
    };
    const double here = progress(p);
    std::optional<double> best_heading;
    double best_score = here + 0.05;  // Must advance by at least 5 cm.
    for (int k = 0; k < config.vfh.headings; ++k) {
      const double h = NormalizeAngle(heading_origin + k * config.turn_angle_rad);
      const Pose2 probe{p.x, p.y, h};
      if (!ForwardFeasible(probe)) continue;
      const Point2 q{p.x + config.forward_step_m * std::cos(h),
                     p.y + config.forward_step_m * std::sin(h)};
      const double turns = std::abs(NormalizeAngle(h - pose.yaw)) / config.turn_angle_rad;
      const double score = progress(q) - 0.01 * turns;
      if (score > best_score) {
        best_score = score;
        best_heading = h;
      }
    }
    return best_heading;
  }
  // Drives towards `goal` with the global path and VFH*; returns the action.
  Action Drive(const Pose2& pose, Point2 goal_point, StepResult& r, int step);
};

std::optional<Navigator::Impl::Sighting> Navigator::Impl::BackProject(
    const Observation& obs) const {
  const CameraIntrinsics& k = obs.intrinsics;
  const DepthImage& d = obs.depth;
  if (d.width <= 0 || d.height <= 0 ||
      d.depth_m.size() != static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height) ||
      !(k.fx > 0.0) || !(k.fy > 0.0)) {
    return std::nullopt;
  }
  const double c = std::cos(obs.pose.yaw);
  const double s = std::sin(obs.pose.yaw);
  std::optional<Sighting> best;
  float best_score = -1.0f;
  for (const Detection& det : obs.detections) {
    if (ToLower(det.category) != category) continue;
    if (det.score < config.verification.min_score) continue;
    const int w = det.x1 - det.x0;
    const int h = det.y1 - det.y0;
    if (w <= 0 || h <= 0) continue;
    const bool has_mask =
        det.mask.size() == static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    std::vector<double> xs, ys;
    for (int v = std::max(0, det.y0); v < std::min(d.height, det.y1); ++v) {
      for (int u = std::max(0, det.x0); u < std::min(d.width, det.x1); ++u) {
        if (has_mask && det.mask[static_cast<std::size_t>(v - det.y0) * w + (u - det.x0)] == 0)
          continue;
        const double z = d.depth_m[static_cast<std::size_t>(v) * d.width + u];
        if (!std::isfinite(z) || z <= k.min_depth_m + 1e-4 || z >= k.max_depth_m - 1e-3) continue;
        const double left = -(u - k.cx) * z / k.fx;
        xs.push_back(obs.pose.x + z * c - left * s);
        ys.push_back(obs.pose.y + z * s + left * c);
      }
    }
    if (static_cast<int>(xs.size()) < config.verification.min_mask_pixels) continue;
    // Per-axis median: robust to background pixels leaking into the mask.
    auto median = [](std::vector<double>& v) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    if (det.score > best_score) {
      best_score = det.score;
      Sighting sighting;
      const std::size_t stride = std::max<std::size_t>(1, xs.size() / kSurfacePoints);
      for (std::size_t i = 0; i < xs.size(); i += stride)
        sighting.surface.push_back({xs[i], ys[i]});
      sighting.centroid = {median(xs), median(ys)};
      best = std::move(sighting);
    }
  }
  return best;
}

std::optional<Point2> Navigator::Impl::StandoffPoint(Point2 robot) const {
  // Valid, reachable cells within the stand-off radius of the object's seen surface (so within
  // success distance and not inside it); the one nearest the robot.
  const GridFrame& f = cost.frame();
  const double radius = config.verification.standoff_m;
  const Point2 object = *target;
  double extent = 0.0;
  for (const Point2& q : target_surface) extent = std::max(extent, Distance(q, object));
  const Cell c0 = f.WorldToCellUnchecked(object);
  const int rc = static_cast<int>(
      std::ceil((extent + config.verification.success_distance_m) / f.resolution_m));
  for (double limit : {radius, 0.5 * (radius + config.verification.success_distance_m)}) {
    std::optional<Point2> best;
    double best_d = std::numeric_limits<double>::infinity();
    for (int dr = -rc; dr <= rc; ++dr) {
      for (int dc = -rc; dc <= rc; ++dc) {
        const Cell c{c0.row + dr, c0.col + dc};
        if (!f.Contains(c) || reachable.rows != f.rows || reachable.at(c) == 0) continue;
        const Point2 p = f.CellCenter(c);
        if (DistanceToTarget(p) > limit) continue;
        const double d = Distance(p, robot);
        if (d < best_d) {
          best_d = d;
          best = p;
        }
      }
    }
    if (best) return best;
  }
  return std::nullopt;
}

void Navigator::Impl::StartRecovery(const Pose2& pose, StepDebug& debug) {
  const int round = total_rounds % 4;
  ++total_rounds;
  ++rounds_without_progress;
  recovery_anchor = pose.position();
  recovery_queue.clear();
  history.clear();
  force_replan = true;
  const int turns_90 =
      std::max(1, static_cast<int>(std::lround(0.5 * std::numbers::pi / config.turn_angle_rad)));
  switch (round) {
    case 0: {  // Clear stale obstacles nearby and look around.
      const int cleared = map.ClearObstacles(pose.position(), config.recovery.clear_radius_m);
      for (int i = 0; i < 4 * turns_90; ++i) recovery_queue.push_back(Action::kTurnLeft);
      debug.note = "recovery: cleared " + std::to_string(cleared) + " cells, re-observe";
      break;
    }
    case 1:  // Spin 90 degrees.
      for (int i = 0; i < turns_90; ++i) recovery_queue.push_back(Action::kTurnRight);
      debug.note = "recovery: spin 90";
      break;
    case 2:  // Turn around and back off.
      for (int i = 0; i < 2 * turns_90; ++i) recovery_queue.push_back(Action::kTurnLeft);
      recovery_queue.push_back(Action::kMoveForward);
      recovery_queue.push_back(Action::kMoveForward);
      debug.note = "recovery: turn around";
      break;
    default:  // Replan with relaxed clearance.
      relax_m = config.recovery.relaxed_clearance_m;
      debug.note = "recovery: relaxed clearance";
      break;
  }
}

Action Navigator::Impl::Drive(const Pose2& pose, Point2 goal_point, StepResult& r, int step) {
  (void)step;
  const Point2 p = pose.position();
  // Replanning triggers.
  // Must-replan triggers; the periodic replan only replaces a still-valid path when it is
  // clearly cheaper (RRTConnect's topology is arbitrary: flipping between doors would stall).
  bool replan = force_replan || path.empty();
  if (!replan && Distance(path.back(), goal_point) > 0.1) replan = true;
  if (!replan) {
    // Closest point on the remaining path (monotone progress along it).
    std::size_t best = path_index;
    double best_d = std::numeric_limits<double>::infinity();
    const std::size_t end = std::min(path.size(), path_index + 60);
    for (std::size_t i = path_index; i < end; ++i) {
      const double d = Distance(path[i], p);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    path_index = best;
    if (best_d > config.off_path_m) replan = true;
    for (std::size_t i = path_index; !replan && i < path.size(); i += 2) {
      if (!cost.IsValidAt(path[i], relax_m)) replan = true;
    }
  }
  const bool periodic = !replan && steps_since_plan >= config.replan_period_steps;
  if (replan || periodic) {
    const auto t0 = Clock::now();
    Point2 start = p;
    if (!cost.IsValidAt(start, relax_m)) {
      if (auto s = cost.RelocateIn(reachable, p, {0.5})) start = *s;
    }
    CostMap relaxed;
    const CostMap* plan_cost = &cost;
    if (relax_m > 0.0) {
      CostConfig rc = config.cost;
      rc.robot_radius_m = std::max(0.0, rc.robot_radius_m - relax_m);
      rc.inflation_radius_m = std::max(rc.inflation_radius_m, rc.robot_radius_m);
      if (Result<CostMap> c = CostMap::Compute(map, rc)) {
        relaxed = std::move(*c);
        plan_cost = &relaxed;
      }
    }
    Result<PlanResult> plan = planner.Plan(*plan_cost, start, goal_point);
    r.debug.timings.planning_ms = Ms(t0, Clock::now());
    r.debug.replanned = true;
    steps_since_plan = 0;
    force_replan = false;
    if (plan && plan->status == PlanStatus::kSolved) {
      bool accept = true;
      if (periodic) {
        double remaining = cost.SegmentCost(p, path[path_index]);
        for (std::size_t i = path_index; i + 1 < path.size(); ++i) {
          remaining += cost.SegmentCost(path[i], path[i + 1]);
        }
        accept = plan->cost < 0.9 * remaining;
      }
      if (accept) {
        path = std::move(plan->path);
        path_index = 0;
        r.debug.path = path;
      }
      plan_failures = 0;
    } else if (periodic) {
      // Keep the current, still-valid path.
    } else {
      ++plan_failures;
      path.clear();
      r.debug.note = plan ? "plan failed" : ToString(plan.error());
    }
  }
  ++steps_since_plan;

  // Waypoint d0 ahead along the path.
  Point2 waypoint = goal_point;
  if (!path.empty()) {
    double acc = 0.0;
    std::size_t i = path_index;
    waypoint = path.back();
    for (; i + 1 < path.size(); ++i) {
      acc += Distance(path[i], path[i + 1]);
      if (acc >= config.waypoint_lookahead_m) {
        waypoint = path[i + 1];
        break;
      }
    }
  }
  if (Distance(p, goal_point) <= config.waypoint_lookahead_m) waypoint = goal_point;
  if (!cost.IsValidAt(waypoint, relax_m)) {
    if (auto w = cost.RelocateIn(reachable, waypoint, {0.5, 1.0}, p)) waypoint = *w;
  }
  r.debug.waypoint = waypoint;

  const auto t1 = Clock::now();
  Action action = Action::kTurnLeft;
  // Global path leads: head for the waypoint when the straight segment there is clear.
  const double bearing = std::atan2(waypoint.y - p.y, waypoint.x - p.x);
  const double step_angle = config.turn_angle_rad;
  const double k = std::round(NormalizeAngle(bearing - heading_origin) / step_angle);
  const double heading = NormalizeAngle(heading_origin + k * step_angle);
  const Pose2 probe{p.x, p.y, heading};
  const bool direct =
      !path.empty() && cost.SegmentValid(p, waypoint, relax_m) && ForwardFeasible(probe);
  const std::optional<double> path_heading = direct ? std::nullopt : PathFollowingHeading(pose);
  if (direct) {
    action = HeadingAction(pose, bearing);
    r.debug.note += r.debug.note.empty() ? "path" : "; path";
  } else if (path_heading) {
    action = HeadingAction(pose, *path_heading);
    r.debug.note += r.debug.note.empty() ? "path step" : "; path step";
  } else {
    VfhDecision d = vfh.Select(map, cost, pose, waypoint, heading_origin);
    if (d.found) {
      action = HeadingAction(pose, d.heading_rad);
      r.debug.note += r.debug.note.empty() ? "vfh*" : "; vfh*";
    } else {
      StartRecovery(pose, r.debug);
      r.debug.phase = NavPhase::kRecovery;
      if (!recovery_queue.empty()) {
        action = recovery_queue.front();
        recovery_queue.pop_front();
      }
    }
  }
  if (action == Action::kMoveForward && !ForwardFeasible(pose)) action = Action::kTurnLeft;
  r.debug.timings.local_ms = Ms(t1, Clock::now());
  return action;
}

StepResult Navigator::Impl::Step(const Observation& obs) {
  const auto t_start = Clock::now();
  StepResult r;
  if (terminal) {
    StepResult t = terminal_result;
    t.debug.timings = {};
    return t;
  }
  r.debug.candidate_index = candidate_index;
  const Pose2 pose = obs.pose;
  if (!FinitePose(pose) ||
      !map.frame().Contains(map.frame().WorldToCellUnchecked(pose.position()))) {
    return Finish(r, NavStatus::kFailed, FailureReason::kLocalizationLost,
                  "pose is not finite or outside the map");
  }
  if (!started) {
    started = true;
    heading_origin = pose.yaw;
  }
  // Pose jump: do not trust this frame for mapping or collision; replan from the new pose.
  bool jump = false;
  if (last_pose && Distance(last_pose->position(), pose.position()) > config.recovery.pose_jump_m) {
    jump = true;
    r.debug.pose_jump = true;
    r.debug.note = "pose jump: replanning";
    ResetNavigation();
  }
  // Collision after a blocked forward step.
  if (!jump && last_action == Action::kMoveForward && last_pose) {
    const double moved = Distance(last_pose->position(), pose.position());
    if (obs.last_action_collided || moved < config.collision_displacement_m) {
      collision_streak = std::min(collision_streak + 1, 3);
      map.MarkCollision(*last_pose, 2 * collision_streak - 1);
      force_replan = true;
    } else {
      collision_streak = 0;
    }
  }
  // Map update.
  const auto t0 = Clock::now();
  bool frame_ok = false;
  if (!jump) {
    Result<IntegrationStats> stats = map.Integrate(obs.depth, obs.intrinsics, pose);
    frame_ok = stats.has_value() && (stats->pixels_valid + stats->pixels_max_range) > 0;
  }
  r.debug.frame_used = frame_ok;
  const auto t1 = Clock::now();
  r.debug.timings.map_update_ms = Ms(t0, t1);
  if (frame_ok) {
    bad_frames = 0;
  } else if (!jump) {
    ++bad_frames;
    if (bad_frames >= config.recovery.max_bad_frames) {
      r.debug.timings.total_ms = Ms(t_start, Clock::now());
      return Finish(r, NavStatus::kFailed, FailureReason::kSensorFailure,
                    std::to_string(bad_frames) + " consecutive unusable depth frames");
    }
  }
  if (map.revision() != cost_revision || reachable.rows == 0) {
    Result<CostMap> cm = CostMap::Compute(map, config.cost);
    if (cm) cost = std::move(*cm);
    UpdateReachable(pose.position());
    cost_revision = map.revision();
  } else if (reachable_relax_m != relax_m) {
    UpdateReachable(pose.position());
  } else if (last_pose && last_pose->position() != pose.position()) {
    const Cell c = cost.frame().WorldToCellUnchecked(pose.position());
    if (!cost.frame().Contains(c) || reachable.at(c) == 0) UpdateReachable(pose.position());
  }
  r.debug.timings.distance_field_ms = Ms(t1, Clock::now());

  last_pose = pose;
  auto emit = [&](Action a) {
    r.action = a;
    last_action = a;
    r.debug.phase = r.debug.phase == NavPhase::kRecovery ? NavPhase::kRecovery : phase;
    r.debug.candidate_index = candidate_index;
    if (config.continuous_control) {
      VelocityCommand v;
      if (a == Action::kMoveForward) v.linear_mps = config.max_linear_mps;
      if (a == Action::kTurnLeft) v.angular_radps = config.max_angular_radps;
      if (a == Action::kTurnRight) v.angular_radps = -config.max_angular_radps;
      r.velocity = v;
    }
    r.debug.timings.total_ms = Ms(t_start, Clock::now());
    return r;
  };

  if (obs.step >= config.max_steps - 1) {
    r.debug.timings.total_ms = Ms(t_start, Clock::now());
    return Finish(r, NavStatus::kFailed, FailureReason::kStepLimit,
                  "step limit " + std::to_string(config.max_steps) + " reached");
  }

  // Verification: detect from the first proximity threshold on.
  if (config.verify_target &&
      (phase == NavPhase::kVerifyApproach || phase == NavPhase::kVerifyScan ||
       phase == NavPhase::kApproachTarget)) {
    std::optional<Sighting> sighting = BackProject(obs);
    std::optional<Point2> centroid;
    if (sighting) centroid = sighting->centroid;
    const Point2 waypoint = candidates[static_cast<std::size_t>(candidate_index)].position;
    if (centroid && !target &&
        Distance(*centroid, waypoint) > config.verification.max_target_offset_m) {
      centroid.reset();  // Far from where the reasoner put the goal: likely a false positive.
    }
    if (centroid && target &&
        Distance(*centroid, *target) > 2.0 * config.verification.confirmation_radius_m) {
      centroid.reset();  // Not the object we are approaching.
    }
    if (centroid) {
      ++detections;
      sightings.push_back(*centroid);
      int agreeing = 0;
      for (const Point2& s : sightings) {
        if (Distance(s, *centroid) <= config.verification.confirmation_radius_m) ++agreeing;
      }
      if (target || agreeing >= config.verification.confirmations) {
        target = centroid;
        // Keep the surface seen so far (the nearest side matters for the stand-off), bounded.
        target_surface.insert(target_surface.end(), sighting->surface.begin(),
                              sighting->surface.end());
        if (target_surface.size() > 4 * kSurfacePoints) {
          target_surface.erase(
              target_surface.begin(),
              target_surface.end() - static_cast<std::ptrdiff_t>(4 * kSurfacePoints));
        }
        if (phase != NavPhase::kApproachTarget) {
          phase = NavPhase::kApproachTarget;
          ResetNavigation();
          goal.reset();
        }
      }
    }
  }
  r.debug.target = target;

  // Recovery rounds exhausted: the next ranked candidate, or a clear no-progress ending.
  auto next_candidate_or_give_up = [&](const char* note) -> std::optional<StepResult> {
    if (NextCandidate(obs.step)) {
      r.debug.note = note;
      return std::nullopt;
    }
    r.debug.timings.total_ms = Ms(t_start, Clock::now());
    return Finish(
        r, NavStatus::kFailed, FailureReason::kNoProgress,
        "no progress after " + std::to_string(rounds_without_progress) + " recovery rounds");
  };
  // Progress check (not while scanning or executing a recovery).
  if (recovery_queue.empty() && phase != NavPhase::kVerifyScan) {
    history.push_back(pose.position());
    while (static_cast<int>(history.size()) > config.recovery.progress_window_steps)
      history.pop_front();
    if (rounds_without_progress > 0 && Distance(pose.position(), recovery_anchor) > 1.0) {
      rounds_without_progress = 0;
      relax_m = 0.0;
    }
    if (static_cast<int>(history.size()) >= config.recovery.progress_window_steps &&
        Distance(history.front(), pose.position()) < config.recovery.progress_min_m) {
      if (rounds_without_progress >= config.recovery.max_rounds) {
        if (auto end = next_candidate_or_give_up("no progress: next candidate")) return *end;
      } else {
        StartRecovery(pose, r.debug);
        r.debug.phase = NavPhase::kRecovery;
      }
    }
  }
  // Recoveries started by the local planner or by planning failures count too: never cycle
  // through them until the step limit.
  if (recovery_queue.empty() && rounds_without_progress > config.recovery.max_rounds) {
    if (auto end = next_candidate_or_give_up("recovery exhausted: next candidate")) return *end;
  }
  if (!recovery_queue.empty()) {
    Action a = recovery_queue.front();
    recovery_queue.pop_front();
    if (a == Action::kMoveForward && !ForwardFeasible(pose)) a = Action::kTurnLeft;
    r.debug.phase = NavPhase::kRecovery;
    r.debug.recovery_round = rounds_without_progress;
    return emit(a);
  }
  r.debug.recovery_round = rounds_without_progress;

  for (int guard = 0; guard < 4; ++guard) {
    const GoalCandidate& cand = candidates[static_cast<std::size_t>(candidate_index)];
    if (phase == NavPhase::kVerifyScan) {
      const int turns = config.vfh.headings;
      if (scan_turns < turns) {
        ++scan_turns;
        r.debug.goal = goal.value_or(cand.position);
        r.debug.note = "scan " + std::to_string(scan_turns) + "/" + std::to_string(turns);
        return emit(Action::kTurnLeft);
      }
      if (NextCandidate(obs.step)) continue;
      r.debug.timings.total_ms = Ms(t_start, Clock::now());
      return Finish(r, NavStatus::kFailed, FailureReason::kTargetNotFound,
                    "'" + category + "' not seen after the 360-degree scan at candidate " +
                        std::to_string(candidate_index + 1) + " of " +
                        std::to_string(candidates.size()));
    }
    // Goal of this phase, relocated by the safety check.
    Point2 raw = cand.position;
    if (phase == NavPhase::kApproachTarget && target) {
      if (DistanceToTarget(pose.position()) <= config.verification.standoff_m + 0.05) {
        r.debug.goal = pose.position();
        r.debug.timings.total_ms = Ms(t_start, Clock::now());
        return Finish(r, NavStatus::kReached, FailureReason::kNone,
                      "'" + category + "' verified; stopped at stand-off");
      }
      std::optional<Point2> standoff;
      if (goal && DistanceToTarget(*goal) <= config.verification.standoff_m + 1e-6 &&
          cost.IsValidAt(*goal)) {
        standoff = goal;  // Keep a still-good stand-off: the estimate jitters.
      } else {
        standoff = StandoffPoint(pose.position());
      }
      if (!standoff && RelaxClearanceOnce(pose.position()))
        standoff = StandoffPoint(pose.position());
      standoff_is_approach = !standoff;
      if (!standoff) {
        // No reachable stand-off yet (furniture may hide the way): get as close as possible and
        // look again from there. Arriving there is not a success.
        standoff = cost.RelocateIn(reachable, *target,
                                   {config.verification.success_distance_m, 2.0}, pose.position());
      }
      if (!standoff) {
        if (NextCandidate(obs.step)) continue;
        return Finish(r, NavStatus::kFailed, FailureReason::kGoalUnreachable,
                      "detected target has no reachable stand-off point");
      }
      raw = *standoff;
    }
    std::optional<Point2> g = cost.RelocateIn(reachable, raw, {1.0, 2.0}, goal);
    if (!g && RelaxClearanceOnce(pose.position())) {
      g = cost.RelocateIn(reachable, raw, {1.0, 2.0}, goal);
      r.debug.note = "goal unreachable: relaxed clearance";
    }
    if (!g) {
      ++unreachable_count;
      if (unreachable_count >= config.recovery.max_unreachable_replans &&
          rounds_without_progress < config.recovery.max_rounds) {
        // Marks from a collision or a misread frame may have sealed the robot in: recover
        // (clear stale obstacles, look around, back off) before calling the goal unreachable.
        unreachable_count = 0;
        StartRecovery(pose, r.debug);
        r.debug.phase = NavPhase::kRecovery;
        r.debug.goal = raw;
        const Action a = recovery_queue.empty() ? Action::kTurnLeft : recovery_queue.front();
        if (!recovery_queue.empty()) recovery_queue.pop_front();
        return emit(a);
      }
      if (unreachable_count >= config.recovery.max_unreachable_replans) {
        if (NextCandidate(obs.step)) continue;
        r.debug.timings.total_ms = Ms(t_start, Clock::now());
        return Finish(r, NavStatus::kFailed, FailureReason::kGoalUnreachable,
                      "no valid cell connected to the robot within 2 m of candidate " +
                          std::to_string(candidate_index + 1));
      }
      r.debug.note = "goal unreachable: re-observe";
      r.debug.goal = raw;
      return emit(Action::kTurnLeft);
    }
    unreachable_count = 0;
    // A stand-off moved by the safety check is only an approach point, not a stand-off.
    if (phase == NavPhase::kApproachTarget && Distance(*g, raw) > 0.5 * cost.frame().resolution_m) {
      standoff_is_approach = true;
    }
    goal = g;
    r.debug.goal = *g;
    const double dist = Distance(pose.position(), *g);
    if (phase == NavPhase::kNavigate && config.verify_target &&
        dist <= config.verification.first_threshold_m) {
      phase = NavPhase::kVerifyApproach;
    }
    const bool at_goal = dist <= config.goal_tolerance_m;
    if (phase == NavPhase::kApproachTarget && at_goal) {
      if (!standoff_is_approach ||
          DistanceToTarget(pose.position()) <= config.verification.success_distance_m - 0.15) {
        return Finish(r, NavStatus::kReached, FailureReason::kNone,
                      "'" + category + "' verified; stopped at stand-off");
      }
      // As close as the map allows, still beyond success distance.
      if (++out_of_reach_turns > config.vfh.headings) {  // A full turn of looking.
        if (NextCandidate(obs.step)) continue;
        return Finish(r, NavStatus::kFailed, FailureReason::kGoalUnreachable,
                      "the nearest reachable point is " +
                          std::to_string(DistanceToTarget(pose.position())) +
                          " m from the detected '" + category + "' (beyond success distance)");
      }
      r.debug.note = "target out of reach: re-observe";
      return emit(Action::kTurnLeft);
    }
    if (phase == NavPhase::kVerifyApproach &&
        (dist <= config.verification.second_threshold_m || at_goal)) {
      phase = NavPhase::kVerifyScan;
      scan_turns = 0;
      continue;
    }
    if (phase == NavPhase::kNavigate && !config.verify_target && at_goal) {
      return Finish(r, NavStatus::kReached, FailureReason::kNone, "waypoint reached");
    }
    if (plan_failures >= config.recovery.max_unreachable_replans) {
      plan_failures = 0;
      StartRecovery(pose, r.debug);
      r.debug.phase = NavPhase::kRecovery;
      if (!recovery_queue.empty()) {
        Action a = recovery_queue.front();
        recovery_queue.pop_front();
        return emit(a);
      }
    }
    return emit(Drive(pose, *g, r, obs.step));
  }
  return Finish(r, NavStatus::kFailed, FailureReason::kGoalUnreachable, "no candidate left");
}

Result<Navigator> Navigator::Create(const OccupancyGrid& static_map,
                                    std::vector<GoalCandidate> candidates,
                                    std::string target_category, const NavigatorConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (candidates.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "Navigator needs at least one goal candidate");
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!std::isfinite(candidates[i].position.x) || !std::isfinite(candidates[i].position.y)) {
      return MakeError(ErrorCode::kInvalidArgument, "goal candidate ", i, " is not finite");
    }
  }
  if (config.verify_target && target_category.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "target category is empty but verification is on");
  }
  RN_ASSIGN_OR_RETURN(OccupancyMap map, OccupancyMap::Create(static_map, config.map));
  return Navigator(std::make_unique<Impl>(config, std::move(map), std::move(candidates),
                                          std::move(target_category)));
}

Navigator::Navigator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Navigator::~Navigator() = default;
Navigator::Navigator(Navigator&&) noexcept = default;
Navigator& Navigator::operator=(Navigator&&) noexcept = default;

StepResult Navigator::Step(const Observation& observation) { return impl_->Step(observation); }
const OccupancyMap& Navigator::map() const { return impl_->map; }
const NavigatorConfig& Navigator::config() const { return impl_->config; }
const std::vector<GoalCandidate>& Navigator::candidates() const { return impl_->candidates; }

NavigatorAgent::NavigatorAgent(OccupancyGrid static_map, CandidateProvider provider,
                               NavigatorConfig config, std::string name)
    : static_map_(std::move(static_map)),
      provider_(std::move(provider)),
      config_(std::move(config)),
      name_(std::move(name)) {}
NavigatorAgent::~NavigatorAgent() = default;

Status NavigatorAgent::Reset(const GoalSpec& goal, const Observation& first) {
  navigator_.reset();
  last_ = StepResult{};
  if (!provider_) return MakeError(ErrorCode::kFailedPrecondition, "no candidate provider");
  RN_ASSIGN_OR_RETURN(std::vector<GoalCandidate> candidates, provider_(goal, first));
  RN_ASSIGN_OR_RETURN(
      Navigator nav, Navigator::Create(static_map_, std::move(candidates), goal.category, config_));
  navigator_.emplace(std::move(nav));
  return OkStatus();
}

Action NavigatorAgent::Act(const Observation& observation) {
  if (!navigator_) return Action::kStop;
  last_ = navigator_->Step(observation);
  return last_.action;
}

}  // namespace reasonnavi::executor
