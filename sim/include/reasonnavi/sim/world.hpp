// reasonnavi/sim/world.hpp
//
// The simulated world of one scene and one agent in it, with Habitat ObjectNav conventions
// (docs/design.md §3.7): discrete actions (forward 0.25 m, turn 30 degrees, stop), a disc agent of
// radius 0.18 m that does not slide, a depth camera 640x480 with HFOV 79 degrees at 0.88 m and
// range 0.5-5.0 m (clipped like Habitat), an instance buffer and a seeded detector model.
//
// Ground truth: walls come from the map (unknown = wall), object footprints are rasterised as
// obstacles; the agent's centre may be in a cell iff every wall/object cell is more than the
// agent radius away from it (`navigable`). Geodesic distances are 8-connected, no corner
// cutting, over `navigable` (shortest_path.hpp).
//
// Rendering: for each image column one 2D ray is cast through the grid (Amanatides & Woo
// 1987 voxel traversal), collecting object intervals (entry/exit distance, height) up to the
// first wall; each pixel of the column then takes the nearest of floor, object side, object top
// and wall hit. Walls are full height; there is no ceiling. The pixels of a column are resolved
// in runs of rows that see one surface (cut where one of the pixel's comparisons flips), so the
// per-pixel work is a depth division on floors and object tops and a store elsewhere.
//
// Buffers: Render and Observe take a frame/observation to recycle (`obs = sim.Observe(
// std::move(obs))`): a step of the same camera then allocates nothing (scratch is per thread).
//
// Example:
//   RN_ASSIGN_OR_RETURN(World world, World::Build(scene, SimConfig{}));
//   Simulator sim(world, /*seed=*/7);
//   sim.Reset({.x = 1.0, .y = 2.0, .yaw = 0.0});
//   Observation obs = sim.Observe();
//   StepOutcome out = sim.Step(Action::kMoveForward);
//   obs = sim.Observe(std::move(obs));  // Reuses obs's buffers.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/habitat.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/sim/scene.hpp"
#include "reasonnavi/sim/shortest_path.hpp"

namespace reasonnavi::sim {

struct AgentConfig {
  double forward_step_m = kHabitatObjectNav.forward_step_m;  // [m]
  double turn_angle_deg = kHabitatObjectNav.turn_angle_deg;  // [deg]
  double radius_m = kHabitatObjectNav.agent_radius_m;        // [m]
  int max_steps = kHabitatObjectNav.max_steps;               // Actions per episode (STOP included).
};
Status Validate(const AgentConfig& config);

struct CameraConfig {
  int width = 640;         // [px]
  int height = 480;        // [px]
  double hfov_deg = 79.0;  // Horizontal field of view; square pixels (fy = fx).
  double height_m = 0.88;  // Mount height above the floor [m].
  double min_depth_m = 0.5;
  double max_depth_m = 5.0;
};
Status Validate(const CameraConfig& config);
CameraIntrinsics MakeIntrinsics(const CameraConfig& config);

struct DetectorConfig {
  double miss_rate = 0.1;             // Probability that a visible object is not reported.
  double false_positive_rate = 0.05;  // Expected false detections per frame (Poisson mean).
  double confusion_rate = 0.05;       // Probability a true detection gets a wrong category.
  double max_range_m = 5.0;           // Objects whose nearest visible pixel is farther are unseen.
  int min_pixels = 20;                // Objects seen by fewer pixels are not reported.
  double min_score = 0.0;             // Detections below this score are dropped.
  std::vector<std::string> categories;  // For confusion/false positives; empty = scene's.
};
Status Validate(const DetectorConfig& config);

// Velocity control of the base (ControlMode::kContinuous, Simulator::StepVelocity): a command is
// held for one control period, saturated at the base's limits.
struct VelocityControlConfig {
  double period_s = 0.5;            // Control period [s]; one command is one step of the budget.
  double max_linear_mps = 0.6;      // |v| saturation of the base [m/s].
  double max_angular_radps = 1.5;   // |w| saturation of the base [rad/s].
  double max_substep_m = 0.05;      // Integration substep bound along the arc [m].
  double max_substep_rad = 0.0875;  // Integration substep bound in yaw (5 degrees) [rad].
};
// Errors: kInvalidArgument naming the field (e.g. "velocity.period_s").
Status Validate(const VelocityControlConfig& config);

struct SimConfig {
  AgentConfig agent;
  CameraConfig camera;
  DetectorConfig detector;
  bool detections = true;  // Run the detector model in Observe() (Observation::detections).
  bool color = true;       // Render colour in Observe() (Observation::rgb, registered to depth).
};
Status Validate(const SimConfig& config);

// Instance-buffer values besides object indices (>= 0).
inline constexpr std::int32_t kInstanceNothing = -1;  // Beyond range / no surface.
inline constexpr std::int32_t kInstanceFloor = -2;
inline constexpr std::int32_t kInstanceWall = -3;

// One rendered frame: metric z-depth (clipped, Habitat semantics) and what each pixel sees.
struct RenderedFrame {
  DepthImage depth;
  Image rgb;                      // With colour: RGB from the same rays as depth; else empty.
  Raster<std::int32_t> instance;  // height x width: object index, or kInstance*.
  std::vector<float> range_m;     // Unclipped z-depth (+inf if nothing), for the renderers.
};

// A base colour, channels in [0, 255], before distance shading.
struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
};
// The base colour of each scene object, indexed like scene.objects: its "color" attribute when
// that names a known colour (red, blue, wooden, ...), else a colour hashed from its category.
std::vector<Rgb> ObjectColors(const Scene& scene);

// The immutable ground truth of one scene for one agent configuration. Thread-safe to share
// between simulators (read-only after Build).
class World {
 public:
  // Errors: kInvalidArgument (config, scene validation), kFailedPrecondition (no navigable
  // cell at all).
  static Result<World> Build(const Scene& scene, const SimConfig& config);

  const Scene& scene() const { return *scene_; }
  const SimConfig& config() const { return config_; }
  const GridFrame& frame() const { return frame_; }
  // Walls plus object footprints (1 = blocked).
  const BinaryMask& blocked() const { return blocked_; }
  // -1 or the index of the object whose footprint covers the cell.
  const Raster<std::int32_t>& object_raster() const { return object_raster_; }
  // Cells where the agent's centre may be (clearance > radius).
  const GridGraph& navigable() const { return navigable_; }
  // Connected-component label of each navigable cell (-1 elsewhere), 8-connected.
  const std::vector<std::int32_t>& components() const { return components_; }

  bool IsNavigable(Point2 p) const;
  // Whether a straight move from a to b keeps the agent's centre on navigable cells
  // (sampled every quarter cell).
  bool IsSegmentNavigable(Point2 a, Point2 b) const;
  // Euclidean distance from p to the footprint of object `index` (0 inside) [m].
  double DistanceToObject(Point2 p, int index) const;
  // Navigable cells within `radius_m` of the object's footprint; with `line_of_sight`, only
  // those from which the footprint is visible (no wall/other object cell on the segment to
  // the footprint's nearest point).
  std::vector<Cell> CellsNearObject(int index, double radius_m, bool line_of_sight) const;
  // Whether some point of object `index`'s footprint boundary within `max_distance_m` of p
  // can be reached by a segment that crosses no wall and no other object at least as tall as
  // min(camera height, the target's height) (the nearest point first).
  bool SeesObject(Point2 p, int index, double max_distance_m) const;
  // Geodesic field [m] to `goal_cells` over the navigable grid; +inf where unreachable.
  DistanceField GeodesicField(const std::vector<Cell>& goal_cells) const;
  // Value of a field at a world point [m]; +inf off the map or unreachable.
  double FieldAt(const DistanceField& field, Point2 p) const;

  // Renders depth + instance buffer (+ colour with `color`) from a pose (the camera at
  // camera.height_m). The colour pass shades the same rays, so its cost is the shading only.
  RenderedFrame Render(const Pose2& pose) const;
  RenderedFrame Render(const Pose2& pose, const CameraConfig& camera, bool color = false) const;
  // The same, written into `reuse`'s buffers (their capacity is kept; fields are overwritten).
  RenderedFrame Render(const Pose2& pose, const CameraConfig& camera, bool color,
                       RenderedFrame reuse) const;
  // First-person colour view (RGB): object colours (ObjectColors), distance shading, a floor
  // checker and two wall tones. The same image as Render(pose, camera, true).rgb.
  Image RenderColor(const Pose2& pose, const CameraConfig& camera) const;
  // The detector model on a frame. Deterministic in (`seed`, frame content). A true detection
  // carries its object's scene attributes; a false positive none.
  std::vector<Detection> Detect(const RenderedFrame& frame, std::uint64_t seed) const;
  // The detector model on the world camera's frame at `pose` (the same detections as
  // Detect(Render(pose), seed)). The instance buffer is not rendered again when this thread's
  // last render for the detector (Simulator::Observe's, or the last DetectAt's) was of this world,
  // pose and camera. Detections are written into `reuse`'s slots.
  std::vector<Detection> DetectAt(const Pose2& pose, std::uint64_t seed,
                                  std::vector<Detection> reuse = {}) const;
  // The colour of each object (ObjectColors) and the categories the detector model confuses
  // and invents (DetectorConfig::categories, else the scene's).
  const std::vector<Rgb>& object_colors() const { return object_colors_; }
  const std::vector<std::string>& detector_categories() const { return categories_; }

 private:
  friend class Simulator;
  World() = default;
  std::uint64_t id_ = 0;  // Unique per Build (copies and moves share it): keys the render cache.
  std::shared_ptr<const Scene> scene_;
  SimConfig config_;
  GridFrame frame_;
  BinaryMask blocked_;
  Raster<std::int32_t> object_raster_;
  GridGraph navigable_;
  std::vector<std::int32_t> components_;
  std::vector<std::string> categories_;
  std::vector<Rgb> object_colors_;
};

struct StepOutcome {
  bool collided = false;  // move_forward was blocked; the agent did not move.
  bool done = false;      // STOP was called or the step budget is used up.
  double moved_m = 0.0;   // Distance actually travelled by this action.
};

// One agent in a World. Not thread-safe; cheap to create (one per episode).
class Simulator {
 public:
  // `world` must outlive the simulator. `seed` drives the detector model.
  Simulator(const World& world, std::uint64_t seed);

  // Precondition-free: a start that is not navigable is accepted (tests use it), but moves
  // from it are collisions until the agent is on navigable ground.
  void Reset(const Pose2& start);
  // Renders depth (+ colour if enabled), runs the detector (if enabled) and fills the
  // observation. The second form writes into `reuse`'s buffers (depth, rgb, detections and
  // their masks keep their capacity): with the same camera it allocates nothing once the
  // detections' count and sizes have been seen.
  Observation Observe() const;
  Observation Observe(Observation reuse) const;
  // Applies the action. After done, further steps are ignored (done stays true).
  StepOutcome Step(Action action);
  // Holds `command` for config.period_s (each component saturated at the config's limits; a
  // non-finite one counts as 0), integrating the unicycle exactly in substeps of at most
  // max_substep_m / max_substep_rad. The collision rule of move_forward: every substep's chord
  // must be navigable (IsSegmentNavigable); at the first that is not, the agent stays at the
  // last free pose, the rest of the period is lost and the step counts one collision (no
  // sliding; turning in place never collides). path_length_m grows by the arc driven. One step
  // of the budget. After done, ignored. Defined in velocity_motion.cpp.
  StepOutcome StepVelocity(const VelocityCommand& command, const VelocityControlConfig& config);

  const Pose2& pose() const { return pose_; }
  int steps() const { return steps_; }
  int collisions() const { return collisions_; }
  bool stop_called() const { return stop_called_; }
  bool done() const { return done_; }
  double path_length_m() const { return path_length_m_; }
  bool last_collided() const { return last_collided_; }

 private:
  const World* world_;
  std::uint64_t seed_;
  Pose2 pose_;
  int steps_ = 0;
  int collisions_ = 0;
  bool stop_called_ = false;
  bool done_ = false;
  bool last_collided_ = false;
  double path_length_m_ = 0.0;
};

// Deterministic 64-bit mixing (SplitMix64), used for per-episode/per-step seeds.
std::uint64_t MixSeed(std::uint64_t a, std::uint64_t b);

}  // namespace reasonnavi::sim
