// reasonnavi/deploy/navigate.hpp
//
// One episode of cached deployment in the evaluation world (`reasonnavi navigate`): the
// waypoint comes from the bundle (a human override first, then the cached decision; no
// network) or from an eval reasoner; the executor drives the simulated robot. The run folder
// gets trajectory.png (sim::DrawTrajectory), online_map.png (the robot's final occupancy map),
// steps.csv (one row per step) and episode.json.
//
// Example:
//   RN_ASSIGN_OR_RETURN(NavigateReport report,
//                       RunNavigate({.bundle = "site.db", .goal = "bed",
//                                    .scene = "scenes/house_007/scene.json", .out = "run"}));
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/deploy/candidate_providers.hpp"
#include "reasonnavi/deploy/perception.hpp"
#include "reasonnavi/executor/depth_segmenter.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::deploy {

struct NavigateRequest {
  std::string bundle;  // Site bundle, opened read-only (cached, builtin:prior).
  std::string goal;    // Object goal category, e.g. "bed" (text goals: optional).
  // A text goal: the robot is given this description (category: `goal`, else that of the
  // scene object that sim::DescribeObject describes so; the episode's targets are the
  // described objects when there are any, else every object of the category).
  std::string text;
  // An image goal: the robot is given this view (PNG or JPEG); `goal` names its category,
  // which the episode scores (any instance of it). At most one of `text` and `goal_image`.
  EncodedImage goal_image;
  std::filesystem::path scene;  // scene.json.
  std::filesystem::path out;    // Run folder (created).
  std::string map;  // Map name in the bundle; empty: the scene's name, else the only map.
  ReasonerSpec reasoner{.kind = ReasonerKind::kCached, .text = "cached"};
  std::optional<Pose2> start;      // Default: the episode's (fixed, else generated).
  int episode_index = 0;           // Which fixed or generated episode of the goal.
  bool paper_mode = false;         // executor::NavigatorConfig::paper_mode.
  sim::DetectorConfig detector;    // The simulated detector (the CLI's default is perfect).
  PerceptionFactory perception;    // What the executor asks for detections; empty: the seeded one.
  bool box_mask_fallback = false;  // executor::VerificationConfig::box_mask_fallback.
  // Detection masks: the detector's (a depth segmenter fills missing ones) or all from depth.
  executor::MaskSource masks = executor::MaskSource::kGroundTruth;
  // Non-empty: record every frame there (recording.hpp); the executor then sees the depth as
  // recorded (QuantizeDepthMm), so a replay reproduces the run.
  std::filesystem::path record;
  // kContinuous: the executor's velocity commands drive the simulator (Simulator::StepVelocity).
  sim::EpisodeControl control;
};

struct NavigateReport {
  std::string scene;  // The scene's name.
  GoalSpec goal;      // As given to the executor (and looked up by the cached reasoner).
  // success, spl, steps, path length, d0, collisions, start, final pose, trajectory, waypoint
  // (the candidate the executor was on at the end); dtg_m is distance_to_goal_m.
  sim::EpisodeResult episode;
  double distance_to_goal_m = 0.0;  // Euclidean, final position to the nearest target [m].
  std::vector<executor::GoalCandidate> candidates;  // As given to the executor, best first.
  executor::StepResult last;                        // The executor's last step.
};

// The robot's final occupancy map as a PNG: ROS map_server grey levels, `trajectory` in red,
// about 1200 px wide. Errors: kInvalidArgument (empty grid), kPermissionDenied.
Status WriteOnlineMap(const OccupancyGrid& online, const std::vector<Pose2>& trajectory,
                      const std::filesystem::path& path);

// Runs the episode and writes the run folder. Errors: kNotFound / kInvalidArgument (scene,
// bundle, map, goal; a text goal that names no category and describes no object of the scene;
// an image goal without `goal`; both text and image; cached: no decision for the goal, by
// its kind, the message names it and suggests another reasoner),
// kPermissionDenied (run folder), kFailedPrecondition (a recording folder already used), errors of
// the world, the episode generator, the provider and the executor.
Result<NavigateReport> RunNavigate(const NavigateRequest& request);

}  // namespace reasonnavi::deploy
