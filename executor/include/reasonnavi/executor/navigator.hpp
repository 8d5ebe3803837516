// reasonnavi/executor/navigator.hpp
//
// The online executor's step API (docs/design.md §3.6, local navigation): one observation in, one
// action (or a velocity command) out. Per step: update the occupancy map from depth; replan the
// global path every T steps, or at once when the path is invalidated, the goal moved or the
// robot is off it; take the waypoint d0 ahead; relocate an occupied waypoint/goal to the nearest
// valid cell connected to the robot; VFH* picks the heading (following the path directly while
// its next segment is clear, so the global path leads through narrow doors); progress check
// with round-robin recovery (re-observe, spin, turn around, relaxed replan) and a clear give-up.
// Target verification as in the paper: from the first proximity threshold detect every step;
// if not seen, approach to the second threshold; if still not seen, scan 360 degrees; on a
// detection, back-project the masked depth pixels, take the centroid (the target's identity
// across frames), head for the nearest reachable stand-off point within the stop distance of the
// seen surface (success distance minus a margin for the estimate's error), and stop at the first
// pose within that distance. Beyond the paper (off in
// paper mode) a failed verification moves on to the next ranked candidate while steps remain.
//
// Detections come from a Detector when one is given (Perception below), else from
// Observation::detections; a detection without a mask gets one from the Segmenter, and without a
// Segmenter it is ignored (noted in StepDebug::perception) unless
// verification.box_mask_fallback says to use its whole box.
//
// The executor depends on core only: it receives the static map and goal points, never a bundle,
// and makes no network call.
//
// Example:
//   RN_ASSIGN_OR_RETURN(Navigator nav, Navigator::Create(grid, {{.position = waypoint}}, "bed"));
//   for (;;) {
//     StepResult r = nav.Step(observation);
//     if (r.status != NavStatus::kRunning) break;
//     observation = robot.Execute(r.action);
//   }
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/habitat.hpp"
#include "reasonnavi/core/perception.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/approach.hpp"
#include "reasonnavi/executor/cost_map.hpp"
#include "reasonnavi/executor/depth_segmenter.hpp"
#include "reasonnavi/executor/global_planner.hpp"
#include "reasonnavi/executor/goal_match.hpp"
#include "reasonnavi/executor/occupancy_map.hpp"
#include "reasonnavi/executor/path_smoothing.hpp"
#include "reasonnavi/executor/path_tracker.hpp"
#include "reasonnavi/executor/vfh_star.hpp"

namespace reasonnavi::executor {

struct VerificationConfig {
  double first_threshold_m = 2.0;   // Start detecting every step within this of the waypoint [m].
  double second_threshold_m = 0.5;  // Approach this close before the 360-degree scan [m].
  // Task success radius around the object [m].
  double success_distance_m = kHabitatObjectNav.success_distance_m;
  // The stop rule: the robot stops at the first pose whose estimated distance to the target
  // (its nearest seen surface point) is at most success_distance_m - stop_margin_m, and never
  // beyond it. The margin bounds the estimate's error against the true footprint: measured on
  // the executor bench (spl_losses.md) at mean 0.000, p95 0.023, max 0.026 m with simulated
  // depth; 0.05 m (one map cell) is about twice that. Raise it for noisier depth or masks [m].
  double stop_margin_m = 0.05;
  double min_score = 0.5;               // Detections below this score are ignored.
  int min_mask_pixels = 10;             // Fewer valid masked depth pixels: ignore the detection.
  int confirmations = 2;                // Consistent detections needed before committing.
  double confirmation_radius_m = 0.75;  // Detections this close count as the same object [m].
  double max_target_offset_m = 5.0;  // Targets farther than this from the waypoint are ignored [m].
  // A detection farther than this many confirmation radii from the target is another object.
  double same_target_factor = 2.0;
  double approach_radius_m = 2.0;       // Without a stand-off, approach the target within this [m].
  int surface_points = 48;              // Surface points kept per detection.
  int max_target_surface_points = 192;  // Surface points kept over all detections.
  double min_depth_margin_m = 1e-4;     // Depth within this above min_depth is ignored [m].
  double max_depth_margin_m = 1e-3;     // Depth within this below max_depth is ignored [m].
  // A detection without a mask and no Segmenter: false = ignored (StepDebug::perception counts
  // it); true = its whole box is the mask (the per-axis median then takes the box's dominant
  // surface, which may be the background behind a thin object).
  bool box_mask_fallback = false;
  // Beyond the paper (off in paper mode): detect on every step from the start, not only within
  // the first threshold, so a target seen on the way (through a door, across a room) is
  // approached at once.
  bool detect_en_route = true;
  // Image and text goals (one instance): a detection farther than this from the candidate the
  // robot heads for, outside the candidate's room, is remembered, not confirmed, and visited as
  // one more candidate once none is left (GoalMatcher::NearCandidate). Paper mode has no next
  // candidate, so such a far twin is never visited there [m].
  double near_candidate_m = 2.5;
  // Beyond the paper: an approach point that leaves the target beyond success distance is
  // retried from other sides of the object before the target counts as unreachable.
  SideRetryConfig side_retry;
};

struct RecoveryConfig {
  int progress_window_steps = 20;  // Net displacement is measured over this many actions.
  double progress_min_m = 0.5;
  double clear_radius_m = 1.0;        // Round 1: stale obstacles cleared within this [m].
  int max_rounds = 6;                 // Give up after this many rounds without progress.
  double relaxed_clearance_m = 0.03;  // Round 4: validity relaxed by this [m].
  int max_bad_frames = 8;             // Consecutive unusable depth frames before giving up.
  double pose_jump_m = 0.75;          // A larger displacement in one step is a pose jump [m].
  int max_unreachable_replans = 3;    // Planner failures in a row before the goal is unreachable.
  double progress_reset_m = 1.0;      // Moving this far from a round's start resets the count [m].
  int max_collision_streak = 3;       // Collision marks grow up to 2 * this - 1 cells.
  int back_off_steps = 2;             // Round 3: forward steps after turning around.
};

// Tracking and following the global path.
struct PathFollowConfig {
  int track_window_points = 60;  // Path points searched for the robot's closest point.
  int check_stride_points = 2;   // Every n-th remaining path point is re-checked for validity.
  double goal_moved_m = 0.1;     // Replan when the path ends farther than this from the goal [m].
  // A periodic replan replaces a still-valid path only below this share of its remaining cost.
  double periodic_gain = 0.9;
  int heading_window_points = 80;        // Path points the path-following heading scores.
  double lateral_weight = 2.0;           // Progress lost per metre of distance from the path [m/m].
  double min_advance_m = 0.05;           // The path-following heading must advance this much [m].
  double turn_penalty_m = 0.01;          // Progress lost per turn needed to face a heading [m].
  double start_relocate_radius_m = 0.5;  // An invalid start moves to a reachable cell within [m].
  std::vector<double> waypoint_relocate_radii_m = {0.5, 1.0};  // Tried in order [m].
  std::vector<double> goal_relocate_radii_m = {1.0, 2.0};      // Tried in order [m].
  double reachable_seed_radius_m = 0.5;  // The robot's component is seeded within this [m].
  // Starting inside the inflated band, a forward step must keep this share of the robot radius.
  double graze_clearance_share = 0.5;
};

struct NavigatorConfig {
  OccupancyMapConfig map;
  CostConfig cost;
  PlannerConfig planner;
  VfhConfig vfh;
  VerificationConfig verification;
  RecoveryConfig recovery;
  PathFollowConfig path_follow;
  SmoothingConfig smoothing;  // Line-of-sight following (path_smoothing.hpp).
  // Beyond the paper (off in paper mode): where to stand for a waypoint (approach.hpp).
  WaypointApproachConfig waypoint_approach;
  int replan_period_steps = 8;         // T.
  double off_path_m = 0.5;             // Replan when farther than this from the path [m].
  double waypoint_lookahead_m = 0.75;  // d0.
  double goal_tolerance_m = 0.25;      // Stateful xy goal checker [m].
  double turn_angle_rad = kHabitatObjectNav.turn_angle_rad();  // [rad]
  double forward_step_m = kHabitatObjectNav.forward_step_m;    // [m]
  double collision_displacement_m = 0.05;  // A forward step shorter than this is a collision.
  // Episode step limit (the executor stops before it).
  int max_steps = kHabitatObjectNav.max_steps;
  int next_candidate_min_steps_left = 2;  // No next candidate with fewer steps left.
  bool paper_mode = false;          // Off: try the next ranked candidate after a failed check.
  bool verify_target = true;        // Off: stop at the waypoint (PointNav-style).
  bool continuous_control = false;  // Also emit a VelocityCommand (fixed speed per action).
  double max_linear_mps = 0.5;
  double max_angular_radps = 1.0;
  // kContinuous: StepResult::velocity is the PathTracker's command (path_tracker.hpp): regulated
  // pure pursuit on the global path while driving, VFH* as its safety layer; the turns and steps
  // of recovery and scanning as rate-limited turns/moves within one period. The action stays
  // the discrete decision (logs); kStop still ends the episode.
  ControlMode control = ControlMode::kDiscrete;
  PathTrackerConfig tracker;
};

// Errors: kInvalidArgument naming the field (e.g. "path_follow.goal_moved_m").
Status Validate(const PathFollowConfig& config);
// Errors: kInvalidArgument naming the field (e.g. "recovery.max_rounds").
Status Validate(const NavigatorConfig& config);

// A goal point, ranked best first by whoever produced it (a reasoner, the cache, a person).
struct GoalCandidate {
  Point2 position;  // World [m].
  double score = 1.0;
  std::string label;  // Where it came from (e.g. "room 3 node 7"), for logs.
};

enum class NavStatus : std::uint8_t { kRunning, kReached, kFailed };

enum class FailureReason : std::uint8_t {
  kNone,
  kGoalUnreachable,   // No valid cell connected to the robot near any candidate.
  kTargetNotFound,    // Verification scanned every candidate without a detection.
  kNoProgress,        // Recovery rounds exhausted.
  kSensorFailure,     // Too many consecutive unusable depth frames.
  kLocalizationLost,  // The pose left the map.
  kStepLimit,         // The episode step limit was reached.
};

std::string_view ToString(NavStatus status);
std::string_view ToString(FailureReason reason);

enum class NavPhase : std::uint8_t {
  kNavigate,        // Towards the current candidate, beyond the first threshold.
  kVerifyApproach,  // Within the first threshold: detect each step, approach.
  kVerifyScan,      // At the second threshold: 360-degree scan.
  kApproachTarget,  // Detected: going to the stand-off point.
  kRecovery,
  kDone,
};

std::string_view ToString(NavPhase phase);

// Per-step compute [ms] (wall clock; figures belong in bench/, not in tests).
struct StepTimings {
  double map_update_ms = 0.0;
  double distance_field_ms = 0.0;
  double planning_ms = 0.0;  // 0 on steps without a replan.
  double local_ms = 0.0;     // VFH*.
  double total_ms = 0.0;
};

struct StepDebug {
  NavPhase phase = NavPhase::kNavigate;
  int candidate_index = 0;
  Point2 goal;               // The (relocated) current goal [m].
  Point2 waypoint;           // d0 ahead on the path [m].
  std::vector<Point2> path;  // Current global path (only on replan steps; else empty).
  bool replanned = false;
  bool frame_used = false;  // Depth integrated this step.
  bool pose_jump = false;
  int recovery_round = 0;
  std::optional<Point2> target;  // Back-projected target centroid, once detected.
  // Once detected: the robot's distance to the target's nearest seen surface point, the
  // estimate the stop decision uses [m].
  std::optional<double> target_distance_m;
  std::string note;  // Human-readable, e.g. "recovery: spin".
  // Verification steps: what perception did, e.g. "detector: <error>" or "2 detections
  // without a mask ignored (no segmenter)"; empty when all went well.
  std::string perception;
  StepTimings timings;
};

struct StepResult {
  Action action = Action::kStop;
  // With config.continuous_control or ControlMode::kContinuous.
  std::optional<VelocityCommand> velocity;
  NavStatus status = NavStatus::kRunning;
  FailureReason reason = FailureReason::kNone;
  std::string message;  // Why it ended (terminal steps).
  StepDebug debug;
};

// Where the navigator's detections come from. Both optional; shared only within one episode
// (the interfaces are not thread-safe).
struct Perception {
  std::shared_ptr<Detector> detector;    // nullptr: Observation::detections.
  std::shared_ptr<Segmenter> segmenter;  // Masks for detections without one; nullptr: none.
  // kDepth: the segmenter replaces every mask of a goal-category detection (to evaluate it
  // against the simulator's masks). A detection it cannot segment is dropped.
  MaskSource masks = MaskSource::kGroundTruth;
  // Instance goals (image, text): detections that contradict the goal are dropped. nullptr:
  // every detection of the category counts. NavigatorAgent::Reset sets it from the goal.
  std::shared_ptr<const GoalMatcher> goal;
  // The site's rooms (world frame), for a text goal's room and neighbour checks
  // (GoalMatcher::Create); empty: no such check.
  std::vector<Room> rooms;
};

// Not thread-safe; one per episode. Move-only.
class Navigator {
 public:
  // `candidates` ranked best first (at least one); `target_category` is matched against
  // Detection::category (case-insensitive). Errors: kInvalidArgument (bad grid, config, no
  // candidates, an empty category while verify_target is on).
  static Result<Navigator> Create(const OccupancyGrid& static_map,
                                  std::vector<GoalCandidate> candidates,
                                  const std::string& target_category,
                                  const NavigatorConfig& config = {}, Perception perception = {});
  ~Navigator();
  Navigator(Navigator&&) noexcept;
  Navigator& operator=(Navigator&&) noexcept;

  // One decision. After a terminal status every further call returns kStop with that status.
  // Never fails: bad frames, pose jumps and unreachable goals are handled and reported.
  StepResult Step(const Observation& observation);

  const OccupancyMap& map() const;
  const NavigatorConfig& config() const;
  const std::vector<GoalCandidate>& candidates() const;
  // How many of candidates() the reasoner gave: the first ones. Later ones are the navigator's
  // own (an instance goal's remembered far sighting).
  int reasoned_candidates() const;

 private:
  struct Impl;
  explicit Navigator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Produces the ranked candidates of an episode (the cache, a reasoner, an oracle).
using CandidateProvider = std::function<Result<std::vector<GoalCandidate>>(
    const GoalSpec& goal, const Observation& first)>;

// core's Agent interface over a Navigator: Reset asks the provider for candidates and creates a
// Navigator; Act steps it. After a terminal status Act returns kStop. As a VelocitySource it
// gives the step's velocity command (ControlMode::kContinuous).
class NavigatorAgent : public Agent, public VelocitySource {
 public:
  NavigatorAgent(OccupancyGrid static_map, CandidateProvider provider, NavigatorConfig config = {},
                 std::string name = "reasonnavi", Perception perception = {});
  ~NavigatorAgent() override;

  // Errors: from the provider, or Navigator::Create's.
  Status Reset(const GoalSpec& goal, const Observation& first) override;
  Action Act(const Observation& observation) override;
  std::string name() const override { return name_; }
  // The last step's velocity command (zero without one).
  VelocityCommand velocity() const override { return last_.velocity.value_or(VelocityCommand{}); }
  // The last step's result (default-constructed before the first Act).
  const StepResult& last_result() const { return last_; }
  const Navigator* navigator() const { return navigator_ ? &*navigator_ : nullptr; }

 private:
  OccupancyGrid static_map_;
  CandidateProvider provider_;
  NavigatorConfig config_;
  std::string name_;
  Perception perception_;
  std::optional<Navigator> navigator_;
  StepResult last_;
};

}  // namespace reasonnavi::executor
