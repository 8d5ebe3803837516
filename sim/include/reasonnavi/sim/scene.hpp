// reasonnavi/sim/scene.hpp
//
// Scenes of the evaluation world: a static map (walls) plus object instances with footprints,
// heights and attributes, optional room annotations and optional fixed episodes. The on-disk
// form is `scene.json` (format "reasonnavi-scene/1", a contract other tools write):
//
//   {"format": "reasonnavi-scene/1",
//    "name": "house_007",                                              // optional
//    "map": {"image": "map.png", "resolution": 0.05, "origin": [0.0, 0.0]},
//           // or {"yaml": "map.yaml"} or {"dxf": "plan.dxf", "resolution": 0.05}
//    "objects": [{"id": "bed_1", "category": "bed", "polygon": [[x, y], ...], "height": 0.6,
//                 "attributes": {"color": "blue"}, "description": "a blue double bed"}],
//    "rooms": [{"name": "bedroom 1", "type": "bedroom", "polygon": [[x, y], ...]}],  // optional
//    "plan": {"png": "plan.png", "dxf": "plan.dxf", "resolution": 0.02,
//             "origin": [x, y]},                                       // optional, informative
//    "episodes": [{"task": "objnav", "goal": "bed", "start": [x, y, yaw]}]}   // optional
//
// Paths are relative to the scene file; coordinates are world metres (docs/design.md §4.1). For
// objnav the episode goal is a category, for imgnav/textnav an object id. Unknown fields, a
// polygon outside the map and an object inside a wall are errors that name the object/field.
//
// sim depends on core only, so it cannot decode maps itself: the caller passes a MapLoader
// (the CLI builds one on preprocess::LoadFloorPlan; tests build grids directly).
//
// Example:
//   MapLoader loader = [](const MapRef& ref) -> Result<OccupancyGrid> { ... };
//   RN_ASSIGN_OR_RETURN(Scene scene, LoadScene("scenes/house_007/scene.json", loader));
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::sim {

enum class MapRefKind { kImage, kYaml, kDxf };

// Where a scene's static map comes from, as written in scene.json.
struct MapRef {
  MapRefKind kind = MapRefKind::kImage;
  std::filesystem::path path;   // Resolved: absolute, or relative to the working directory.
  std::string relative_path;    // As written in scene.json (relative to the scene file).
  double resolution_m = 0.05;   // kImage (required) and kDxf (optional) [m/cell].
  Point2 origin;                // kImage: world position of the lower-left corner [m].
  bool has_resolution = false;  // Whether scene.json gave "resolution".
};

// Turns a MapRef into the occupancy grid of the walls. Unknown cells count as walls.
using MapLoader = std::function<Result<OccupancyGrid>(const MapRef&)>;

struct SceneObject {
  std::string id;                                 // Unique within the scene, e.g. "bed_1".
  std::string category;                           // e.g. "bed", "chair", "potted plant".
  Polygon2 polygon;                               // Footprint, world [m], CCW.
  double height_m = 0.5;                          // Top of the object above the floor [m].
  std::map<std::string, std::string> attributes;  // e.g. {"color": "blue"}.
  std::string description;                        // Free text; may be empty.

  bool operator==(const SceneObject&) const = default;
};

struct SceneRoom {
  std::string name;  // e.g. "kitchen", "bedroom 2".
  std::string type;  // bedroom, bathroom, kitchen, living, dining, office, hallway, or "".
  Polygon2 polygon;  // World [m].

  bool operator==(const SceneRoom&) const = default;
};

enum class TaskKind { kObjNav, kImgNav, kTextNav };

// "objnav", "imgnav", "textnav".
std::string_view TaskName(TaskKind task);
// Errors: kInvalidArgument naming the value.
Result<TaskKind> ParseTaskName(std::string_view name);

struct FixedEpisode {
  TaskKind task = TaskKind::kObjNav;
  std::string goal;  // objnav: a category; imgnav/textnav: an object id.
  Pose2 start;

  bool operator==(const FixedEpisode&) const = default;
};

struct PlanRef {  // Informative: the human/MLLM-facing plan drawings next to the scene.
  std::string png;
  std::string dxf;
  double resolution_m = 0.0;  // Of plan.png [m/px]; 0 if absent.
  Point2 origin;              // World position of plan.png's lower-left corner [m].

  bool operator==(const PlanRef&) const = default;
};

struct Scene {
  std::string name;            // From scene.json, else the scene folder's name.
  std::filesystem::path file;  // The scene.json it was read from (empty if built in code).
  MapRef map;
  OccupancyGrid walls;  // The static map as loaded (walls; unknown = blocked).
  std::vector<SceneObject> objects;
  std::vector<SceneRoom> rooms;
  std::vector<FixedEpisode> episodes;
  PlanRef plan;
};

// Checks object ids (unique, non-empty), polygons (>= 3 vertices, inside the map, not inside
// a wall: fewer than half of the footprint cells may be walls) and heights (> 0), room
// polygons, and fixed episodes (goal exists, start inside the map).
// Errors: kInvalidArgument naming the object id / field.
Status ValidateScene(const Scene& scene);

// Reads scene.json, loads its map through `loader` and validates the scene.
// Errors: kNotFound (file), kInvalidArgument (JSON syntax, unknown field, wrong type, invalid
// scene; the message names the file and the field or object), plus whatever `loader` returns.
Result<Scene> LoadScene(const std::filesystem::path& scene_json, const MapLoader& loader);

// Every `scene.json` directly in `dir` or in its immediate subfolders, sorted by path.
// Errors: kNotFound if there is none; the first scene that fails to load.
Result<std::vector<Scene>> LoadScenes(const std::filesystem::path& dir, const MapLoader& loader);

// Serialises the scene (map reference as `scene.map.relative_path`, objects, rooms, plan,
// episodes). Errors: kPermissionDenied / kInternal if the file cannot be written.
Status WriteSceneJson(const Scene& scene, const std::filesystem::path& scene_json);
std::string SceneToJson(const Scene& scene);

}  // namespace reasonnavi::sim
