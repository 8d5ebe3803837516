// reasonnavi/core/agent.hpp
//
// The contract between the evaluation world (sim) and anything that drives a robot in it (the
// executor, reference agents, a future Python binding): an Observation in, an Action out. Both
// sides depend on core only. Conventions follow Habitat ObjectNav (docs/design.md §3.7).
//
// Example:
//   Action a = agent.Act(observation);
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/goal_kind.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi {

enum class Action : std::uint8_t { kStop, kMoveForward, kTurnLeft, kTurnRight };

// A pinhole depth camera mounted on the agent, looking along the agent's heading.
struct CameraIntrinsics {
  int width = 640;   // [px]
  int height = 480;  // [px]
  double fx = 0.0;   // Focal lengths [px].
  double fy = 0.0;
  double cx = 0.0;  // Principal point [px].
  double cy = 0.0;
  double mount_height_m = 0.88;  // Camera height above the floor [m].
  double min_depth_m = 0.5;
  double max_depth_m = 5.0;

  bool operator==(const CameraIntrinsics&) const = default;
};

// Metric z-depth along the optical axis [m], row-major, row 0 at the top. Habitat semantics:
// values are clipped to [min_depth_m, max_depth_m], so a pixel equal to either bound carries no
// range information (nothing within range, or too close). NaN or 0 marks an invalid pixel.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> depth_m;

  bool operator==(const DepthImage&) const = default;
};

// One detected object in the depth image's pixel frame.
struct Detection {
  std::string category;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // Bounding box [px], half-open: x0 <= u < x1.
  float score = 0.0f;                  // Confidence in [0, 1].
  std::vector<std::uint8_t> mask;      // (y1 - y0) x (x1 - x0), row-major, 1 = object pixel.
  // Visual attributes the detector reports, keyed like a scene object's ("color": "blue",
  // "size", "style"); empty when it reports none.
  std::map<std::string, std::string> attributes;

  bool operator==(const Detection&) const = default;
};

struct Observation {
  int step = 0;  // Actions taken so far in the episode.
  Pose2 pose;    // World frame (GPS + compass).
  DepthImage depth;
  // Optional colour (channels == 3, RGB order), registered to depth: same width, height and
  // intrinsics, pixel (u, v) sees the same ray. Empty (width == 0) when the camera has none.
  Image rgb;
  CameraIntrinsics intrinsics;
  std::vector<Detection> detections;
  bool last_action_collided = false;  // The previous move_forward was blocked.
};

struct GoalSpec {
  GoalKind kind = GoalKind::kObject;
  std::string category;    // Object category (every kind names one).
  std::string text;        // Text goals: the description.
  EncodedImage image_png;  // Image goals: the goal view.

  bool operator==(const GoalSpec&) const = default;
};

// Continuous control for robots that are not driven by discrete actions: a unicycle command in
// the base frame, held for one control period.
struct VelocityCommand {
  double linear_mps = 0.0;     // Forward speed [m/s] (negative = backwards).
  double angular_radps = 0.0;  // Yaw rate [rad/s], CCW positive.

  bool operator==(const VelocityCommand&) const = default;
};

enum class ControlMode : std::uint8_t {
  kDiscrete,    // Act()'s action is executed (forward step, turn, stop).
  kContinuous,  // Act() == kStop ends the episode; otherwise VelocitySource::velocity() is held
                // for one control period.
};

// Optional side interface of an Agent that drives by velocity (ControlMode::kContinuous): the
// command for the control period after the last Act(). A runner finds it with dynamic_cast.
class VelocitySource {
 public:
  virtual ~VelocitySource() = default;
  virtual VelocityCommand velocity() const = 0;
};

// An agent acting in an episode. Not thread-safe; one instance per episode at a time.
class Agent {
 public:
  virtual ~Agent() = default;
  // Starts an episode. Errors end the episode before the first step.
  virtual Status Reset(const GoalSpec& goal, const Observation& first) = 0;
  virtual Action Act(const Observation& observation) = 0;
  virtual std::string name() const = 0;
};

}  // namespace reasonnavi
