// reasonnavi/deploy/replay.hpp
//
// `reasonnavi replay`: a recorded run (recording.hpp, docs/recording.md) fed frame by frame
// through the executor's NavigatorAgent, as navigate drives it live: the candidates are the
// bundle's cached waypoint for the goal, the static map is the recording's (map.yaml) or else
// the bundle's, the action settings are navigate's (Habitat ObjectNav), and velocity commands
// are on. The output folder gets actions.csv (one row per frame: the action, the recorded
// action, the velocity command, the executor's phase, status, note and perception note),
// online_map.png (the executor's final occupancy map with the recorded poses) and replay.json. The
// detections are the recorded ones, or with `detector` an ONNX model's on the recorded colour
// images (boxes masked by the depth-mode segmenter).
//
// Example:
//   RN_ASSIGN_OR_RETURN(ReplayReport r, RunReplay({.recording = "rec", .bundle = "site.db",
//                                                  .goal = "bed", .out = "rec/replay"}));
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/depth_segmenter.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/executor/onnx_detector.hpp"

namespace reasonnavi::deploy {

struct ReplayRequest {
  std::filesystem::path recording;  // The recording folder.
  std::string bundle;               // Site bundle, read-only: the cached waypoint of `goal`.
  std::string goal;                 // Object goal category.
  std::string map;                  // Map name in the bundle; empty: the only map.
  std::filesystem::path out;        // Output folder (created).
  bool paper_mode = false;
  executor::MaskSource masks = executor::MaskSource::kGroundTruth;
  // Re-detect every frame's RGB image with this model; nullopt: the recorded detections.
  std::optional<executor::OnnxDetectorConfig> detector;
};

struct ReplayStep {
  int line = 0;  // In frames.jsonl.
  int step = 0;  // The frame's step.
  Action action = Action::kStop;
  std::optional<Action> recorded;  // The recording run's action on this frame.
  std::optional<VelocityCommand> velocity;
  executor::NavPhase phase = executor::NavPhase::kNavigate;
  executor::NavStatus status = executor::NavStatus::kRunning;
  std::string note;
  std::string perception;  // The executor's perception note (a detector error, dropped boxes).
};

struct ReplayReport {
  std::vector<ReplayStep> steps;
  int compared = 0;  // Frames with a recorded action.
  int matched = 0;   // Of those, frames where the replay chose the same action.
  std::optional<int> first_mismatch_line;
  std::vector<executor::GoalCandidate> candidates;
  executor::StepResult last;
};

// Errors: kNotFound / kInvalidArgument (recording, bundle, map, goal without a cached
// decision; a bad frame names frames.jsonl and its line or the image file), kPermissionDenied
// (output folder), errors of the executor's creation and of executor::OnnxDetector::Load
// (`detector`; a frame without RGB then fails as the executor's perception note says).
Result<ReplayReport> RunReplay(const ReplayRequest& request);

}  // namespace reasonnavi::deploy
