// Cached deployment from Python: a site bundle (maps, rooms, nodes, the static grid, and the
// waypoint lookup of `reasonnavi navigate`, deploy::CachedWaypointCandidates), and the executor's
// Navigator with its step API.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/goal_store.hpp"
#include "reasonnavi/cache/review_edits.hpp"
#include "reasonnavi/deploy/candidate_providers.hpp"
#include "reasonnavi/deploy/navigator_config.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/reasoning/batch.hpp"

namespace py = pybind11;

namespace reasonnavi::python {
namespace {

// A goal as the Bundle methods take it, the way `reasonnavi navigate` does: an object goal by
// its category `goal`, a text goal by `text` (`goal` its category), an image goal by the image
// bytes or the file `image_path` (read as `reasonnavi reason --goal-image` reads it).
struct GoalArgs {
  std::string goal;
  std::string text;
  std::optional<py::bytes> image;
  std::optional<std::filesystem::path> image_path;

  // Raises InvalidArgumentError (image and image_path, text and an image, empty image bytes),
  // NotFoundError (image_path missing).
  GoalSpec Spec() const {
    GoalSpec spec{.kind = GoalKind::kObject, .category = goal, .text = text};
    if (image && image_path) {
      Raise(MakeError(ErrorCode::kInvalidArgument, "give image or image_path"));
    }
    if (image) {
      const std::string bytes(*image);
      spec.image_png.assign(bytes.begin(), bytes.end());
      if (spec.image_png.empty()) Raise(MakeError(ErrorCode::kInvalidArgument, "image is empty"));
    } else if (image_path) {
      spec.image_png = Unwrap(reasoning::LoadGoalImage(*image_path));
    }
    if (!spec.image_png.empty()) {
      if (!text.empty()) Raise(MakeError(ErrorCode::kInvalidArgument, "give text or an image"));
      spec.kind = GoalKind::kImage;
    } else if (!text.empty()) {
      spec.kind = GoalKind::kText;
    }
    return spec;
  }
};

// A bundle and lookups by map name. Not thread-safe (like cache::Bundle).
class PyBundle {
 public:
  explicit PyBundle(cache::Bundle bundle) : bundle_(std::move(bundle)) {}

  static PyBundle Open(const std::filesystem::path& path, bool read_only) {
    return PyBundle(Unwrap(cache::Bundle::Open(
        path, read_only ? cache::OpenMode::kReadOnly : cache::OpenMode::kReadWrite)));
  }

  std::vector<cache::MapSummary> Maps() const { return Unwrap(bundle_.ListMaps()); }
  SiteMap Map(const std::string& name) const {
    return Unwrap(bundle_.GetMap(Unwrap(bundle_.FindMap(name))));
  }
  // The same lookup as `reasonnavi navigate` and the `cached` reasoner of eval: an object goal
  // by `goal`, a text goal by `text` (`goal` its category), an image goal by the SHA-256 of
  // `image` (bytes) or of the file `image_path` read as `reasonnavi reason --goal-image` reads it.
  std::vector<executor::GoalCandidate> Waypoint(const std::string& map, const GoalArgs& goal,
                                                bool category_fallback) {
    const GoalSpec spec = goal.Spec();
    const MapId id = Unwrap(bundle_.FindMap(map));
    return Unwrap(deploy::CachedWaypointCandidates(bundle_, id, spec,
                                                   {.category_fallback = category_fallback}));
  }
  // A review edit: the goal's waypoint becomes node `node` (a NavNode id) of `map`. An image
  // goal's newest row gets it: the one the lookup consults first.
  Point2 OverrideNode(const std::string& map, const GoalArgs& goal, std::int64_t node,
                      const std::string& note) {
    const GoalId id = FindGoals(map, goal.Spec()).front();
    return Unwrap(cache::ReviewEdits(bundle_).OverrideNode(id, NodeId{node}, std::nullopt, note))
        .position;
  }
  // Every row of the goal loses its overrides (an image goal may have several).
  void ClearOverride(const std::string& map, const GoalArgs& goal, const std::string& note) {
    cache::ReviewEdits edits(bundle_);
    for (GoalId id : FindGoals(map, goal.Spec())) Check(edits.ClearOverride(id, note));
  }
  std::string path() const { return bundle_.path().string(); }
  bool read_only() const { return bundle_.read_only(); }

 private:
  // The goal's rows as the cached lookup finds them (deploy::FindCachedGoals); never empty.
  std::vector<GoalId> FindGoals(const std::string& map, const GoalSpec& goal) {
    const MapId id = Unwrap(bundle_.FindMap(map));
    std::vector<GoalId> found = Unwrap(deploy::FindCachedGoals(bundle_, id, goal));
    if (found.empty()) {
      Raise(MakeError(ErrorCode::kNotFound, bundle_.path().string(), ": no ",
                      deploy::DescribeGoal(goal), " on map '", map, "'"));
    }
    return found;
  }

  cache::Bundle bundle_;
};

void RegisterSiteRecords(py::module_& m) {
  py::class_<cache::MapSummary>(m, "MapSummary", "One floor of a bundle.")
      .def_readonly("name", &cache::MapSummary::name)
      .def_readonly("rooms", &cache::MapSummary::rooms)
      .def_readonly("nodes", &cache::MapSummary::nodes)
      .def_readonly("content_sha256", &cache::MapSummary::content_sha256)
      .def_property_readonly("resolution_m",
                             [](const cache::MapSummary& s) { return s.frame.resolution_m; })
      .def("__repr__", [](const cache::MapSummary& s) { return "MapSummary('" + s.name + "')"; });
  py::class_<Room>(m, "Room", "A room of a map (id dense from 0, number = id + 1).")
      .def_property_readonly("id", [](const Room& r) { return r.id.value; })
      .def_readonly("number", &Room::number)
      .def_readonly("name", &Room::name)
      .def_readonly("type", &Room::type)
      .def_readonly("area_m2", &Room::area_m2)
      .def_readonly("centroid", &Room::centroid)
      .def_readonly("label_point", &Room::label_point)
      .def_property_readonly("polygon", [](const Room& r) { return r.polygon.outer.vertices; });
  py::class_<NavNode>(m, "NavNode", "A navigation node; room is None outside every room.")
      .def_property_readonly("id", [](const NavNode& n) { return n.id.value; })
      .def_readonly("number", &NavNode::number)
      .def_readonly("position", &NavNode::position)
      .def_property_readonly("room", [](const NavNode& n) -> std::optional<std::int64_t> {
        if (!n.room.valid()) return std::nullopt;
        return n.room.value;
      });
  py::class_<executor::GoalCandidate>(m, "GoalCandidate", "A goal point, ranked best first.")
      .def(py::init([](Point2 position, double score, std::string label) {
             return executor::GoalCandidate{
                 .position = position, .score = score, .label = std::move(label)};
           }),
           py::arg("position"), py::arg("score") = 1.0, py::arg("label") = "")
      .def_readwrite("position", &executor::GoalCandidate::position)
      .def_readwrite("score", &executor::GoalCandidate::score)
      .def_readwrite("label", &executor::GoalCandidate::label)
      .def("__repr__", [](const executor::GoalCandidate& c) {
        return "GoalCandidate((" + std::to_string(c.position.x) + ", " +
               std::to_string(c.position.y) + "), '" + c.label + "')";
      });
}

void RegisterBundle(py::module_& m) {
  py::class_<PyBundle>(m, "Bundle", "A site bundle (one SQLite file).")
      .def_static("open", &PyBundle::Open, py::arg("path"), py::arg("read_only") = true,
                  "Raises NotFoundError, PermissionDeniedError, DataLossError, "
                  "FailedPreconditionError, UnavailableError; messages name the file.")
      .def_property_readonly("path", &PyBundle::path)
      .def_property_readonly("read_only", &PyBundle::read_only)
      .def("maps", &PyBundle::Maps, "The maps, ordered by id.")
      .def(
          "rooms", [](const PyBundle& b, const std::string& map) { return b.Map(map).rooms; },
          py::arg("map"), "Raises NotFoundError naming the map and the maps present.")
      .def(
          "nodes", [](const PyBundle& b, const std::string& map) { return b.Map(map).nodes; },
          py::arg("map"), "Raises NotFoundError naming the map and the maps present.")
      .def(
          "grid", [](const PyBundle& b, const std::string& map) { return b.Map(map).plan.grid; },
          py::arg("map"), "The map's static occupancy grid.")
      .def(
          "waypoint",
          [](PyBundle& b, const std::string& map, std::string goal, std::string text,
             std::optional<py::bytes> image, std::optional<std::filesystem::path> image_path,
             bool category_fallback) {
            return b.Waypoint(
                map, {std::move(goal), std::move(text), std::move(image), std::move(image_path)},
                category_fallback);
          },
          py::arg("map"), py::arg("goal") = "", py::kw_only(), py::arg("text") = "",
          py::arg("image") = std::nullopt, py::arg("image_path") = std::nullopt,
          py::arg("category_fallback") = false,
          "Candidates for a goal on `map`, as `reasonnavi navigate` gets them: the human "
          "override first, then the cached decision, then its node alternatives. An object "
          "goal is found by its category `goal`, a text goal by `text`, an image goal by the "
          "SHA-256 of `image` (bytes) or of the file `image_path`. Raises NotFoundError (map, "
          "goal, no usable decision; the message names them), InvalidArgumentError (no goal, "
          "text and image together, an unreadable image).")
      .def(
          "override_node",
          [](PyBundle& b, const std::string& map, std::string goal, std::int64_t node,
             const std::string& note, std::string text, std::optional<py::bytes> image,
             std::optional<std::filesystem::path> image_path) {
            return b.OverrideNode(
                map, {std::move(goal), std::move(text), std::move(image), std::move(image_path)},
                node, note);
          },
          py::arg("map"), py::arg("goal"), py::arg("node"), py::arg("note") = "", py::kw_only(),
          py::arg("text") = "", py::arg("image") = std::nullopt,
          py::arg("image_path") = std::nullopt,
          "Review edit (audited): the goal's waypoint becomes NavNode `node`; returns its "
          "position. The goal is named as for waypoint (`goal` may be empty for a text or image "
          "goal). Raises PermissionDeniedError (read-only), NotFoundError (map, goal), "
          "InvalidArgumentError (node out of range, text and image together).")
      .def(
          "clear_override",
          [](PyBundle& b, const std::string& map, std::string goal, const std::string& note,
             std::string text, std::optional<py::bytes> image,
             std::optional<std::filesystem::path> image_path) {
            b.ClearOverride(
                map, {std::move(goal), std::move(text), std::move(image), std::move(image_path)},
                note);
          },
          py::arg("map"), py::arg("goal") = "", py::arg("note") = "", py::kw_only(),
          py::arg("text") = "", py::arg("image") = std::nullopt,
          py::arg("image_path") = std::nullopt,
          "Removes the goal's overrides (audited), the goal named as for waypoint. Raises "
          "PermissionDeniedError (read-only), NotFoundError (map, goal).");
}

py::object Velocity(const std::optional<VelocityCommand>& v) {
  if (!v) return py::none();
  return py::make_tuple(v->linear_mps, v->angular_radps);
}

void RegisterNavigator(py::module_& m) {
  py::class_<executor::NavigatorConfig>(m, "NavigatorConfig", "The executor's settings.")
      .def(py::init<>())
      .def_static(
          "for_sim",
          [](const sim::SimConfig& sim, const sim::SuccessConfig& success, bool paper_mode) {
            return deploy::WithSimActions({.paper_mode = paper_mode}, sim.agent, success);
          },
          py::arg("sim") = sim::SimConfig{}, py::arg("success") = sim::SuccessConfig{},
          py::arg("paper_mode") = false,
          "Defaults in the simulator's action space, as `reasonnavi eval` configures them.")
      .def_readwrite("paper_mode", &executor::NavigatorConfig::paper_mode)
      .def_readwrite("verify_target", &executor::NavigatorConfig::verify_target)
      .def_readwrite("continuous_control", &executor::NavigatorConfig::continuous_control)
      .def_readwrite("max_steps", &executor::NavigatorConfig::max_steps)
      .def_readwrite("forward_step_m", &executor::NavigatorConfig::forward_step_m)
      .def_readwrite("turn_angle_rad", &executor::NavigatorConfig::turn_angle_rad)
      .def_readwrite("replan_period_steps", &executor::NavigatorConfig::replan_period_steps)
      .def_readwrite("waypoint_lookahead_m", &executor::NavigatorConfig::waypoint_lookahead_m)
      .def_readwrite("max_linear_mps", &executor::NavigatorConfig::max_linear_mps)
      .def_readwrite("max_angular_radps", &executor::NavigatorConfig::max_angular_radps);
  py::class_<executor::StepResult>(m, "StepResult", "One Navigator decision.")
      .def_readonly("action", &executor::StepResult::action)
      .def_property_readonly("velocity",
                             [](const executor::StepResult& r) { return Velocity(r.velocity); })
      .def_property_readonly(
          "phase",
          [](const executor::StepResult& r) { return std::string(ToString(r.debug.phase)); })
      .def_property_readonly(
          "status", [](const executor::StepResult& r) { return std::string(ToString(r.status)); })
      .def_property_readonly(
          "reason", [](const executor::StepResult& r) { return std::string(ToString(r.reason)); })
      .def_readonly("message", &executor::StepResult::message)
      .def_property_readonly("candidate_index",
                             [](const executor::StepResult& r) { return r.debug.candidate_index; })
      .def_property_readonly("goal", [](const executor::StepResult& r) { return r.debug.goal; })
      .def_property_readonly("waypoint",
                             [](const executor::StepResult& r) { return r.debug.waypoint; });
  py::class_<executor::Navigator>(m, "Navigator", "The online executor for one episode.")
      .def(py::init([](const OccupancyGrid& grid, std::vector<executor::GoalCandidate> candidates,
                       const std::string& goal, const executor::NavigatorConfig& config) {
             return Unwrap(executor::Navigator::Create(grid, std::move(candidates), goal, config));
           }),
           py::arg("static_grid"), py::arg("candidates"), py::arg("goal"),
           py::arg("config") = executor::NavigatorConfig{},
           "Raises InvalidArgumentError (grid, config field, no candidates, empty goal).")
      .def("step", &executor::Navigator::Step, py::arg("observation"),
           py::call_guard<py::gil_scoped_release>(),
           "One decision (the GIL is released). Never raises: bad frames and unreachable goals "
           "end in status 'failed' with a reason.")
      .def_property_readonly("candidates", &executor::Navigator::candidates);
}

}  // namespace

void RegisterDeploy(py::module_& m) {
  RegisterSiteRecords(m);
  RegisterBundle(m);
  RegisterNavigator(m);
}

}  // namespace reasonnavi::python
