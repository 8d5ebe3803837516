// The evaluation world from Python: Scene.load, World (sim::World plus one sim::Simulator for the
// episode under way), the episodes `reasonnavi eval` would run, and two ways to drive one: step by
// step (reset, observe, act, result) or World.run_episode with a Python agent, which is
// sim::RunEpisode itself.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "reasonnavi/deploy/scene_map.hpp"
#include "reasonnavi/sim/episodes.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/metrics.hpp"
#include "reasonnavi/sim/world.hpp"

namespace py = pybind11;

namespace reasonnavi::python {
namespace {

// One Python agent (reset(goal, obs) optional, act(obs) -> Action) as a core Agent.
class PythonAgent : public Agent {
 public:
  explicit PythonAgent(py::object agent) : agent_(std::move(agent)) {}
  Status Reset(const GoalSpec& goal, const Observation& first) override {
    if (!py::hasattr(agent_, "reset")) return OkStatus();
    agent_.attr("reset")(goal, first);  // A Python exception propagates out of run_episode.
    return OkStatus();
  }
  Action Act(const Observation& observation) override {
    const py::object action = agent_.attr("act")(observation);
    if (!py::isinstance<Action>(action)) {
      throw py::type_error("agent.act must return a reasonnavi.Action, not " +
                           py::repr(action).cast<std::string>());
    }
    return action.cast<Action>();
  }
  std::string name() const override { return py::str(agent_.get_type().attr("__name__")); }

 private:
  py::object agent_;
};

// sim::World and the episode being driven step by step.
class PyWorld {
 public:
  PyWorld(const sim::Scene& scene, const sim::SimConfig& config)
      : world_(std::make_shared<sim::World>(Unwrap(sim::World::Build(scene, config)))) {}

  const sim::World& world() const { return *world_; }

  // The episodes of `reasonnavi eval --episodes count` on this one scene, in its order: the
  // scene's fixed episodes of `task` first (with `fixed`), then generated ones 0, 1, ...
  std::vector<sim::Episode> Episodes(const std::string& task, int count, std::uint64_t seed,
                                     bool fixed, const sim::SuccessConfig& success) const {
    sim::EpisodeConfig ec{.task = Unwrap(sim::ParseTaskName(task)),
                          .count = count,
                          .random_seed = seed,
                          .success = success};
    Check(sim::Validate(ec));
    if (count < 1)
      Raise(MakeError(ErrorCode::kInvalidArgument, "count: must be >= 1, not ", count));
    std::vector<sim::Episode> out;
    if (fixed) out = Unwrap(sim::FixedEpisodes(*world_, ec));
    if (static_cast<int>(out.size()) > count) out.resize(static_cast<std::size_t>(count));
    for (int i = 0; static_cast<int>(out.size()) < count; ++i) {
      out.push_back(Unwrap(sim::GenerateEpisode(*world_, ec, i)));
    }
    return out;
  }

  void Reset(const sim::Episode& episode, const sim::SuccessConfig& success) {
    Check(sim::Validate(success));
    episode_ = episode;
    success_ = success;
    geodesic_ = world_->GeodesicField(episode.goal_cells);
    sim_.emplace(*world_, episode.seed);
    sim_->Reset(episode.start);
  }
  Observation Observe() const { return Running().Observe(); }
  sim::StepOutcome Act(Action action) { return Running().Step(action); }
  bool done() const { return Running().done(); }
  Pose2 pose() const { return Running().pose(); }
  int steps() const { return Running().steps(); }

  // The metrics of the episode so far, as sim::RunEpisode scores it.
  sim::EpisodeResult Result() const {
    const sim::Simulator& s = Running();
    sim::EpisodeResult r{.episode_id = episode_.id,
                         .scene = world_->scene().name,
                         .task = episode_.task,
                         .goal_category = episode_.goal.category,
                         .start = episode_.start,
                         .final_pose = s.pose(),
                         .stop_called = s.stop_called(),
                         .d0_m = episode_.start_geodesic_m,
                         .dtg_m = world_->FieldAt(geodesic_, s.pose().position()),
                         .path_length_m = s.path_length_m(),
                         .steps = s.steps(),
                         .collisions = s.collisions()};
    for (int t : episode_.targets) {
      r.target_ids.push_back(world_->scene().objects[static_cast<std::size_t>(t)].id);
    }
    const sim::EpisodeContext context{*world_, episode_, geodesic_, success_};
    r.success = r.stop_called && context.IsSuccess(s.pose().position());
    const sim::EpisodeMetrics m = sim::ComputeMetrics(
        {.success = r.success, .d0_m = r.d0_m, .dtg_m = r.dtg_m, .path_m = r.path_length_m});
    r.spl = m.spl;
    r.soft_spl = m.soft_spl;
    return r;
  }

  sim::EpisodeResult RunEpisode(const sim::Episode& episode, const py::object& agent,
                                const sim::SuccessConfig& success) const {
    Check(sim::Validate(success));
    PythonAgent adapter(agent);
    const sim::DistanceField field = world_->GeodesicField(episode.goal_cells);
    return sim::RunEpisode(*world_, episode, adapter, success, field);
  }

 private:
  const sim::Simulator& Running() const {
    if (!sim_) Raise(MakeError(ErrorCode::kFailedPrecondition, "World: call reset(episode) first"));
    return *sim_;
  }
  sim::Simulator& Running() {
    if (!sim_) Raise(MakeError(ErrorCode::kFailedPrecondition, "World: call reset(episode) first"));
    return *sim_;
  }

  std::shared_ptr<const sim::World> world_;
  sim::Episode episode_;
  sim::SuccessConfig success_;
  sim::DistanceField geodesic_;
  std::optional<sim::Simulator> sim_;
};

void RegisterScene(py::module_& m) {
  py::class_<sim::SceneObject>(m, "SceneObject", "An object instance of a scene.")
      .def_readonly("id", &sim::SceneObject::id)
      .def_readonly("category", &sim::SceneObject::category)
      .def_readonly("height_m", &sim::SceneObject::height_m)
      .def_readonly("attributes", &sim::SceneObject::attributes)
      .def_readonly("description", &sim::SceneObject::description)
      .def_property_readonly("polygon",
                             [](const sim::SceneObject& o) { return o.polygon.vertices; });
  py::class_<sim::Scene>(m, "Scene", "An evaluation scene (scene.json, reasonnavi-scene/1).")
      .def_static(
          "load",
          [](const std::filesystem::path& path) {
            return Unwrap(sim::LoadScene(path, deploy::SceneMapLoader()));
          },
          py::arg("path"),
          "Reads scene.json and its map (unknown cells as walls). Raises NotFoundError, "
          "InvalidArgumentError naming the file and field.")
      .def_readonly("name", &sim::Scene::name)
      .def_readonly("file", &sim::Scene::file)
      .def_readonly("walls", &sim::Scene::walls, "The static map (what a robot would have).")
      .def_readonly("objects", &sim::Scene::objects);
}

void RegisterConfigs(py::module_& m) {
  py::class_<sim::DetectorConfig>(m, "DetectorConfig", "The simulated detector's error model.")
      .def(py::init<>())
      .def_static("perfect",
                  [] {
                    return sim::DetectorConfig{
                        .miss_rate = 0.0, .false_positive_rate = 0.0, .confusion_rate = 0.0};
                  })
      .def_readwrite("miss_rate", &sim::DetectorConfig::miss_rate)
      .def_readwrite("false_positive_rate", &sim::DetectorConfig::false_positive_rate)
      .def_readwrite("confusion_rate", &sim::DetectorConfig::confusion_rate)
      .def_readwrite("max_range_m", &sim::DetectorConfig::max_range_m)
      .def_readwrite("min_pixels", &sim::DetectorConfig::min_pixels)
      .def_readwrite("min_score", &sim::DetectorConfig::min_score);
  py::class_<sim::SimConfig>(m, "SimConfig", "Agent, camera and detector of the World.")
      .def(py::init<>())
      .def_readwrite("detector", &sim::SimConfig::detector)
      .def_readwrite("detections", &sim::SimConfig::detections)
      .def_property(
          "max_steps", [](const sim::SimConfig& c) { return c.agent.max_steps; },
          [](sim::SimConfig& c, int v) { c.agent.max_steps = v; });
  py::class_<sim::SuccessConfig>(m, "SuccessConfig", "The success rule (default: object distance).")
      .def(py::init<>())
      .def_readwrite("success_distance_m", &sim::SuccessConfig::success_distance_m);
}

void RegisterEpisode(py::module_& m) {
  py::class_<GoalSpec>(m, "GoalSpec", "An episode's goal.")
      .def_readonly("category", &GoalSpec::category)
      .def_readonly("text", &GoalSpec::text);
  py::class_<sim::Episode>(m, "Episode", "One navigation episode in a World.")
      .def_readonly("id", &sim::Episode::id)
      .def_readonly("index", &sim::Episode::index)
      .def_readonly("goal", &sim::Episode::goal)
      .def_readonly("targets", &sim::Episode::targets)
      .def_readonly("start", &sim::Episode::start)
      .def_readonly("start_geodesic_m", &sim::Episode::start_geodesic_m)
      .def_readonly("seed", &sim::Episode::seed);
  py::class_<sim::StepOutcome>(m, "StepOutcome", "What one action did.")
      .def_readonly("collided", &sim::StepOutcome::collided)
      .def_readonly("done", &sim::StepOutcome::done)
      .def_readonly("moved_m", &sim::StepOutcome::moved_m);
  py::class_<sim::EpisodeResult>(m, "EpisodeResult", "Habitat metrics of one episode.")
      .def_readonly("episode_id", &sim::EpisodeResult::episode_id)
      .def_readonly("success", &sim::EpisodeResult::success)
      .def_readonly("spl", &sim::EpisodeResult::spl)
      .def_readonly("soft_spl", &sim::EpisodeResult::soft_spl)
      .def_readonly("d0_m", &sim::EpisodeResult::d0_m)
      .def_readonly("dtg_m", &sim::EpisodeResult::dtg_m)
      .def_readonly("path_length_m", &sim::EpisodeResult::path_length_m)
      .def_readonly("steps", &sim::EpisodeResult::steps)
      .def_readonly("collisions", &sim::EpisodeResult::collisions)
      .def_readonly("stop_called", &sim::EpisodeResult::stop_called)
      .def_readonly("final_pose", &sim::EpisodeResult::final_pose)
      .def_readonly("target_ids", &sim::EpisodeResult::target_ids)
      .def_readonly("agent_error", &sim::EpisodeResult::agent_error);
}

void RegisterWorld(py::module_& m) {
  py::class_<PyWorld>(m, "World", "The simulated world of one scene, and the episode under way.")
      .def(py::init<const sim::Scene&, const sim::SimConfig&>(), py::arg("scene"),
           py::arg("config") = sim::SimConfig{},
           "Raises InvalidArgumentError (config, scene), FailedPreconditionError (nothing "
           "navigable).")
      .def_property_readonly("config", [](const PyWorld& w) { return w.world().config(); })
      .def_property_readonly(
          "intrinsics",
          [](const PyWorld& w) { return sim::MakeIntrinsics(w.world().config().camera); })
      .def("episodes", &PyWorld::Episodes, py::arg("task") = "objnav", py::arg("count") = 1,
           py::arg("seed") = 1, py::arg("fixed") = true, py::arg("success") = sim::SuccessConfig{},
           "The episodes `reasonnavi eval --episodes count --seed seed` runs on this scene. "
           "Raises InvalidArgumentError, FailedPreconditionError.")
      .def("reset", &PyWorld::Reset, py::arg("episode"), py::arg("success") = sim::SuccessConfig{})
      .def("observe", &PyWorld::Observe, "Depth, pose and detections at the current pose.")
      .def("act", &PyWorld::Act, py::arg("action"))
      .def_property_readonly("done", &PyWorld::done)
      .def_property_readonly("pose", &PyWorld::pose)
      .def_property_readonly("steps", &PyWorld::steps)
      .def("result", &PyWorld::Result, "Metrics of the episode under way (final once done).")
      .def("run_episode", &PyWorld::RunEpisode, py::arg("episode"), py::arg("agent"),
           py::arg("success") = sim::SuccessConfig{},
           "sim::RunEpisode with a Python agent: agent.reset(goal, obs) (optional), "
           "agent.act(obs) -> Action.");
}

}  // namespace

void RegisterSim(py::module_& m) {
  RegisterScene(m);
  RegisterConfigs(m);
  RegisterEpisode(m);
  RegisterWorld(m);
}

}  // namespace reasonnavi::python
