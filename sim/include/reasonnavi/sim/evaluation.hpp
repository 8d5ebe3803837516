// reasonnavi/sim/evaluation.hpp
//
// The evaluation runner and the agent plug-in point. A caller (the CLI's `reasonnavi eval`)
// supplies an AgentFactory; the runner builds one World per scene, generates seeded episodes,
// creates one agent per episode through the factory and steps it until STOP or the step budget:
//
//   Reset(goal, first observation); loop { a = Act(obs); sim.Step(a); obs = sim.Observe(); }
//
// The factory sees the episode's ground truth (EpisodeContext) so that privileged agents
// (oracle-path, or a reasoner that needs the static map and the scene's objects) can use it; an
// honest agent should take only the static map from it (`context.world.scene().walls`).
// Episodes run on `jobs` threads; every episode has its own seed and its own agent, and results
// are stored by episode index, so the output is identical for any `jobs`. The factory is called
// concurrently from several threads: it must be thread-safe (each call builds a new agent).
//
// An agent may also implement `WaypointReporter` (below) to report the waypoint it chose; the
// trajectory PNG then shows it and episodes.csv lists it.
//
// Example (the executor plugging in):
//   AgentFactory factory = [&](const EpisodeContext& ctx) -> Result<std::unique_ptr<Agent>> {
//     return std::unique_ptr<Agent>(new MyNavigator(ctx.world.scene().walls, ...));
//   };
//   RN_ASSIGN_OR_RETURN(EvalResults results, RunEvaluation(scenes, config, factory, &progress));
//   RN_RETURN_IF_ERROR(WriteEvalOutputs(results, scenes, config, "results/"));
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/progress.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/sim/episodes.hpp"
#include "reasonnavi/sim/metrics.hpp"
#include "reasonnavi/sim/scene.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::sim {

// Optional side interface of an Agent: the global waypoint it is heading to (world [m]), if
// any, and how its episode ended in its own words (e.g. "no progress after 7 recovery rounds").
// The runner queries it (dynamic_cast) after every step and keeps the last values.
class WaypointReporter {
 public:
  virtual ~WaypointReporter() = default;
  virtual std::optional<Point2> chosen_waypoint() const = 0;
  virtual std::string outcome() const { return {}; }
  // Every goal candidate it was given, best first (world [m]); the trajectory PNG marks them.
  virtual std::vector<Point2> candidates() const { return {}; }
};

// What an agent factory may look at. References are valid for the episode's duration.
struct EpisodeContext {
  const World& world;             // Ground truth: scene (walls, objects, rooms), navigable grid.
  const Episode& episode;         // Goal spec, target object indices, start, per-episode seed.
  const DistanceField& geodesic;  // Geodesic field [m] to the episode's goal region.
  const SuccessConfig& success;

  const Scene& scene() const { return world.scene(); }
  // Static map only (walls; no objects): what a deployed robot would have.
  const OccupancyGrid& static_map() const { return world.scene().walls; }
  std::vector<const SceneObject*> target_objects() const;
  // Geodesic distance [m] from p to the goal region (+inf if unreachable).
  double GeodesicTo(Point2 p) const { return world.FieldAt(geodesic, p); }
  // Whether stopping at p would count as success.
  bool IsSuccess(Point2 p) const;
};

// Builds a fresh agent for one episode. Called concurrently; must be thread-safe.
using AgentFactory = std::function<Result<std::unique_ptr<Agent>>(const EpisodeContext&)>;

struct EvalConfig {
  TaskKind task = TaskKind::kObjNav;
  int episodes = 200;  // Total over all scenes (episode i goes to scene i % S).
  std::uint64_t random_seed = 1;
  int jobs = 1;                    // Parallel episodes; results do not depend on it.
  bool use_fixed_episodes = true;  // Scenes' fixed episodes of this task come first.
  SimConfig sim;                   // Includes agent.max_steps.
  SuccessConfig success;
  EpisodeConfig episode;  // task/count/seed/success are overwritten by the runner.
  bool keep_trajectories = true;
  // kContinuous: the agent must implement VelocitySource; each non-STOP step holds its command
  // for velocity.period_s (Simulator::StepVelocity). Same budget, success rule and SPL (on the
  // arc driven).
  ControlMode control = ControlMode::kDiscrete;
  VelocityControlConfig velocity;
};
Status Validate(const EvalConfig& config);

struct EpisodeResult {
  std::string episode_id;
  std::string scene;
  int scene_index = 0;
  TaskKind task = TaskKind::kObjNav;
  std::string goal_category;
  std::vector<std::string> target_ids;
  Pose2 start;
  Pose2 final_pose;
  bool stop_called = false;
  bool success = false;
  double spl = 0.0;
  double soft_spl = 0.0;
  double d0_m = 0.0;
  double dtg_m = 0.0;
  double path_length_m = 0.0;
  int steps = 0;
  int collisions = 0;
  std::optional<Point2> waypoint;
  std::vector<Point2> candidates;  // The agent's goal candidates, best first (WaypointReporter).
  std::string agent_error;         // Non-empty if the agent failed to Reset (episode failed).
  std::string agent_outcome;       // The agent's own account of the ending (WaypointReporter).
  std::vector<Pose2> trajectory;   // Poses after every step, start first.
};

struct EvalResults {
  std::string agent;  // Agent name().
  TaskKind task = TaskKind::kObjNav;
  std::vector<EpisodeResult> episodes;  // In episode order.
  MetricSummary summary;
};

MetricSummary Summarize(const std::vector<EpisodeResult>& episodes);

// "discrete" or "continuous". Errors: kInvalidArgument naming the value.
Result<ControlMode> ParseControlMode(std::string_view name);

// How an episode's steps are executed (EvalConfig::control, EvalConfig::velocity).
struct EpisodeControl {
  ControlMode mode = ControlMode::kDiscrete;
  VelocityControlConfig velocity;
};

// Runs one episode to the end with a given agent. Deterministic. In continuous mode an agent
// without VelocitySource fails the episode (EpisodeResult::agent_error).
EpisodeResult RunEpisode(const World& world, const Episode& episode, Agent& agent,
                         const SuccessConfig& success, const DistanceField& geodesic,
                         bool keep_trajectory = true, const EpisodeControl& control = {});

// One episode of an evaluation: its scene (index into the scenes) and the episode (goal with
// its text or image, targets, start).
struct PlannedEpisode {
  int scene = 0;
  Episode episode;
};

// The episodes RunEvaluation(scenes, config, ...) runs, in its order, without running them (what
// `reasonnavi reason --scenes` reasons about). Errors: those of RunEvaluation before its first
// step (kInvalidArgument, kFailedPrecondition, World::Build's).
Result<std::vector<PlannedEpisode>> PlanEvaluation(const std::vector<Scene>& scenes,
                                                   const EvalConfig& config);

// Errors: kInvalidArgument (config, no scenes), kFailedPrecondition (a scene without a
// feasible goal for the task), errors of World::Build. Agent factory failures fail the run.
Result<EvalResults> RunEvaluation(const std::vector<Scene>& scenes, const EvalConfig& config,
                                  const AgentFactory& factory, Progress* progress = nullptr);

// Writes into `dir`: summary.json (per task: episodes, SR, SPL, SoftSPL, DTG, mean steps,
// collisions; merged with an existing summary.json of other tasks), episodes.csv (or
// episodes_<task>.csv rows appended per task), results.md (paper layout: SR and SPL per task)
// and trajectories/<task>_<nnnn>.png. Errors: kPermissionDenied/kInternal on write failure.
Status WriteEvalOutputs(const EvalResults& results, const std::vector<Scene>& scenes,
                        const EvalConfig& config, const std::filesystem::path& dir,
                        bool trajectory_pngs = true);

}  // namespace reasonnavi::sim
