// The evaluation runner: worlds, episodes, agents on `jobs` threads, metrics.
#include "reasonnavi/sim/evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "episodes_internal.hpp"

namespace reasonnavi::sim {

std::vector<const SceneObject*> EpisodeContext::target_objects() const {
  std::vector<const SceneObject*> out;
  for (int t : episode.targets) out.push_back(&world.scene().objects[static_cast<std::size_t>(t)]);
  return out;
}

bool EpisodeContext::IsSuccess(Point2 p) const {
  if (success.mode == SuccessMode::kHabitatViewpoints) {
    return GeodesicTo(p) < success.viewpoint_success_m;
  }
  for (int t : episode.targets) {
    if (world.SeesObject(p, t, success.success_distance_m)) return true;
  }
  return false;
}

Status Validate(const EvalConfig& c) {
  if (c.episodes < 1) return MakeError(ErrorCode::kInvalidArgument, "eval.episodes: must be >= 1");
  if (c.jobs < 1 || c.jobs > 256)
    return MakeError(ErrorCode::kInvalidArgument, "eval.jobs: must be in [1, 256]");
  RN_RETURN_IF_ERROR(Validate(c.sim));
  RN_RETURN_IF_ERROR(Validate(c.success));
  if (c.control == ControlMode::kContinuous) RN_RETURN_IF_ERROR(Validate(c.velocity));
  return OkStatus();
}

Result<ControlMode> ParseControlMode(std::string_view name) {
  if (name == "discrete") return ControlMode::kDiscrete;
  if (name == "continuous") return ControlMode::kContinuous;
  return MakeError(ErrorCode::kInvalidArgument, "control mode '", std::string(name),
                   "': expected discrete or continuous");
}

MetricSummary Summarize(const std::vector<EpisodeResult>& episodes) {
  MetricSummary s;
  s.episodes = static_cast<int>(episodes.size());
  if (episodes.empty()) return s;
  int finite = 0;
  for (const auto& e : episodes) {
    s.success_rate += e.success ? 1.0 : 0.0;
    s.spl += e.spl;
    s.soft_spl += e.soft_spl;
    if (std::isfinite(e.dtg_m)) {
      s.dtg_m += e.dtg_m;
      ++finite;
    }
    s.mean_steps += e.steps;
    s.mean_collisions += e.collisions;
  }
  const double n = static_cast<double>(episodes.size());
  s.success_rate /= n;
  s.spl /= n;
  s.soft_spl /= n;
  s.dtg_m = finite > 0 ? s.dtg_m / finite : 0.0;
  s.mean_steps /= n;
  s.mean_collisions /= n;
  return s;
}

EpisodeResult RunEpisode(const World& world, const Episode& episode, Agent& agent,
                         const SuccessConfig& success, const DistanceField& geodesic,
                         bool keep_trajectory, const EpisodeControl& control) {
  EpisodeResult r;
  r.episode_id = episode.id;
  r.scene = world.scene().name;
  r.task = episode.task;
  r.goal_category = episode.goal.category;
  for (int t : episode.targets)
    r.target_ids.push_back(world.scene().objects[static_cast<std::size_t>(t)].id);
  r.start = episode.start;
  r.d0_m = episode.start_geodesic_m;
  const EpisodeContext context{world, episode, geodesic, success};
  Simulator sim(world, episode.seed);
  sim.Reset(episode.start);
  if (keep_trajectory) r.trajectory.push_back(sim.pose());
  Observation obs = sim.Observe();
  const Status reset = agent.Reset(episode.goal, obs);
  const auto* reporter = dynamic_cast<const WaypointReporter*>(&agent);
  const bool continuous = control.mode == ControlMode::kContinuous;
  const auto* velocity = dynamic_cast<const VelocitySource*>(&agent);
  if (!reset.has_value()) {
    r.agent_error = ToString(reset.error());
  } else if (continuous && velocity == nullptr) {
    r.agent_error = "agent '" + agent.name() + "' has no velocity control (continuous mode)";
  } else {
    while (!sim.done()) {
      const Action a = agent.Act(obs);
      if (continuous && a != Action::kStop) {
        sim.StepVelocity(velocity->velocity(), control.velocity);
      } else {
        sim.Step(a);
      }
      if (keep_trajectory) r.trajectory.push_back(sim.pose());
      if (reporter != nullptr) {
        if (auto w = reporter->chosen_waypoint()) r.waypoint = w;
      }
      if (!sim.done()) obs = sim.Observe(std::move(obs));  // Recycles the frame buffers.
    }
    if (reporter != nullptr) {
      r.agent_outcome = reporter->outcome();
      r.candidates = reporter->candidates();
    }
  }
  r.final_pose = sim.pose();
  r.stop_called = sim.stop_called();
  r.steps = sim.steps();
  r.collisions = sim.collisions();
  r.path_length_m = sim.path_length_m();
  r.dtg_m = world.FieldAt(geodesic, sim.pose().position());
  r.success = r.stop_called && context.IsSuccess(sim.pose().position());
  const EpisodeMetrics m = ComputeMetrics(
      {.success = r.success, .d0_m = r.d0_m, .dtg_m = r.dtg_m, .path_m = r.path_length_m});
  r.spl = m.spl;
  r.soft_spl = m.soft_spl;
  return r;
}

namespace {

// Which episode runs in slot i: the scenes' fixed episodes of the task first, then generated
// episode i / S of scene i % S.
struct EpisodeSlot {
  int scene;
  int index;
  bool fixed;
};

std::vector<EpisodeSlot> EpisodeOrder(const std::vector<Scene>& scenes, const EvalConfig& config) {
  std::vector<EpisodeSlot> items;
  if (config.use_fixed_episodes) {
    for (std::size_t s = 0; s < scenes.size(); ++s) {
      for (std::size_t i = 0; i < scenes[s].episodes.size(); ++i) {
        if (scenes[s].episodes[i].task == config.task &&
            static_cast<int>(items.size()) < config.episodes) {
          items.push_back({static_cast<int>(s), static_cast<int>(i), true});
        }
      }
    }
  }
  const int n_scenes = static_cast<int>(scenes.size());
  for (int i = 0; static_cast<int>(items.size()) < config.episodes; ++i) {
    items.push_back({i % n_scenes, i / n_scenes, false});
  }
  return items;
}

Result<std::vector<World>> BuildWorlds(const std::vector<Scene>& scenes, const EvalConfig& config) {
  std::vector<World> worlds;
  worlds.reserve(scenes.size());
  for (const auto& s : scenes) {
    auto w = World::Build(s, config.sim);
    if (!w) return WithContext(w.error(), "scene '" + s.name + "'");
    worlds.push_back(std::move(*w));
  }
  return worlds;
}

// The episode config the runner uses: the eval's task, seed and success rule.
Result<EpisodeConfig> RunnerEpisodeConfig(const EvalConfig& config) {
  EpisodeConfig ec = config.episode;
  ec.task = config.task;
  ec.random_seed = config.random_seed;
  ec.success = config.success;
  RN_RETURN_IF_ERROR(Validate(ec));
  return ec;
}

}  // namespace

Result<std::vector<PlannedEpisode>> PlanEvaluation(const std::vector<Scene>& scenes,
                                                   const EvalConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (scenes.empty()) return MakeError(ErrorCode::kInvalidArgument, "eval: no scenes");
  RN_ASSIGN_OR_RETURN(const std::vector<World> worlds, BuildWorlds(scenes, config));
  RN_ASSIGN_OR_RETURN(const EpisodeConfig ec, RunnerEpisodeConfig(config));
  std::vector<PlannedEpisode> out;
  for (const EpisodeSlot& it : EpisodeOrder(scenes, config)) {
    const World& world = worlds[static_cast<std::size_t>(it.scene)];
    auto ep = it.fixed ? FixedEpisodeWithField(world, ec, it.index, nullptr)
                       : GenerateEpisodeWithField(world, ec, it.index, nullptr);
    if (!ep) return ep.error();
    out.push_back({.scene = it.scene, .episode = std::move(*ep)});
  }
  return out;
}

Result<EvalResults> RunEvaluation(const std::vector<Scene>& scenes, const EvalConfig& config,
                                  const AgentFactory& factory, Progress* progress) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (scenes.empty()) return MakeError(ErrorCode::kInvalidArgument, "eval: no scenes");
  if (!factory) return MakeError(ErrorCode::kInvalidArgument, "eval: no agent factory");
  RN_ASSIGN_OR_RETURN(const std::vector<World> worlds, BuildWorlds(scenes, config));
  RN_ASSIGN_OR_RETURN(const EpisodeConfig ec, RunnerEpisodeConfig(config));

  const std::vector<EpisodeSlot> items = EpisodeOrder(scenes, config);

  EvalResults results;
  results.task = config.task;
  results.episodes.resize(items.size());
  std::vector<std::optional<Error>> errors(items.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex name_mutex;
  std::atomic<int> successes{0};
  auto work = [&] {
    for (std::size_t i = next++; i < items.size() && !failed; i = next++) {
      const EpisodeSlot& it = items[i];
      const World& world = worlds[static_cast<std::size_t>(it.scene)];
      DistanceField field;
      auto ep = it.fixed ? FixedEpisodeWithField(world, ec, it.index, &field)
                         : GenerateEpisodeWithField(world, ec, it.index, &field);
      if (!ep) {
        errors[i] = ep.error();
        failed = true;
        break;
      }
      const EpisodeContext context{world, *ep, field, config.success};
      auto agent = factory(context);
      if (!agent || *agent == nullptr) {
        errors[i] =
            agent ? MakeError(ErrorCode::kInternal, "agent factory returned null") : agent.error();
        failed = true;
        break;
      }
      EpisodeResult r = RunEpisode(world, *ep, **agent, config.success, field,
                                   config.keep_trajectories, {config.control, config.velocity});
      r.scene_index = it.scene;
      if (r.success) ++successes;
      {
        std::lock_guard lock(name_mutex);
        if (results.agent.empty()) results.agent = (*agent)->name();
      }
      results.episodes[i] = std::move(r);
      if (progress != nullptr) {
        progress->SetDetail("SR " + std::to_string(successes.load()) + " ok");
        progress->Advance();
      }
    }
  };
  const int jobs = std::min<int>(config.jobs, static_cast<int>(items.size()));
  if (jobs <= 1) {
    work();
  } else {
    std::vector<std::thread> threads;
    threads.reserve(static_cast<std::size_t>(jobs));
    for (int j = 0; j < jobs; ++j) threads.emplace_back(work);
    for (auto& t : threads) t.join();
  }
  for (const auto& e : errors) {
    if (e) return *e;
  }
  if (progress != nullptr) progress->Finish();
  results.summary = Summarize(results.episodes);
  return results;
}

}  // namespace reasonnavi::sim
