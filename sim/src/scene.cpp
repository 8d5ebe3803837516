// scene.json reading/writing and scene validation.
#include "reasonnavi/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace reasonnavi::sim {
namespace {

using nlohmann::json;

constexpr std::string_view kFormat = "reasonnavi-scene/1";

Error Invalid(const std::string& where, const std::string& what) {
  return MakeError(ErrorCode::kInvalidArgument, where, ": ", what);
}

Status CheckKeys(const json& obj, const std::string& where,
                 std::initializer_list<const char*> keys) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) return Invalid(where, "unknown field '" + it.key() + "'");
  }
  return OkStatus();
}

Result<double> GetNumber(const json& obj, const char* key, const std::string& where) {
  if (!obj.contains(key)) return Invalid(where, std::string("missing field '") + key + "'");
  const json& v = obj.at(key);
  if (!v.is_number()) return Invalid(where, std::string("field '") + key + "' must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) return Invalid(where, std::string("field '") + key + "' is not finite");
  return d;
}

Result<std::string> GetString(const json& obj, const char* key, const std::string& where) {
  if (!obj.contains(key)) return Invalid(where, std::string("missing field '") + key + "'");
  const json& v = obj.at(key);
  if (!v.is_string()) return Invalid(where, std::string("field '") + key + "' must be a string");
  return v.get<std::string>();
}

Result<Point2> GetPoint(const json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    return Invalid(where, "expected [x, y] numbers");
  }
  return Point2{v[0].get<double>(), v[1].get<double>()};
}

Result<Polygon2> GetPolygon(const json& obj, const std::string& where) {
  if (!obj.contains("polygon")) return Invalid(where, "missing field 'polygon'");
  const json& v = obj.at("polygon");
  if (!v.is_array()) return Invalid(where, "field 'polygon' must be a list of [x, y]");
  Polygon2 poly;
  for (std::size_t i = 0; i < v.size(); ++i) {
    RN_ASSIGN_OR_RETURN(Point2 p, GetPoint(v[i], where + ".polygon[" + std::to_string(i) + "]"));
    poly.vertices.push_back(p);
  }
  if (poly.vertices.size() < 3) return Invalid(where, "polygon needs at least 3 vertices");
  if (SignedArea(poly) < 0) std::reverse(poly.vertices.begin(), poly.vertices.end());
  return poly;
}

json PointJson(Point2 p) { return json::array({p.x, p.y}); }
json PolygonJson(const Polygon2& poly) {
  json a = json::array();
  for (const auto& p : poly.vertices) a.push_back(PointJson(p));
  return a;
}

}  // namespace

std::string_view TaskName(TaskKind task) {
  switch (task) {
    case TaskKind::kObjNav:
      return "objnav";
    case TaskKind::kImgNav:
      return "imgnav";
    case TaskKind::kTextNav:
      return "textnav";
  }
  return "objnav";
}

Result<TaskKind> ParseTaskName(std::string_view name) {
  if (name == "objnav") return TaskKind::kObjNav;
  if (name == "imgnav") return TaskKind::kImgNav;
  if (name == "textnav") return TaskKind::kTextNav;
  return MakeError(ErrorCode::kInvalidArgument, "unknown task '", std::string(name),
                   "' (expected objnav, imgnav or textnav)");
}

Status ValidateScene(const Scene& scene) {
  const std::string where = scene.file.empty() ? scene.name : scene.file.string();
  RN_RETURN_IF_ERROR(Validate(scene.walls));
  const GridFrame& f = scene.walls.frame;
  const Box2 bounds = f.WorldBounds();
  std::set<std::string> ids;
  for (const auto& o : scene.objects) {
    const std::string ow = where + ": object '" + o.id + "'";
    if (o.id.empty()) return Invalid(where, "an object has an empty id");
    if (!ids.insert(o.id).second) return Invalid(ow, "duplicate object id");
    if (o.category.empty()) return Invalid(ow, "empty category");
    if (!(o.height_m > 0.0) || !std::isfinite(o.height_m)) return Invalid(ow, "height must be > 0");
    if (o.polygon.vertices.size() < 3) return Invalid(ow, "polygon needs at least 3 vertices");
    if (std::abs(SignedArea(o.polygon)) < 1e-6) return Invalid(ow, "polygon has zero area");
    for (const auto& p : o.polygon.vertices) {
      if (p.x < bounds.min.x || p.y < bounds.min.y || p.x > bounds.max.x || p.y > bounds.max.y) {
        std::ostringstream s;
        s << "polygon vertex (" << p.x << ", " << p.y << ") lies outside the map [" << bounds.min.x
          << ", " << bounds.max.x << "] x [" << bounds.min.y << ", " << bounds.max.y << "]";
        return Invalid(ow, s.str());
      }
    }
    // Inside a wall: most of the footprint's cells are walls.
    const Box2 bb = BoundingBox(o.polygon);
    const Cell c0 = f.WorldToCellUnchecked({bb.min.x, bb.max.y});
    const Cell c1 = f.WorldToCellUnchecked({bb.max.x, bb.min.y});
    int inside = 0, wall = 0;
    for (int r = std::max(0, c0.row); r <= std::min(f.rows - 1, c1.row); ++r) {
      for (int c = std::max(0, c0.col); c <= std::min(f.cols - 1, c1.col); ++c) {
        if (!Contains(o.polygon, f.CellCenter({r, c}))) continue;
        ++inside;
        if (scene.walls.at({r, c}) != CellState::kFree) ++wall;
      }
    }
    if (inside == 0) {
      const Point2 centre = f.CellCenter(f.WorldToCellUnchecked(Centroid({o.polygon, {}})));
      (void)centre;
      const auto cell = f.WorldToCell(Centroid({o.polygon, {}}));
      if (cell && scene.walls.at(*cell) != CellState::kFree) {
        return Invalid(ow, "object lies inside a wall");
      }
    } else if (2 * wall > inside) {
      return Invalid(ow, "object lies inside a wall (" + std::to_string(wall) + " of " +
                             std::to_string(inside) + " footprint cells are walls/unknown)");
    }
  }
  for (std::size_t i = 0; i < scene.rooms.size(); ++i) {
    const auto& r = scene.rooms[i];
    if (r.polygon.vertices.size() < 3) {
      return Invalid(where,
                     "room " + std::to_string(i) + " ('" + r.name + "') polygon needs 3 vertices");
    }
  }
  for (std::size_t i = 0; i < scene.episodes.size(); ++i) {
    const auto& e = scene.episodes[i];
    const std::string ew = where + ": episodes[" + std::to_string(i) + "]";
    if (e.task == TaskKind::kObjNav) {
      const bool any = std::any_of(scene.objects.begin(), scene.objects.end(),
                                   [&](const SceneObject& o) { return o.category == e.goal; });
      if (!any) return Invalid(ew, "no object of category '" + e.goal + "'");
    } else if (!ids.count(e.goal)) {
      return Invalid(ew, "no object with id '" + e.goal + "'");
    }
    if (!f.WorldToCell(e.start.position())) return Invalid(ew, "start lies outside the map");
  }
  return OkStatus();
}

namespace {

// Errors (these parsers): kInvalidArgument naming the offending field.
Result<MapRef> ParseMapRef(const json& doc, const std::filesystem::path& file,
                           const std::string& where) {
  if (!doc.contains("map") || !doc["map"].is_object())
    return Invalid(where, "missing object field 'map'");
  const json& m = doc["map"];
  const std::string mw = where + ": map";
  RN_RETURN_IF_ERROR(CheckKeys(m, mw, {"image", "yaml", "dxf", "resolution", "origin"}));
  const int kinds = static_cast<int>(m.contains("image")) + static_cast<int>(m.contains("yaml")) +
                    static_cast<int>(m.contains("dxf"));
  if (kinds != 1) return Invalid(mw, "needs exactly one of 'image', 'yaml', 'dxf'");
  MapRef ref;
  const char* key = m.contains("image") ? "image" : m.contains("yaml") ? "yaml" : "dxf";
  ref.kind = m.contains("image")  ? MapRefKind::kImage
             : m.contains("yaml") ? MapRefKind::kYaml
                                  : MapRefKind::kDxf;
  RN_ASSIGN_OR_RETURN(ref.relative_path, GetString(m, key, mw));
  ref.path = file.parent_path() / ref.relative_path;
  if (m.contains("resolution")) {
    RN_ASSIGN_OR_RETURN(ref.resolution_m, GetNumber(m, "resolution", mw));
    if (!(ref.resolution_m > 0)) return Invalid(mw, "resolution must be > 0");
    ref.has_resolution = true;
  } else if (ref.kind == MapRefKind::kImage) {
    return Invalid(mw, "an image map needs 'resolution'");
  }
  if (m.contains("origin")) {
    RN_ASSIGN_OR_RETURN(ref.origin, GetPoint(m["origin"], mw + ".origin"));
  }
  if (ref.kind == MapRefKind::kYaml && (m.contains("resolution") || m.contains("origin"))) {
    return Invalid(mw, "a yaml map takes resolution and origin from the yaml file");
  }
  return ref;
}

Result<SceneObject> ParseObject(const json& o, const std::string& where, std::size_t i) {
  std::string ow = where + ": objects[" + std::to_string(i) + "]";
  if (!o.is_object()) return Invalid(ow, "must be an object");
  SceneObject obj;
  RN_ASSIGN_OR_RETURN(obj.id, GetString(o, "id", ow));
  ow = where + ": object '" + obj.id + "'";
  RN_RETURN_IF_ERROR(
      CheckKeys(o, ow, {"id", "category", "polygon", "height", "attributes", "description"}));
  RN_ASSIGN_OR_RETURN(obj.category, GetString(o, "category", ow));
  RN_ASSIGN_OR_RETURN(obj.polygon, GetPolygon(o, ow));
  if (o.contains("height")) {
    RN_ASSIGN_OR_RETURN(obj.height_m, GetNumber(o, "height", ow));
  }
  if (o.contains("attributes")) {
    if (!o["attributes"].is_object()) return Invalid(ow, "'attributes' must be an object");
    for (auto it = o["attributes"].begin(); it != o["attributes"].end(); ++it) {
      if (it->is_string()) {
        obj.attributes[it.key()] = it->get<std::string>();
      } else if (it->is_number() || it->is_boolean()) {
        obj.attributes[it.key()] = it->dump();
      } else {
        return Invalid(ow, "attribute '" + it.key() + "' must be a string or number");
      }
    }
  }
  if (o.contains("description")) {
    RN_ASSIGN_OR_RETURN(obj.description, GetString(o, "description", ow));
  }
  return obj;
}

Result<SceneRoom> ParseRoom(const json& r, const std::string& rw) {
  if (!r.is_object()) return Invalid(rw, "must be an object");
  RN_RETURN_IF_ERROR(CheckKeys(r, rw, {"name", "type", "polygon"}));
  SceneRoom room;
  RN_ASSIGN_OR_RETURN(room.name, GetString(r, "name", rw));
  if (r.contains("type")) {
    RN_ASSIGN_OR_RETURN(room.type, GetString(r, "type", rw));
  }
  RN_ASSIGN_OR_RETURN(room.polygon, GetPolygon(r, rw));
  return room;
}

Result<PlanRef> ParsePlan(const json& p, const std::string& pw) {
  PlanRef plan;
  if (!p.is_object()) return Invalid(pw, "must be an object");
  RN_RETURN_IF_ERROR(CheckKeys(p, pw, {"png", "dxf", "resolution", "origin"}));
  if (p.contains("png")) {
    RN_ASSIGN_OR_RETURN(plan.png, GetString(p, "png", pw));
  }
  if (p.contains("dxf")) {
    RN_ASSIGN_OR_RETURN(plan.dxf, GetString(p, "dxf", pw));
  }
  if (p.contains("resolution")) {
    RN_ASSIGN_OR_RETURN(plan.resolution_m, GetNumber(p, "resolution", pw));
  }
  if (p.contains("origin")) {
    RN_ASSIGN_OR_RETURN(plan.origin, GetPoint(p["origin"], pw + ".origin"));
  }
  return plan;
}

Result<FixedEpisode> ParseEpisode(const json& e, const std::string& ew) {
  if (!e.is_object()) return Invalid(ew, "must be an object");
  RN_RETURN_IF_ERROR(CheckKeys(e, ew, {"task", "goal", "start"}));
  FixedEpisode ep;
  RN_ASSIGN_OR_RETURN(std::string task, GetString(e, "task", ew));
  auto t = ParseTaskName(task);
  if (!t) return WithContext(t.error(), ew);
  ep.task = *t;
  RN_ASSIGN_OR_RETURN(ep.goal, GetString(e, "goal", ew));
  if (!e.contains("start") || !e["start"].is_array() || e["start"].size() != 3 ||
      !e["start"][0].is_number() || !e["start"][1].is_number() || !e["start"][2].is_number()) {
    return Invalid(ew, "'start' must be [x, y, yaw]");
  }
  ep.start = {e["start"][0].get<double>(), e["start"][1].get<double>(),
              e["start"][2].get<double>()};
  return ep;
}

// Each element of the optional list `key` through `parse(element, where-of-element)`.
template <typename T, typename F>
Result<std::vector<T>> ParseList(const json& doc, const char* key, const std::string& where,
                                 F&& parse) {
  std::vector<T> out;
  if (!doc.contains(key)) return out;
  const json& list = doc[key];
  if (!list.is_array()) return Invalid(where, "'" + std::string(key) + "' must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    RN_ASSIGN_OR_RETURN(T item, parse(list[i], i));
    out.push_back(std::move(item));
  }
  return out;
}

Result<Scene> ParseScene(const json& doc, const std::filesystem::path& file,
                         const MapLoader& loader) {
  const std::string where = file.string();
  if (!doc.is_object()) return Invalid(where, "top level must be a JSON object");
  RN_RETURN_IF_ERROR(
      CheckKeys(doc, where, {"format", "name", "map", "objects", "rooms", "plan", "episodes"}));
  RN_ASSIGN_OR_RETURN(std::string format, GetString(doc, "format", where));
  if (format != kFormat)
    return Invalid(where, "format '" + format + "' is not '" + std::string(kFormat) + "'");
  Scene scene;
  scene.file = file;
  scene.name = file.parent_path().filename().string();
  if (doc.contains("name")) {
    RN_ASSIGN_OR_RETURN(scene.name, GetString(doc, "name", where));
  }
  RN_ASSIGN_OR_RETURN(scene.map, ParseMapRef(doc, file, where));
  RN_ASSIGN_OR_RETURN(scene.objects, ParseList<SceneObject>(doc, "objects", where,
                                                            [&](const json& o, std::size_t i) {
                                                              return ParseObject(o, where, i);
                                                            }));
  RN_ASSIGN_OR_RETURN(scene.rooms,
                      ParseList<SceneRoom>(doc, "rooms", where, [&](const json& r, std::size_t i) {
                        return ParseRoom(r, where + ": rooms[" + std::to_string(i) + "]");
                      }));
  if (doc.contains("plan")) {
    RN_ASSIGN_OR_RETURN(scene.plan, ParsePlan(doc["plan"], where + ": plan"));
  }
  RN_ASSIGN_OR_RETURN(
      scene.episodes,
      ParseList<FixedEpisode>(doc, "episodes", where, [&](const json& e, std::size_t i) {
        return ParseEpisode(e, where + ": episodes[" + std::to_string(i) + "]");
      }));
  if (!loader) return MakeError(ErrorCode::kInvalidArgument, where, ": no map loader given");
  auto grid = loader(scene.map);
  if (!grid)
    return WithContext(grid.error(), where + ": loading map '" + scene.map.relative_path + "'");
  scene.walls = std::move(*grid);
  RN_RETURN_IF_ERROR(ValidateScene(scene));
  return scene;
}

}  // namespace

Result<Scene> LoadScene(const std::filesystem::path& scene_json, const MapLoader& loader) {
  std::ifstream in(scene_json, std::ios::binary);
  if (!in) return MakeError(ErrorCode::kNotFound, scene_json.string(), ": cannot open scene file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  json doc;
  try {
    doc = json::parse(buffer.str());
  } catch (const json::exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, scene_json.string(),
                     ": invalid JSON: ", e.what());
  }
  return ParseScene(doc, scene_json, loader);
}

Result<std::vector<Scene>> LoadScenes(const std::filesystem::path& dir, const MapLoader& loader) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(dir, ec)) {
    RN_ASSIGN_OR_RETURN(Scene s, LoadScene(dir, loader));
    return std::vector<Scene>{std::move(s)};
  }
  if (!std::filesystem::is_directory(dir, ec)) {
    return MakeError(ErrorCode::kNotFound, dir.string(), ": no such scene directory");
  }
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_regular_file(dir / "scene.json")) files.push_back(dir / "scene.json");
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.is_directory() && std::filesystem::is_regular_file(e.path() / "scene.json")) {
      files.push_back(e.path() / "scene.json");
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty())
    return MakeError(ErrorCode::kNotFound, dir.string(), ": no scene.json in it or its subfolders");
  std::vector<Scene> scenes;
  for (const auto& f : files) {
    RN_ASSIGN_OR_RETURN(Scene s, LoadScene(f, loader));
    scenes.push_back(std::move(s));
  }
  return scenes;
}

std::string SceneToJson(const Scene& scene) {
  json doc;
  doc["format"] = kFormat;
  doc["name"] = scene.name;
  json m;
  const char* key = scene.map.kind == MapRefKind::kImage  ? "image"
                    : scene.map.kind == MapRefKind::kYaml ? "yaml"
                                                          : "dxf";
  m[key] = scene.map.relative_path;
  if (scene.map.kind == MapRefKind::kImage ||
      (scene.map.kind == MapRefKind::kDxf && scene.map.has_resolution)) {
    m["resolution"] = scene.map.resolution_m;
  }
  if (scene.map.kind == MapRefKind::kImage) m["origin"] = PointJson(scene.map.origin);
  doc["map"] = m;
  json objs = json::array();
  for (const auto& o : scene.objects) {
    json j;
    j["id"] = o.id;
    j["category"] = o.category;
    j["polygon"] = PolygonJson(o.polygon);
    j["height"] = o.height_m;
    if (!o.attributes.empty()) j["attributes"] = o.attributes;
    if (!o.description.empty()) j["description"] = o.description;
    objs.push_back(j);
  }
  doc["objects"] = objs;
  if (!scene.rooms.empty()) {
    json rooms = json::array();
    for (const auto& r : scene.rooms) {
      rooms.push_back({{"name", r.name}, {"type", r.type}, {"polygon", PolygonJson(r.polygon)}});
    }
    doc["rooms"] = rooms;
  }
  if (!scene.plan.png.empty() || !scene.plan.dxf.empty()) {
    json p;
    if (!scene.plan.png.empty()) p["png"] = scene.plan.png;
    if (!scene.plan.dxf.empty()) p["dxf"] = scene.plan.dxf;
    if (scene.plan.resolution_m > 0) p["resolution"] = scene.plan.resolution_m;
    p["origin"] = PointJson(scene.plan.origin);
    doc["plan"] = p;
  }
  if (!scene.episodes.empty()) {
    json eps = json::array();
    for (const auto& e : scene.episodes) {
      eps.push_back({{"task", std::string(TaskName(e.task))},
                     {"goal", e.goal},
                     {"start", json::array({e.start.x, e.start.y, e.start.yaw})}});
    }
    doc["episodes"] = eps;
  }
  return doc.dump(1);
}

Status WriteSceneJson(const Scene& scene, const std::filesystem::path& scene_json) {
  std::ofstream out(scene_json, std::ios::binary | std::ios::trunc);
  if (!out) return MakeError(ErrorCode::kPermissionDenied, scene_json.string(), ": cannot write");
  out << SceneToJson(scene) << "\n";
  if (!out) return MakeError(ErrorCode::kInternal, scene_json.string(), ": write failed");
  return OkStatus();
}

}  // namespace reasonnavi::sim
