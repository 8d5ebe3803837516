// The Navigator state machine (see navigator.hpp).
#include "reasonnavi/executor/navigator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <sstream>

#include "camera_geometry.hpp"
#include "reasonnavi/core/text.hpp"
#include "target_perception.hpp"

namespace reasonnavi::executor {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

constexpr double kAngleEps = 1e-6;      // Heading comparisons [rad].
constexpr double kDistanceEps = 1e-6;   // Distance comparisons [m].
constexpr int kRecoveryRoundKinds = 4;  // Re-observe, spin, turn around, relaxed replan.
constexpr int kMaxPhaseChanges = 4;     // Phase or candidate changes decided within one step.

// A radius for messages: "2 m", "1.5 m".
std::string Metres(double m) {
  std::ostringstream out;
  out << m << " m";
  return out.str();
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

namespace {

Error BadNavigatorField(const char* field, double value) {
  return MakeError(ErrorCode::kInvalidArgument, "NavigatorConfig.", field, " = ", value,
                   " is out of range");
}

Status ValidateVerification(const VerificationConfig& v) {
  const auto bad = BadNavigatorField;
  if (!(v.second_threshold_m >= 0.0))
    return bad("verification.second_threshold_m", v.second_threshold_m);
  if (!(v.first_threshold_m >= v.second_threshold_m))
    return bad("verification.first_threshold_m", v.first_threshold_m);
  if (!(v.success_distance_m > 0.0))
    return bad("verification.success_distance_m", v.success_distance_m);
  if (!(v.stop_margin_m >= 0.0 && v.stop_margin_m < v.success_distance_m))
    return bad("verification.stop_margin_m", v.stop_margin_m);
  if (!(v.min_score >= 0.0 && v.min_score <= 1.0))
    return bad("verification.min_score", v.min_score);
  if (v.min_mask_pixels < 1) return bad("verification.min_mask_pixels", v.min_mask_pixels);
  if (v.confirmations < 1) return bad("verification.confirmations", v.confirmations);
  if (!(v.confirmation_radius_m > 0.0))
    return bad("verification.confirmation_radius_m", v.confirmation_radius_m);
  if (!(v.max_target_offset_m > 0.0))
    return bad("verification.max_target_offset_m", v.max_target_offset_m);
  if (!(v.same_target_factor >= 1.0))
    return bad("verification.same_target_factor", v.same_target_factor);
  if (!(v.approach_radius_m > 0.0))
    return bad("verification.approach_radius_m", v.approach_radius_m);
  if (v.surface_points < 1) return bad("verification.surface_points", v.surface_points);
  if (v.max_target_surface_points < v.surface_points)
    return bad("verification.max_target_surface_points", v.max_target_surface_points);
  if (!(v.min_depth_margin_m >= 0.0))
    return bad("verification.min_depth_margin_m", v.min_depth_margin_m);
  if (!(v.max_depth_margin_m >= 0.0))
    return bad("verification.max_depth_margin_m", v.max_depth_margin_m);
  if (!(v.near_candidate_m > 0.0)) return bad("verification.near_candidate_m", v.near_candidate_m);
  return Validate(v.side_retry);
}

// Recovery fields are checked against the robot radius and the forward step.
Status ValidateRecovery(const NavigatorConfig& c) {
  const auto bad = BadNavigatorField;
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
  if (!(r.progress_reset_m > 0.0)) return bad("recovery.progress_reset_m", r.progress_reset_m);
  if (r.max_collision_streak < 1)
    return bad("recovery.max_collision_streak", r.max_collision_streak);
  if (r.back_off_steps < 0) return bad("recovery.back_off_steps", r.back_off_steps);
  return OkStatus();
}

}  // namespace

Status Validate(const PathFollowConfig& p) {
  auto bad = [](const char* field, double value) {
    return MakeError(ErrorCode::kInvalidArgument, "NavigatorConfig.path_follow.", field, " = ",
                     value, " is out of range");
  };
  auto radii_ok = [](const std::vector<double>& radii) {
    return !radii.empty() && std::all_of(radii.begin(), radii.end(),
                                         [](double r) { return r > 0.0 && std::isfinite(r); });
  };
  if (p.track_window_points < 1) return bad("track_window_points", p.track_window_points);
  if (p.check_stride_points < 1) return bad("check_stride_points", p.check_stride_points);
  if (!(p.goal_moved_m > 0.0)) return bad("goal_moved_m", p.goal_moved_m);
  if (!(p.periodic_gain > 0.0 && p.periodic_gain <= 1.0))
    return bad("periodic_gain", p.periodic_gain);
  if (p.heading_window_points < 2) return bad("heading_window_points", p.heading_window_points);
  if (!(p.lateral_weight >= 0.0)) return bad("lateral_weight", p.lateral_weight);
  if (!(p.min_advance_m >= 0.0)) return bad("min_advance_m", p.min_advance_m);
  if (!(p.turn_penalty_m >= 0.0)) return bad("turn_penalty_m", p.turn_penalty_m);
  if (!(p.start_relocate_radius_m > 0.0))
    return bad("start_relocate_radius_m", p.start_relocate_radius_m);
  if (!radii_ok(p.waypoint_relocate_radii_m)) return bad("waypoint_relocate_radii_m", 0.0);
  if (!radii_ok(p.goal_relocate_radii_m)) return bad("goal_relocate_radii_m", 0.0);
  if (!(p.reachable_seed_radius_m >= 0.0))
    return bad("reachable_seed_radius_m", p.reachable_seed_radius_m);
  if (!(p.graze_clearance_share >= 0.0 && p.graze_clearance_share <= 1.0))
    return bad("graze_clearance_share", p.graze_clearance_share);
  return OkStatus();
}

Status Validate(const NavigatorConfig& c) {
  RN_RETURN_IF_ERROR(Validate(c.map));
  RN_RETURN_IF_ERROR(Validate(c.cost));
  RN_RETURN_IF_ERROR(Validate(c.planner));
  RN_RETURN_IF_ERROR(Validate(c.vfh));
  const auto bad = BadNavigatorField;
  RN_RETURN_IF_ERROR(ValidateVerification(c.verification));
  RN_RETURN_IF_ERROR(ValidateRecovery(c));
  RN_RETURN_IF_ERROR(Validate(c.path_follow));
  if (c.control == ControlMode::kContinuous) RN_RETURN_IF_ERROR(Validate(c.tracker));
  RN_RETURN_IF_ERROR(Validate(c.smoothing));
  RN_RETURN_IF_ERROR(Validate(c.waypoint_approach));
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
  if (c.next_candidate_min_steps_left < 1)
    return bad("next_candidate_min_steps_left", c.next_candidate_min_steps_left);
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
  BinaryMask walls;                // The static map's occupied cells, in the map's frame.
  double reachable_relax_m = 0.0;  // The relaxation `reachable` was computed with.
  GlobalPlanner planner;
  VfhStar vfh;
  PathTracker tracker;  // Continuous mode only.
  std::vector<GoalCandidate> candidates;
  int reasoned_candidates = 0;  // The first ones of `candidates`: the reasoner's.
  std::string category;

  // Episode state, grouped by the phase that owns it.
  struct EpisodeState {
    bool started = false;
    double heading_origin = 0.0;  // The first pose's yaw: reachable headings are k turns from it.
    std::optional<Pose2> last_pose;
    std::optional<Action> last_action;
    NavPhase phase = NavPhase::kNavigate;
    int candidate_index = 0;
    std::optional<Point2> goal;  // Relocated goal of the current phase.
    int collision_streak = 0;
    int bad_frames = 0;
    bool terminal = false;
    StepResult terminal_result;
  };
  struct PlanState {  // Global path and its replanning triggers.
    std::vector<Point2> path;
    std::size_t path_index = 0;
    int steps_since_plan = 0;
    bool force_replan = true;
    int failures = 0;
    int unreachable_count = 0;  // Steps in a row without a relocatable goal.
    double relax_m = 0.0;       // Clearance relaxation in force for this candidate [m].
  };
  struct RecoveryState {
    std::deque<Point2> history;  // Recent positions for the progress check.
    int rounds_without_progress = 0;
    int total_rounds = 0;
    Point2 anchor;             // Where the last round started.
    std::deque<Action> queue;  // The round's remaining actions.
  };
  struct VerifyState {
    int scan_turns = 0;
    std::optional<Point2> target;        // Centroid of the confirmed target [m].
    std::vector<Point2> target_surface;  // Its back-projected surface points (subsampled) [m].
    bool standoff_is_approach = false;   // The goal only approaches the target (no stand-off yet).
    int out_of_reach_turns = 0;          // Re-observing turns at such an approach point.
    int detections = 0;
    std::vector<Point2> sightings;    // Back-projected detections not yet confirmed.
    std::vector<Point2> tried_sides;  // Approach points that left the target out of reach.
    std::optional<Point2> side_goal;  // The current approach from another side.
    // Approach points around a waypoint without a reachable cell near it: tried, and current.
    std::vector<Point2> waypoint_sides;
    std::optional<Point2> waypoint_side;
  };
  EpisodeState episode;
  PlanState plan;
  RecoveryState recovery;
  VerifyState verify;
  TargetPerception targets;
  bool remembered_queued = false;  // The far sighting is one more candidate already.

  Impl(NavigatorConfig c, OccupancyMap m, std::vector<GoalCandidate> cand, const std::string& cat,
       Perception p)
      : config(std::move(c)),
        map(std::move(m)),
        planner(config.planner),
        vfh(config.vfh),
        tracker(config.tracker, config.vfh),
        candidates(std::move(cand)),
        reasoned_candidates(static_cast<int>(candidates.size())),
        category(ToLower(cat)),
        targets(std::move(p), config.verification, category) {
    // Before any frame, the occupied cells are the static map's walls.
    const GridFrame& f = map.frame();
    walls = BinaryMask(f.rows, f.cols, 0);
    for (int r = 0; r < f.rows; ++r) {
      for (int c = 0; c < f.cols; ++c) walls.at(r, c) = map.IsOccupied({r, c}) ? 1 : 0;
    }
  }

  StepResult Step(const Observation& obs);

  // The step being decided: its observation, pose, start time and the result built so far.
  struct StepContext {
    const Observation& obs;
    Pose2 pose;
    Clock::time_point start;
    StepResult r;
    bool track = false;  // The step drives along the path (continuous mode: the tracker's).
  };
  // A phase handler's verdict: the step's result, or nullopt to go on (or decide again).
  using Verdict = std::optional<StepResult>;
  // A goal for this step, or (without one) a verdict; neither means decide again.
  struct GoalChoice {
    std::optional<Point2> goal;
    Verdict verdict;
  };
  // What Drive decided, for the caller to merge into the step's debug record.
  struct DriveResult {
    Action action = Action::kTurnLeft;
    bool replanned = false;
    double planning_ms = 0.0;
    double local_ms = 0.0;
    std::vector<Point2> new_path;  // The accepted new path (empty if none).
    Point2 waypoint;
    std::string note;
    bool recovery = false;  // A recovery round started.
  };

  // Step phases, in order.
  Verdict CheckLocalization(StepContext& s);
  bool HandlePoseJump(StepContext& s);
  void HandleCollision(const StepContext& s);
  Verdict UpdateMap(StepContext& s, bool jump);
  void UpdateCost(StepContext& s);
  void UpdateTarget(StepContext& s);
  Verdict CheckProgress(StepContext& s);
  StepResult DecideForCandidate(StepContext& s);
  Verdict ScanStep(StepContext& s);
  Verdict GoalStep(StepContext& s);
  GoalChoice StandoffGoal(StepContext& s);
  GoalChoice RelocateGoal(StepContext& s, Point2 raw);
  std::optional<Point2> WaypointApproach(Point2 robot, Point2 raw) const;
  std::optional<Point2> WaypointSide();
  Verdict OnGoal(StepContext& s, Point2 raw, Point2 goal);
  Verdict NextCandidateOrGiveUp(StepContext& s, const char* note);

  StepResult Emit(StepContext& s, Action a);
  bool Continuous() const { return config.control == ControlMode::kContinuous; }
  // The tracker's command for the step (path_tracker.hpp); appends its mode to the note.
  VelocityCommand ContinuousCommand(StepContext& s, Action a);
  StepResult Finish(StepContext& s, NavStatus status, FailureReason reason, std::string message) {
    StepResult& r = s.r;
    r.action = Action::kStop;
    r.status = status;
    r.reason = reason;
    r.message = std::move(message);
    r.debug.phase = NavPhase::kDone;
    r.debug.timings.total_ms = Ms(s.start, Clock::now());
    if (config.continuous_control || Continuous()) r.velocity = tracker.Stop().velocity;
    episode.terminal = true;
    episode.terminal_result = r;
    episode.terminal_result.debug.path.clear();
    episode.phase = NavPhase::kDone;
    return r;
  }

  void ResetNavigation() {
    plan = PlanState{.steps_since_plan = plan.steps_since_plan};
    verify.out_of_reach_turns = 0;
    recovery.history.clear();
    recovery.queue.clear();
    recovery.rounds_without_progress = 0;
  }

  // Heads for the current candidate afresh: the navigate phase, no goal, a new plan and
  // recovery history. `verification` is the verification state the restart keeps.
  void RestartTowardsCandidate(VerifyState verification) {
    verify = std::move(verification);
    episode.phase = NavPhase::kNavigate;
    episode.goal.reset();
    ResetNavigation();
  }
  // The verification state of a new candidate or a dropped target: nothing seen or tried yet.
  VerifyState FreshVerification() const {
    return VerifyState{.standoff_is_approach = verify.standoff_is_approach};
  }

  // Instance goals: a detection rejected now is no sighting of the target, and a confirmed
  // target it falls on is dropped (the evidence against it came after the confirmation).
  void ForgetRejected(const std::vector<Point2>& rejected_at) {
    constexpr double kSameObjectM = 0.4;  // Closer than chairs around one table stand.
    for (const Point2& q : rejected_at) {
      std::erase_if(verify.sightings, [&](Point2 p) { return Distance(p, q) <= kSameObjectM; });
      if (!verify.target || Distance(*verify.target, q) > kSameObjectM) continue;
      RestartTowardsCandidate(FreshVerification());
    }
  }

  // Appends the most often remembered sighting (seen at least `confirmations` times) as the last
  // candidate, once. False if there is none.
  bool QueueRemembered() {
    if (remembered_queued) return false;
    const std::optional<Point2> best = targets.MostSeenFarSighting();
    if (!best) return false;
    remembered_queued = true;
    candidates.push_back({.position = *best, .score = 0.0, .label = "remembered far sighting"});
    return true;
  }

  // Moves to the next ranked candidate if allowed (never in paper mode; an instance goal's
  // remembered far sighting comes last). Returns false when none is left.
  bool NextCandidate(int step) {
    if (config.paper_mode) return false;
    if (step >= config.max_steps - config.next_candidate_min_steps_left) return false;
    if (episode.candidate_index + 1 >= static_cast<int>(candidates.size()) && !QueueRemembered())
      return false;
    ++episode.candidate_index;
    RestartTowardsCandidate(FreshVerification());
    return true;
  }

  // The stop rule's distance (VerificationConfig::stop_margin_m) [m].
  double StopDistance() const {
    return config.verification.success_distance_m - config.verification.stop_margin_m;
  }
  // Sightings of the target category within the confirmation radius of `p`.
  int SightingsNear(Point2 p) const {
    return static_cast<int>(
        std::count_if(verify.sightings.begin(), verify.sightings.end(), [&](const Point2& q) {
          return Distance(q, p) <= config.verification.confirmation_radius_m;
        }));
  }
  double DistanceToTarget(Point2 p) const {
    double best =
        verify.target ? Distance(p, *verify.target) : std::numeric_limits<double>::infinity();
    for (const Point2& q : verify.target_surface) best = std::min(best, Distance(p, q));
    return best;
  }
  std::optional<Point2> StandoffPoint(Point2 robot) const;
  // The stand-off within `limit` of the seen surface [m], nullopt if none is reachable.
  std::optional<Point2> StandoffWithin(Point2 robot, double limit) const;
  // The next approach from another side of the target (recording `robot` as tried), or nullopt
  // when the retries are used up or no such side is reachable.
  std::optional<Point2> AnotherSide(Point2 robot) {
    const SideRetryConfig& sr = config.verification.side_retry;
    if (config.paper_mode || static_cast<int>(verify.tried_sides.size()) >= sr.max_retries)
      return std::nullopt;
    verify.tried_sides.push_back(robot);
    std::vector<Point2> surface = verify.target_surface;
    surface.push_back(*verify.target);
    return ApproachFromAnotherSide(cost, reachable, surface, verify.tried_sides, sr);
  }
  Action HeadingAction(const Pose2& pose, double heading) const;
  // Starts the next recovery round; returns its note for the debug record.
  std::string StartRecovery(const Pose2& pose);
  // StartRecovery, then the round's first action (turn left if it has none).
  StepResult RecoverNow(StepContext& s);
  void UpdateReachable(Point2 robot) {
    reachable = cost.ReachableMask(robot, config.path_follow.reachable_seed_radius_m, plan.relax_m);
    reachable_relax_m = plan.relax_m;
  }
  // Depth-made obstacles may close a gap the robot fits through by a few centimetres: relax the
  // clearance (kept for this candidate) and recompute the reachable cells. False if already
  // relaxed.
  bool RelaxClearanceOnce(Point2 robot) {
    if (plan.relax_m != 0.0) return false;
    plan.relax_m = config.recovery.relaxed_clearance_m;
    UpdateReachable(robot);
    return true;
  }
  bool ForwardFeasible(const Pose2& pose) const;
  std::optional<double> PathFollowingHeading(const Pose2& pose) const;
  // Drives towards `goal_point` with the global path and VFH*. `note` is the step's note so far.
  DriveResult Drive(const Pose2& pose, Point2 goal_point, std::string note);
  bool NeedsReplan(Point2 p, Point2 goal_point);
  // What a replan contributed to the step.
  struct ReplanOutcome {
    double planning_ms = 0.0;
    std::vector<Point2> new_path;             // The accepted new path (empty if none).
    std::optional<std::string> failure_note;  // Replaces the step's note on failure.
  };
  ReplanOutcome Replan(Point2 p, Point2 goal_point, bool periodic);
  Point2 Waypoint(Point2 p, Point2 goal_point) const;
  // The local decision towards `waypoint`; `note` is the step's note so far.
  struct LocalChoice {
    Action action = Action::kTurnLeft;
    std::string note;       // The step's note including this decision.
    bool recovery = false;  // A recovery round started.
  };
  LocalChoice LocalAction(const Pose2& pose, Point2 waypoint, std::string note);
  std::optional<Point2> LineOfSight(Point2 p) const;
};

std::optional<Point2> Navigator::Impl::StandoffPoint(Point2 robot) const {
  // Reachable cells within the stop distance of the object's seen surface (inside the success
  // region with the margin, and not inside the object): the one with the shortest route from
  // the robot, where its route enters the region (approach.hpp). First those a goal tolerance
  // deeper, so that arriving at the stand-off is always inside; the robot stops on entering.
  const double stop = StopDistance();
  for (double limit : {stop - config.goal_tolerance_m, stop}) {
    if (limit <= 0.0) continue;
    if (std::optional<Point2> q = StandoffWithin(robot, limit)) return q;
  }
  return std::nullopt;
}

std::optional<Point2> Navigator::Impl::StandoffWithin(Point2 robot, double limit) const {
  const GridFrame& f = cost.frame();
  const Point2 object = *verify.target;
  double extent = 0.0;
  for (const Point2& q : verify.target_surface) extent = std::max(extent, Distance(q, object));
  auto inside = [&](Point2 p) { return DistanceToTarget(p) <= limit; };
  // A reachable cell of the region must exist, else the route search would sweep the map.
  const Cell c0 = f.WorldToCellUnchecked(object);
  const int rc = static_cast<int>(std::ceil((extent + limit) / f.resolution_m));
  bool any = false;
  for (int dr = -rc; dr <= rc && !any; ++dr) {
    for (int dc = -rc; dc <= rc && !any; ++dc) {
      const Cell c{c0.row + dr, c0.col + dc};
      any = f.Contains(c) && reachable.rows == f.rows && reachable.at(c) != 0 &&
            inside(f.CellCenter(c));
    }
  }
  if (!any) return std::nullopt;
  return NearestByRoute(cost, reachable, robot, object, extent + limit, inside,
                        config.path_follow.reachable_seed_radius_m);
}

// SemExp's greedy rule (turn if the heading error exceeds half a turn, else forward) with the
// action guard of local_planning.md §1.5.1: never reverse the previous turn unless the error
// exceeds a whole turn step, which stops left/right chattering at a 45-degree bearing.
Action Navigator::Impl::HeadingAction(const Pose2& pose, double heading) const {
  const double err = NormalizeAngle(heading - pose.yaw);
  const double half = 0.5 * config.turn_angle_rad + kAngleEps;
  if (std::abs(err) <= half && ForwardFeasible(pose)) return Action::kMoveForward;
  const Action turn = err > 0.0 ? Action::kTurnLeft : Action::kTurnRight;
  const std::optional<Action> last = episode.last_action;
  const bool reverses = (turn == Action::kTurnLeft && last == Action::kTurnRight) ||
                        (turn == Action::kTurnRight && last == Action::kTurnLeft);
  if (reverses && std::abs(err) <= config.turn_angle_rad + kAngleEps && ForwardFeasible(pose)) {
    return Action::kMoveForward;
  }
  if (std::abs(err) <= half) {
    // Aligned but blocked ahead: keep turning the way we were turning.
    return last == Action::kTurnRight ? Action::kTurnRight : Action::kTurnLeft;
  }
  return turn;
}

bool Navigator::Impl::ForwardFeasible(const Pose2& pose) const {
  const Point2 p = pose.position();
  const Point2 q{p.x + config.forward_step_m * std::cos(pose.yaw),
                 p.y + config.forward_step_m * std::sin(pose.yaw)};
  // Starting inside the inflated band (grazing a wall): allow moving if it does not get worse.
  if (!cost.IsValidAt(p, plan.relax_m)) {
    return cost.DistanceAt(q) > cost.DistanceAt(p) &&
           cost.IsValidAt(q, config.cost.robot_radius_m * config.path_follow.graze_clearance_share);
  }
  return cost.SegmentValid(p, q, plan.relax_m);
}

// The global path leads where the straight segment to the waypoint is blocked (door jambs,
// furniture corners): among the reachable headings whose forward step is feasible, the one
// that advances furthest along the path, penalised by the lateral error from it. nullopt if
// no heading advances (VFH* takes over). Only the path within twice the robot's reach (its
// offset from the path plus one step) counts: beyond it, a path that folds back round a wall
// (a U through a door) would score a step towards the wall's far side as progress.
std::optional<double> Navigator::Impl::PathFollowingHeading(const Pose2& pose) const {
  const PathFollowConfig& pf = config.path_follow;
  const std::vector<Point2>& path = plan.path;
  if (path.size() < 2) return std::nullopt;
  const Point2 p = pose.position();
  const std::size_t end =
      std::min(path.size(), plan.path_index + static_cast<std::size_t>(pf.heading_window_points));
  const double max_arc =
      2.0 * (Distance(p, path[std::min(plan.path_index, path.size() - 1)]) + config.forward_step_m);
  auto progress = [&](Point2 q) {
    double best = -std::numeric_limits<double>::infinity();
    double arc = 0.0;
    for (std::size_t i = plan.path_index; i < end; ++i) {
      if (i > plan.path_index) arc += Distance(path[i - 1], path[i]);
      if (arc > max_arc) break;
      best = std::max(best, arc - pf.lateral_weight * Distance(q, path[i]));
    }
    return best;
  };
  std::optional<double> best_heading;
  double best_score = progress(p) + pf.min_advance_m;
  for (int k = 0; k < config.vfh.headings; ++k) {
    const double h = NormalizeAngle(episode.heading_origin + k * config.turn_angle_rad);
    if (!ForwardFeasible(Pose2{p.x, p.y, h})) continue;
    const Point2 q{p.x + config.forward_step_m * std::cos(h),
                   p.y + config.forward_step_m * std::sin(h)};
    const double turns = std::abs(NormalizeAngle(h - pose.yaw)) / config.turn_angle_rad;
    const double score = progress(q) - pf.turn_penalty_m * turns;
    if (score > best_score) {
      best_score = score;
      best_heading = h;
    }
  }
  return best_heading;
}

std::string Navigator::Impl::StartRecovery(const Pose2& pose) {
  const int round = recovery.total_rounds % kRecoveryRoundKinds;
  ++recovery.total_rounds;
  ++recovery.rounds_without_progress;
  recovery.anchor = pose.position();
  recovery.queue.clear();
  recovery.history.clear();
  plan.force_replan = true;
  const int turns_90 =
      std::max(1, static_cast<int>(std::lround(0.5 * std::numbers::pi / config.turn_angle_rad)));
  auto turn = [&](Action a, int n) {
    for (int i = 0; i < n; ++i) recovery.queue.push_back(a);
  };
  switch (round) {
    case 0: {  // Clear stale obstacles nearby and look around.
      const int cleared = map.ClearObstacles(pose.position(), config.recovery.clear_radius_m);
      turn(Action::kTurnLeft, 4 * turns_90);
      return "recovery: cleared " + std::to_string(cleared) + " cells, re-observe";
    }
    case 1:  // Spin 90 degrees.
      turn(Action::kTurnRight, turns_90);
      return "recovery: spin 90";
    case 2:  // Turn around and back off.
      turn(Action::kTurnLeft, 2 * turns_90);
      turn(Action::kMoveForward, config.recovery.back_off_steps);
      return "recovery: turn around";
    default:  // Replan with relaxed clearance.
      plan.relax_m = config.recovery.relaxed_clearance_m;
      return "recovery: relaxed clearance";
  }
}

// Replanning triggers: must-replan conditions; the closest point on the remaining path is
// tracked on the way (monotone progress along it).
bool Navigator::Impl::NeedsReplan(Point2 p, Point2 goal_point) {
  const PathFollowConfig& pf = config.path_follow;
  if (plan.force_replan || plan.path.empty()) return true;
  if (Distance(plan.path.back(), goal_point) > pf.goal_moved_m) return true;
  std::size_t best = plan.path_index;
  double best_d = std::numeric_limits<double>::infinity();
  const std::size_t end = std::min(
      plan.path.size(), plan.path_index + static_cast<std::size_t>(pf.track_window_points));
  for (std::size_t i = plan.path_index; i < end; ++i) {
    const double d = Distance(plan.path[i], p);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  plan.path_index = best;
  if (best_d > config.off_path_m) return true;
  for (std::size_t i = plan.path_index; i < plan.path.size();
       i += static_cast<std::size_t>(pf.check_stride_points)) {
    if (!cost.IsValidAt(plan.path[i], plan.relax_m)) return true;
  }
  return false;
}

// The periodic replan only replaces a still-valid path when it is clearly cheaper (RRTConnect's
// topology is arbitrary: flipping between doors would stall).
Navigator::Impl::ReplanOutcome Navigator::Impl::Replan(Point2 p, Point2 goal_point, bool periodic) {
  ReplanOutcome out;
  const auto t0 = Clock::now();
  Point2 start = p;
  if (!cost.IsValidAt(start, plan.relax_m)) {
    if (auto s = cost.RelocateIn(reachable, p, {config.path_follow.start_relocate_radius_m}))
      start = *s;
  }
  CostMap relaxed;
  const CostMap* plan_cost = &cost;
  if (plan.relax_m > 0.0) {
    CostConfig rc = config.cost;
    rc.robot_radius_m = std::max(0.0, rc.robot_radius_m - plan.relax_m);
    rc.inflation_radius_m = std::max(rc.inflation_radius_m, rc.robot_radius_m);
    if (Result<CostMap> c = CostMap::Compute(map, rc)) {
      relaxed = std::move(*c);
      plan_cost = &relaxed;
    }
  }
  Result<PlanResult> planned = planner.Plan(*plan_cost, start, goal_point);
  out.planning_ms = Ms(t0, Clock::now());
  plan.steps_since_plan = 0;
  plan.force_replan = false;
  if (planned && planned->status == PlanStatus::kSolved) {
    bool accept = true;
    if (periodic) {
      double remaining = cost.SegmentCost(p, plan.path[plan.path_index]);
      for (std::size_t i = plan.path_index; i + 1 < plan.path.size(); ++i) {
        remaining += cost.SegmentCost(plan.path[i], plan.path[i + 1]);
      }
      accept = planned->cost < config.path_follow.periodic_gain * remaining;
    }
    if (accept) {
      plan.path = std::move(planned->path);
      plan.path_index = 0;
      out.new_path = plan.path;
    }
    plan.failures = 0;
  } else if (!periodic) {  // A failed periodic replan keeps the current, still-valid path.
    ++plan.failures;
    plan.path.clear();
    out.failure_note = planned ? "plan failed" : ToString(planned.error());
  }
  return out;
}

// The waypoint d0 ahead along the path, relocated if invalid.
Point2 Navigator::Impl::Waypoint(Point2 p, Point2 goal_point) const {
  Point2 waypoint = goal_point;
  const std::vector<Point2>& path = plan.path;
  if (!path.empty()) {
    double acc = 0.0;
    waypoint = path.back();
    for (std::size_t i = plan.path_index; i + 1 < path.size(); ++i) {
      acc += Distance(path[i], path[i + 1]);
      if (acc >= config.waypoint_lookahead_m) {
        waypoint = path[i + 1];
        break;
      }
    }
  }
  if (Distance(p, goal_point) <= config.waypoint_lookahead_m) waypoint = goal_point;
  if (!cost.IsValidAt(waypoint, plan.relax_m)) {
    if (auto w =
            cost.RelocateIn(reachable, waypoint, config.path_follow.waypoint_relocate_radii_m, p))
      waypoint = *w;
  }
  return waypoint;
}

// The furthest visible point of the remaining path, if it lies beyond the robot's own point.
std::optional<Point2> Navigator::Impl::LineOfSight(Point2 p) const {
  if (!config.smoothing.enabled || plan.path.empty()) return std::nullopt;
  const std::size_t t =
      LineOfSightTarget(cost, plan.path, plan.path_index, p, config.smoothing, plan.relax_m);
  if (t == plan.path_index) return std::nullopt;
  return plan.path[t];
}

// Global path leads: when the straight segment to the waypoint is clear, the line-of-sight
// target (path_smoothing.hpp) or, without one, the waypoint; else the path-following heading;
// else VFH*; else a recovery round.
Navigator::Impl::LocalChoice Navigator::Impl::LocalAction(const Pose2& pose, Point2 waypoint,
                                                          std::string note) {
  const Point2 p = pose.position();
  LocalChoice out{.note = std::move(note)};
  auto append = [&](const char* what) {
    out.note += out.note.empty() ? what : std::string("; ") + what;
  };
  const double bearing = std::atan2(waypoint.y - p.y, waypoint.x - p.x);
  const double step_angle = config.turn_angle_rad;
  const double k = std::round(NormalizeAngle(bearing - episode.heading_origin) / step_angle);
  const double heading = NormalizeAngle(episode.heading_origin + k * step_angle);
  const bool direct = !plan.path.empty() && cost.SegmentValid(p, waypoint, plan.relax_m) &&
                      ForwardFeasible(Pose2{p.x, p.y, heading});
  const std::optional<Point2> sight = direct ? LineOfSight(p) : std::nullopt;
  const std::optional<double> path_heading = direct ? std::nullopt : PathFollowingHeading(pose);
  if (sight) {
    out.action =
        ActionTowards(pose, *sight, config.turn_angle_rad, config.forward_step_m, [&](double yaw) {
          return ForwardFeasible(Pose2{p.x, p.y, yaw});
        });
    append("line of sight");
  } else if (direct) {
    out.action = HeadingAction(pose, bearing);
    append("path");
  } else if (path_heading) {
    out.action = HeadingAction(pose, *path_heading);
    append("path step");
  } else if (VfhDecision d = vfh.Select(map, cost, pose, waypoint, episode.heading_origin);
             d.found) {
    out.action = HeadingAction(pose, d.heading_rad);
    append("vfh*");
  } else {
    out.note = StartRecovery(pose);
    out.recovery = true;
    out.action = Action::kTurnLeft;
    if (!recovery.queue.empty()) {
      out.action = recovery.queue.front();
      recovery.queue.pop_front();
    }
  }
  if (out.action == Action::kMoveForward && !ForwardFeasible(pose)) out.action = Action::kTurnLeft;
  return out;
}

Navigator::Impl::DriveResult Navigator::Impl::Drive(const Pose2& pose, Point2 goal_point,
                                                    std::string note) {
  DriveResult out;
  out.note = std::move(note);
  const Point2 p = pose.position();
  const bool replan = NeedsReplan(p, goal_point);
  const bool periodic = !replan && plan.steps_since_plan >= config.replan_period_steps;
  if (replan || periodic) {
    ReplanOutcome r = Replan(p, goal_point, periodic);
    out.replanned = true;
    out.planning_ms = r.planning_ms;
    out.new_path = std::move(r.new_path);
    if (r.failure_note) out.note = std::move(*r.failure_note);
  }
  ++plan.steps_since_plan;
  out.waypoint = Waypoint(p, goal_point);
  const auto t1 = Clock::now();
  LocalChoice local = LocalAction(pose, out.waypoint, std::move(out.note));
  out.local_ms = Ms(t1, Clock::now());
  out.action = local.action;
  out.note = std::move(local.note);
  out.recovery = local.recovery;
  return out;
}

StepResult Navigator::Impl::Emit(StepContext& s, Action a) {
  StepResult& r = s.r;
  r.action = a;
  episode.last_action = a;
  r.debug.phase = r.debug.phase == NavPhase::kRecovery ? NavPhase::kRecovery : episode.phase;
  r.debug.candidate_index = episode.candidate_index;
  if (Continuous()) {
    r.velocity = ContinuousCommand(s, a);
  } else if (config.continuous_control) {
    VelocityCommand v;
    if (a == Action::kMoveForward) v.linear_mps = config.max_linear_mps;
    if (a == Action::kTurnLeft) v.angular_radps = config.max_angular_radps;
    if (a == Action::kTurnRight) v.angular_radps = -config.max_angular_radps;
    r.velocity = v;
  }
  r.debug.timings.total_ms = Ms(s.start, Clock::now());
  return r;
}

// Driving steps track the remaining global path (or the straight line to the waypoint without
// one); the turns and steps of scanning and recovery become one period's turn or move.
VelocityCommand Navigator::Impl::ContinuousCommand(StepContext& s, Action a) {
  TrackCommand c;
  if (s.track) {
    std::vector<Point2> path;
    if (plan.path_index < plan.path.size()) {
      path.assign(plan.path.begin() + static_cast<std::ptrdiff_t>(plan.path_index),
                  plan.path.end());
    } else {
      path = {s.pose.position(), s.r.debug.waypoint};
    }
    c = tracker.Track(s.pose, path, map, cost, plan.relax_m);
  } else if (a == Action::kMoveForward) {
    c = tracker.Straight(config.forward_step_m, s.pose, cost, plan.relax_m);
  } else if (a == Action::kTurnLeft || a == Action::kTurnRight) {
    c = tracker.Turn(a == Action::kTurnLeft ? config.turn_angle_rad : -config.turn_angle_rad);
  } else {
    c = tracker.Stop();
  }
  std::string& note = s.r.debug.note;
  note += (note.empty() ? "rpp: " : "; rpp: ") + std::string(ToString(c.mode));
  return c.velocity;
}

StepResult Navigator::Impl::RecoverNow(StepContext& s) {
  s.r.debug.note = StartRecovery(s.pose);
  s.r.debug.phase = NavPhase::kRecovery;
  const Action a = recovery.queue.empty() ? Action::kTurnLeft : recovery.queue.front();
  if (!recovery.queue.empty()) recovery.queue.pop_front();
  return Emit(s, a);
}

Navigator::Impl::Verdict Navigator::Impl::CheckLocalization(StepContext& s) {
  const GridFrame& f = map.frame();
  if (!FinitePose(s.pose) || !f.Contains(f.WorldToCellUnchecked(s.pose.position()))) {
    return Finish(s, NavStatus::kFailed, FailureReason::kLocalizationLost,
                  "pose is not finite or outside the map");
  }
  if (!episode.started) {
    episode.started = true;
    episode.heading_origin = s.pose.yaw;
  }
  return std::nullopt;
}

// Pose jump: do not trust this frame for mapping or collision; replan from the new pose.
bool Navigator::Impl::HandlePoseJump(StepContext& s) {
  if (!episode.last_pose ||
      Distance(episode.last_pose->position(), s.pose.position()) <= config.recovery.pose_jump_m) {
    return false;
  }
  s.r.debug.pose_jump = true;
  s.r.debug.note = "pose jump: replanning";
  ResetNavigation();
  return true;
}

// Collision after a blocked forward step: mark it, growing with consecutive collisions.
// Continuous mode: after a command that drove forward, with a threshold of half its distance.
void Navigator::Impl::HandleCollision(const StepContext& s) {
  const bool continuous = Continuous();
  const bool drove =
      continuous ? tracker.last().linear_mps > 0.0 : episode.last_action == Action::kMoveForward;
  if (!drove || !episode.last_pose) return;
  const double moved = Distance(episode.last_pose->position(), s.pose.position());
  const double threshold =
      continuous ? std::min(config.collision_displacement_m,
                            0.5 * tracker.last().linear_mps * config.tracker.control_period_s)
                 : config.collision_displacement_m;
  if (s.obs.last_action_collided || moved < threshold) {
    episode.collision_streak =
        std::min(episode.collision_streak + 1, config.recovery.max_collision_streak);
    map.MarkCollision(*episode.last_pose, 2 * episode.collision_streak - 1);
    plan.force_replan = true;
  } else {
    episode.collision_streak = 0;
  }
}

Navigator::Impl::Verdict Navigator::Impl::UpdateMap(StepContext& s, bool jump) {
  const auto t0 = Clock::now();
  bool frame_ok = false;
  if (!jump) {
    Result<IntegrationStats> stats = map.Integrate(s.obs.depth, s.obs.intrinsics, s.pose);
    frame_ok = stats.has_value() && (stats->pixels_valid + stats->pixels_max_range) > 0;
  }
  s.r.debug.frame_used = frame_ok;
  s.r.debug.timings.map_update_ms = Ms(t0, Clock::now());
  if (frame_ok) {
    episode.bad_frames = 0;
  } else if (!jump && ++episode.bad_frames >= config.recovery.max_bad_frames) {
    return Finish(s, NavStatus::kFailed, FailureReason::kSensorFailure,
                  std::to_string(episode.bad_frames) + " consecutive unusable depth frames");
  }
  return std::nullopt;
}

// The cost map follows the occupancy map's revision; the reachable cells follow the robot.
void Navigator::Impl::UpdateCost(StepContext& s) {
  const auto t1 = Clock::now();
  const Point2 p = s.pose.position();
  if (map.revision() != cost_revision || reachable.rows == 0) {
    Result<CostMap> cm = CostMap::Compute(map, config.cost);
    if (cm) cost = std::move(*cm);
    UpdateReachable(p);
    cost_revision = map.revision();
  } else if (reachable_relax_m != plan.relax_m) {
    UpdateReachable(p);
  } else if (episode.last_pose && episode.last_pose->position() != p) {
    const Cell c = cost.frame().WorldToCellUnchecked(p);
    if (!cost.frame().Contains(c) || reachable.at(c) == 0) UpdateReachable(p);
  }
  s.r.debug.timings.distance_field_ms = Ms(t1, Clock::now());
}

// Verification: from the first proximity threshold on, detect and confirm the target.
void Navigator::Impl::UpdateTarget(StepContext& s) {
  const VerificationConfig& vc = config.verification;
  const Point2 waypoint = candidates[static_cast<std::size_t>(episode.candidate_index)].position;
  TargetPerception::Targets found = targets.Perceive(s.obs);
  if (!found.note.empty()) s.r.debug.perception = std::move(found.note);
  std::optional<Sighting> sighting =
      TargetPerception::Strongest(targets.NearCandidate(std::move(found.accepted), waypoint));
  ForgetRejected(found.rejected_at);
  std::optional<Point2> centroid;
  if (sighting) centroid = sighting->centroid;
  if (centroid && !verify.target && Distance(*centroid, waypoint) > vc.max_target_offset_m) {
    centroid.reset();  // Far from where the reasoner put the goal: likely a false positive.
  }
  if (centroid && verify.target &&
      Distance(*centroid, *verify.target) > vc.same_target_factor * vc.confirmation_radius_m) {
    centroid.reset();  // Not the object we are approaching.
  }
  if (!centroid) return;
  ++verify.detections;
  verify.sightings.push_back(*centroid);
  const int agreeing = SightingsNear(*centroid);
  if (!verify.target && agreeing < vc.confirmations) return;
  if (verify.target && Distance(*centroid, *verify.target) > vc.confirmation_radius_m) {
    // Another place near the target (a neighbour given the target's category by a confused
    // frame, or another side of a large object): the place seen more often is the target.
    if (agreeing < SightingsNear(*verify.target)) return;
    verify.target_surface.clear();
  }
  verify.target = centroid;
  // Keep the surface seen so far (the nearest side matters for the stand-off), bounded.
  std::vector<Point2>& surface = verify.target_surface;
  surface.insert(surface.end(), sighting->surface.begin(), sighting->surface.end());
  const auto keep = static_cast<std::size_t>(vc.max_target_surface_points);
  if (surface.size() > keep) {
    surface.erase(surface.begin(), surface.end() - static_cast<std::ptrdiff_t>(keep));
  }
  if (episode.phase != NavPhase::kApproachTarget) {
    episode.phase = NavPhase::kApproachTarget;
    ResetNavigation();
    episode.goal.reset();
  }
}

// Recovery rounds exhausted: the next ranked candidate, or a clear no-progress ending.
Navigator::Impl::Verdict Navigator::Impl::NextCandidateOrGiveUp(StepContext& s, const char* note) {
  if (NextCandidate(s.obs.step)) {
    s.r.debug.note = note;
    return std::nullopt;
  }
  return Finish(
      s, NavStatus::kFailed, FailureReason::kNoProgress,
      "no progress after " + std::to_string(recovery.rounds_without_progress) + " recovery rounds");
}

// Progress check (not while scanning or executing a recovery), then the recovery queue.
Navigator::Impl::Verdict Navigator::Impl::CheckProgress(StepContext& s) {
  const RecoveryConfig& rc = config.recovery;
  const Point2 p = s.pose.position();
  if (recovery.queue.empty() && episode.phase != NavPhase::kVerifyScan) {
    recovery.history.push_back(p);
    while (static_cast<int>(recovery.history.size()) > rc.progress_window_steps)
      recovery.history.pop_front();
    if (recovery.rounds_without_progress > 0 &&
        Distance(p, recovery.anchor) > rc.progress_reset_m) {
      recovery.rounds_without_progress = 0;
      plan.relax_m = 0.0;
    }
    if (static_cast<int>(recovery.history.size()) >= rc.progress_window_steps &&
        Distance(recovery.history.front(), p) < rc.progress_min_m) {
      if (recovery.rounds_without_progress >= rc.max_rounds) {
        if (Verdict end = NextCandidateOrGiveUp(s, "no progress: next candidate")) return end;
      } else {
        s.r.debug.note = StartRecovery(s.pose);
        s.r.debug.phase = NavPhase::kRecovery;
      }
    }
  }
  // Recoveries started by the local planner or by planning failures count too: never cycle
  // through them until the step limit.
  if (recovery.queue.empty() && recovery.rounds_without_progress > rc.max_rounds) {
    if (Verdict end = NextCandidateOrGiveUp(s, "recovery exhausted: next candidate")) return end;
  }
  s.r.debug.recovery_round = recovery.rounds_without_progress;
  if (recovery.queue.empty()) return std::nullopt;
  Action a = recovery.queue.front();
  recovery.queue.pop_front();
  if (a == Action::kMoveForward && !ForwardFeasible(s.pose)) a = Action::kTurnLeft;
  s.r.debug.phase = NavPhase::kRecovery;
  return Emit(s, a);
}

// At the second threshold: turn a full circle, then give up on this candidate.
Navigator::Impl::Verdict Navigator::Impl::ScanStep(StepContext& s) {
  const GoalCandidate& cand = candidates[static_cast<std::size_t>(episode.candidate_index)];
  const int turns = config.vfh.headings;
  if (verify.scan_turns < turns) {
    ++verify.scan_turns;
    s.r.debug.goal = episode.goal.value_or(cand.position);
    s.r.debug.note = "scan " + std::to_string(verify.scan_turns) + "/" + std::to_string(turns);
    return Emit(s, Action::kTurnLeft);
  }
  // Around an unreachable waypoint, another side may show what this one did not.
  if (verify.waypoint_side && WaypointSide()) return std::nullopt;
  if (NextCandidate(s.obs.step)) return std::nullopt;
  return Finish(s, NavStatus::kFailed, FailureReason::kTargetNotFound,
                "'" + category + "' not seen after the 360-degree scan at candidate " +
                    std::to_string(episode.candidate_index + 1) + " of " +
                    std::to_string(candidates.size()));
}

// The stand-off point of a detected target (or, without one, the closest approach point).
Navigator::Impl::GoalChoice Navigator::Impl::StandoffGoal(StepContext& s) {
  const VerificationConfig& vc = config.verification;
  const Point2 p = s.pose.position();
  if (DistanceToTarget(p) <= StopDistance()) {
    s.r.debug.goal = p;
    return {.verdict = Finish(s, NavStatus::kReached, FailureReason::kNone,
                              "'" + category + "' verified; stopped at stand-off, " +
                                  Metres(DistanceToTarget(p)) + " from its seen surface")};
  }
  std::optional<Point2> standoff;
  if (episode.goal && DistanceToTarget(*episode.goal) <= StopDistance() + kDistanceEps &&
      cost.IsValidAt(*episode.goal)) {
    standoff = episode.goal;  // Keep a still-good stand-off: the estimate jitters.
  } else {
    standoff = StandoffPoint(p);
  }
  if (!standoff && RelaxClearanceOnce(p)) standoff = StandoffPoint(p);
  verify.standoff_is_approach = !standoff;
  if (!standoff && verify.side_goal) standoff = verify.side_goal;
  if (!standoff) {
    // No reachable stand-off yet (furniture may hide the way): get as close as possible and
    // look again from there. Arriving there is not a success.
    standoff = cost.RelocateIn(reachable, *verify.target,
                               {vc.success_distance_m, vc.approach_radius_m}, p);
  }
  if (!standoff) standoff = AnotherSide(p);
  if (standoff) return {.goal = standoff};
  if (NextCandidate(s.obs.step)) return {};
  return {.verdict = Finish(s, NavStatus::kFailed, FailureReason::kGoalUnreachable,
                            "detected target has no reachable stand-off point")};
}

// The goal moved to a valid cell connected to the robot, or what to do without one.
Navigator::Impl::GoalChoice Navigator::Impl::RelocateGoal(StepContext& s, Point2 raw) {
  const std::vector<double>& radii = config.path_follow.goal_relocate_radii_m;
  std::optional<Point2> g = cost.RelocateIn(reachable, raw, radii, episode.goal);
  if (!g && RelaxClearanceOnce(s.pose.position())) {
    g = cost.RelocateIn(reachable, raw, radii, episode.goal);
    s.r.debug.note = "goal unreachable: relaxed clearance";
  }
  if (g) {
    plan.unreachable_count = 0;
    return {.goal = g};
  }
  const RecoveryConfig& rc = config.recovery;
  ++plan.unreachable_count;
  const bool waypoint_goal = episode.phase != NavPhase::kApproachTarget;
  if (plan.unreachable_count >= rc.max_unreachable_replans && waypoint_goal) {
    if (std::optional<Point2> side = WaypointSide()) {
      s.r.debug.note = "waypoint unreachable: another side";
      return {.goal = side};
    }
  }
  if (plan.unreachable_count >= rc.max_unreachable_replans &&
      recovery.rounds_without_progress < rc.max_rounds) {
    // Marks from a collision or a misread frame may have sealed the robot in: recover (clear
    // stale obstacles, look around, back off) before calling the goal unreachable.
    plan.unreachable_count = 0;
    s.r.debug.goal = raw;
    return {.verdict = RecoverNow(s)};
  }
  if (plan.unreachable_count >= rc.max_unreachable_replans) {
    if (NextCandidate(s.obs.step)) return {};
    return {.verdict =
                Finish(s, NavStatus::kFailed, FailureReason::kGoalUnreachable,
                       "no valid cell connected to the robot within " + Metres(radii.back()) +
                           " of candidate " + std::to_string(episode.candidate_index + 1))};
  }
  s.r.debug.note = "goal unreachable: re-observe";
  s.r.debug.goal = raw;
  return {.verdict = Emit(s, Action::kTurnLeft)};
}

// With this step's goal: phase transitions by distance, arrival, then drive.
Navigator::Impl::Verdict Navigator::Impl::OnGoal(StepContext& s, Point2 raw, Point2 g) {
  const VerificationConfig& vc = config.verification;
  const Point2 p = s.pose.position();
  NavPhase& phase = episode.phase;
  // A stand-off moved by the safety check is only an approach point, not a stand-off.
  if (phase == NavPhase::kApproachTarget && Distance(g, raw) > 0.5 * cost.frame().resolution_m) {
    verify.standoff_is_approach = true;
  }
  episode.goal = g;
  s.r.debug.goal = g;
  const double dist = Distance(p, g);
  if (phase == NavPhase::kNavigate && config.verify_target && dist <= vc.first_threshold_m) {
    phase = NavPhase::kVerifyApproach;
  }
  const bool at_goal = dist <= config.goal_tolerance_m;
  // The stop itself is StandoffGoal's (within the stop distance). Near a stand-off point but
  // not yet within it: drive on. Near an approach point: as close as the map allows.
  if (phase == NavPhase::kApproachTarget && at_goal && verify.standoff_is_approach) {
    // As close as the map allows, still beyond the stop distance.
    if (++verify.out_of_reach_turns > config.vfh.headings) {  // A full turn of looking.
      if (std::optional<Point2> side = AnotherSide(p)) {
        verify.side_goal = side;
        verify.out_of_reach_turns = 0;
        ResetNavigation();
        s.r.debug.note = "target out of reach: another side";
        return Emit(s, Action::kTurnLeft);
      }
      if (NextCandidate(s.obs.step)) return std::nullopt;
      return Finish(s, NavStatus::kFailed, FailureReason::kGoalUnreachable,
                    "the nearest reachable point is " + std::to_string(DistanceToTarget(p)) +
                        " m from the detected '" + category + "' (beyond the stop distance " +
                        Metres(StopDistance()) + ")");
    }
    s.r.debug.note = "target out of reach: re-observe";
    return Emit(s, Action::kTurnLeft);
  }
  if (phase == NavPhase::kVerifyApproach && (dist <= vc.second_threshold_m || at_goal)) {
    phase = NavPhase::kVerifyScan;
    verify.scan_turns = 0;
    return std::nullopt;
  }
  if (phase == NavPhase::kNavigate && !config.verify_target && at_goal) {
    return Finish(s, NavStatus::kReached, FailureReason::kNone, "waypoint reached");
  }
  if (plan.failures >= config.recovery.max_unreachable_replans) {
    plan.failures = 0;
    s.r.debug.note = StartRecovery(s.pose);
    s.r.debug.phase = NavPhase::kRecovery;
    if (!recovery.queue.empty()) {
      const Action a = recovery.queue.front();
      recovery.queue.pop_front();
      return Emit(s, a);
    }
  }
  DriveResult d = Drive(s.pose, g, std::move(s.r.debug.note));
  StepDebug& debug = s.r.debug;
  debug.note = std::move(d.note);
  debug.waypoint = d.waypoint;
  debug.replanned = d.replanned;
  debug.timings.planning_ms = d.planning_ms;
  debug.timings.local_ms = d.local_ms;
  if (!d.new_path.empty()) debug.path = std::move(d.new_path);
  if (d.recovery) debug.phase = NavPhase::kRecovery;
  s.track = !d.recovery;
  return Emit(s, d.action);
}

// The approach point of the candidate's waypoint (approach.hpp), chosen again every step (the
// map changes what is reachable and what the robot has seen); nullopt: relocate the waypoint.
std::optional<Point2> Navigator::Impl::WaypointApproach(Point2 robot, Point2 raw) const {
  const WaypointApproachConfig& wa = config.waypoint_approach;
  if (!wa.enabled || config.paper_mode) return std::nullopt;
  return ApproachWaypoint(cost, reachable, walls, robot, raw, episode.goal, wa);
}

// A waypoint without a reachable cell near it: the next approach point around it, on another
// side than those tried (approach.hpp), or nullopt when none is left.
std::optional<Point2> Navigator::Impl::WaypointSide() {
  const SideRetryConfig& sr = config.verification.side_retry;
  if (config.paper_mode || static_cast<int>(verify.waypoint_sides.size()) >= sr.max_retries)
    return std::nullopt;
  const Point2 waypoint = candidates[static_cast<std::size_t>(episode.candidate_index)].position;
  std::optional<Point2> side =
      WaypointFromAnotherSide(cost, reachable, walls, waypoint, verify.waypoint_sides, sr);
  if (!side) return std::nullopt;
  VerifyState next = std::move(verify);  // Keeps the sightings and the sides tried so far.
  next.waypoint_sides.push_back(*side);
  next.waypoint_side = side;
  next.scan_turns = 0;
  RestartTowardsCandidate(std::move(next));
  return side;
}

Navigator::Impl::Verdict Navigator::Impl::GoalStep(StepContext& s) {
  Point2 raw = candidates[static_cast<std::size_t>(episode.candidate_index)].position;
  if (episode.phase == NavPhase::kApproachTarget && verify.target) {
    GoalChoice standoff = StandoffGoal(s);
    if (!standoff.goal) return standoff.verdict;
    raw = *standoff.goal;
  } else if (verify.waypoint_side) {
    raw = *verify.waypoint_side;
  } else if (std::optional<Point2> approach = WaypointApproach(s.pose.position(), raw)) {
    plan.unreachable_count = 0;
    return OnGoal(s, *approach, *approach);
  }
  GoalChoice g = RelocateGoal(s, raw);
  if (!g.goal) return g.verdict;
  return OnGoal(s, raw, *g.goal);
}

// Each handler either decides the step or changes the phase or candidate and asks again.
StepResult Navigator::Impl::DecideForCandidate(StepContext& s) {
  for (int guard = 0; guard < kMaxPhaseChanges; ++guard) {
    Verdict v = episode.phase == NavPhase::kVerifyScan ? ScanStep(s) : GoalStep(s);
    if (v) return *v;
  }
  return Finish(s, NavStatus::kFailed, FailureReason::kGoalUnreachable, "no candidate left");
}

StepResult Navigator::Impl::Step(const Observation& obs) {
  if (episode.terminal) {
    StepResult t = episode.terminal_result;
    t.debug.timings = {};
    return t;
  }
  StepContext s{.obs = obs, .pose = obs.pose, .start = Clock::now(), .r = {}};
  s.r.debug.candidate_index = episode.candidate_index;
  if (Verdict end = CheckLocalization(s)) return *end;
  const bool jump = HandlePoseJump(s);
  if (!jump) HandleCollision(s);
  if (Verdict end = UpdateMap(s, jump)) return *end;
  UpdateCost(s);
  episode.last_pose = s.pose;
  if (obs.step >= config.max_steps - 1) {
    return Finish(s, NavStatus::kFailed, FailureReason::kStepLimit,
                  "step limit " + std::to_string(config.max_steps) + " reached");
  }
  const NavPhase phase = episode.phase;
  const bool en_route = config.verification.detect_en_route && !config.paper_mode;
  if (config.verify_target &&
      (phase == NavPhase::kVerifyApproach || phase == NavPhase::kVerifyScan ||
       phase == NavPhase::kApproachTarget || (phase == NavPhase::kNavigate && en_route))) {
    UpdateTarget(s);
  }
  s.r.debug.target = verify.target;
  if (verify.target) s.r.debug.target_distance_m = DistanceToTarget(s.pose.position());
  if (Verdict v = CheckProgress(s)) return *v;
  return DecideForCandidate(s);
}

Result<Navigator> Navigator::Create(const OccupancyGrid& static_map,
                                    std::vector<GoalCandidate> candidates,
                                    const std::string& target_category,
                                    const NavigatorConfig& config, Perception perception) {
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
                                          target_category, std::move(perception)));
}

Navigator::Navigator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Navigator::~Navigator() = default;
Navigator::Navigator(Navigator&&) noexcept = default;
Navigator& Navigator::operator=(Navigator&&) noexcept = default;

StepResult Navigator::Step(const Observation& observation) { return impl_->Step(observation); }
const OccupancyMap& Navigator::map() const { return impl_->map; }
const NavigatorConfig& Navigator::config() const { return impl_->config; }
const std::vector<GoalCandidate>& Navigator::candidates() const { return impl_->candidates; }
int Navigator::reasoned_candidates() const { return impl_->reasoned_candidates; }

NavigatorAgent::NavigatorAgent(OccupancyGrid static_map, CandidateProvider provider,
                               NavigatorConfig config, std::string name, Perception perception)
    : static_map_(std::move(static_map)),
      provider_(std::move(provider)),
      config_(std::move(config)),
      name_(std::move(name)),
      perception_(std::move(perception)) {}
NavigatorAgent::~NavigatorAgent() = default;

Status NavigatorAgent::Reset(const GoalSpec& goal, const Observation& first) {
  navigator_.reset();
  last_ = StepResult{};
  if (!provider_) return MakeError(ErrorCode::kFailedPrecondition, "no candidate provider");
  RN_ASSIGN_OR_RETURN(std::vector<GoalCandidate> candidates, provider_(goal, first));
  Perception perception = perception_;
  if (goal.kind != GoalKind::kObject) {
    RN_ASSIGN_OR_RETURN(GoalMatcher matcher, GoalMatcher::Create(goal, perception.rooms));
    perception.goal = std::make_shared<const GoalMatcher>(std::move(matcher));
  }
  RN_ASSIGN_OR_RETURN(Navigator nav, Navigator::Create(static_map_, std::move(candidates),
                                                       goal.category, config_, perception));
  navigator_.emplace(std::move(nav));
  return OkStatus();
}

Action NavigatorAgent::Act(const Observation& observation) {
  if (!navigator_) return Action::kStop;
  last_ = navigator_->Step(observation);
  return last_.action;
}

}  // namespace reasonnavi::executor
