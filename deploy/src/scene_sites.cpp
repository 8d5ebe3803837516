// Scene sites: rooms from the scene's annotations (rasterised) or from room segmentation, then
// Poisson-disk nodes; plan sites: the scene's plan drawing through preprocess; SceneSites keeps
// one of each per scene.
#include "reasonnavi/deploy/scene_sites.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/preprocess/node_sampling.hpp"
#include "reasonnavi/preprocess/pipeline.hpp"
#include "reasonnavi/preprocess/room_segmentation.hpp"

namespace reasonnavi::deploy {
namespace {

// Labels the free cells of `walls` whose centres lie in `polygon` and are still unlabelled with
// `label`; returns how many it labelled.
int RasteriseRoom(const OccupancyGrid& walls, const Polygon2& polygon, std::int32_t label,
                  LabelImage& labels) {
  const GridFrame& f = walls.frame;
  const Box2 box = BoundingBox(polygon);
  const Cell a = f.WorldToCellUnchecked({box.min.x, box.max.y});
  const Cell b = f.WorldToCellUnchecked({box.max.x, box.min.y});
  int cells = 0;
  for (int r = std::max(0, a.row); r <= std::min(f.rows - 1, b.row); ++r) {
    for (int c = std::max(0, a.col); c <= std::min(f.cols - 1, b.col); ++c) {
      if (labels.at(r, c) != 0) continue;
      if (walls.at({r, c}) != CellState::kFree) continue;
      if (!Contains(polygon, f.CellCenter({r, c}))) continue;
      labels.at(r, c) = label;
      ++cells;
    }
  }
  return cells;
}

// Rooms and labels from the scene's room annotations (room k = annotation k).
void AnnotatedRooms(const sim::Scene& scene, SiteMap& site) {
  const GridFrame& f = scene.walls.frame;
  site.room_labels = LabelImage(f.rows, f.cols, 0);
  for (std::size_t k = 0; k < scene.rooms.size(); ++k) {
    const sim::SceneRoom& sr = scene.rooms[k];
    Room room;
    room.id = RoomId{static_cast<std::int64_t>(k)};
    room.number = static_cast<int>(k) + 1;
    room.name = sr.name;
    room.type = sr.type;
    room.polygon.outer = sr.polygon;
    room.centroid = Centroid(room.polygon);
    room.label_point = room.centroid;
    const int cells =
        RasteriseRoom(scene.walls, sr.polygon, static_cast<std::int32_t>(k) + 1, site.room_labels);
    room.area_m2 = cells * f.resolution_m * f.resolution_m;
    site.rooms.push_back(std::move(room));
  }
}

// Rooms and labels from room segmentation: unnamed rooms, centroid = mean labelled cell centre.
Status SegmentedRooms(const sim::Scene& scene, SiteMap& site) {
  const GridFrame& f = scene.walls.frame;
  RN_ASSIGN_OR_RETURN(preprocess::RoomSegmentation seg, preprocess::SegmentRooms(scene.walls));
  site.room_labels = seg.labels;
  for (int k = 0; k < seg.room_count; ++k) {
    Room room;
    room.id = RoomId{k};
    room.number = k + 1;
    site.rooms.push_back(room);
  }
  std::vector<double> sx(site.rooms.size(), 0.0), sy(site.rooms.size(), 0.0),
      n(site.rooms.size(), 0.0);
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const int l = seg.labels.at(r, c) - 1;
      if (l < 0 || l >= seg.room_count) continue;
      const Point2 p = f.CellCenter({r, c});
      sx[static_cast<std::size_t>(l)] += p.x;
      sy[static_cast<std::size_t>(l)] += p.y;
      n[static_cast<std::size_t>(l)] += 1.0;
    }
  }
  for (std::size_t k = 0; k < site.rooms.size(); ++k) {
    if (n[k] > 0) site.rooms[k].centroid = site.rooms[k].label_point = {sx[k] / n[k], sy[k] / n[k]};
    site.rooms[k].area_m2 = n[k] * f.resolution_m * f.resolution_m;
  }
  return OkStatus();
}

}  // namespace

Result<SiteMap> BuildSceneSite(const sim::Scene& scene) {
  SiteMap site;
  site.name = scene.name;
  site.plan.grid = scene.walls;
  if (!scene.rooms.empty()) {
    AnnotatedRooms(scene, site);
  } else {
    RN_RETURN_IF_ERROR(SegmentedRooms(scene, site));
  }
  RN_ASSIGN_OR_RETURN(site.nodes, preprocess::SampleNodes(scene.walls, site.room_labels));
  if (site.nodes.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "scene '", scene.name,
                     "' has no navigation nodes");
  }
  return site;
}

std::filesystem::path ScenePlanPath(const sim::Scene& scene) {
  if (scene.file.empty()) return {};
  const std::filesystem::path dir = scene.file.parent_path();
  if (!scene.plan.dxf.empty()) return dir / scene.plan.dxf;
  if (!scene.plan.png.empty()) return dir / scene.plan.png;
  if (!scene.map.relative_path.empty()) return dir / scene.map.relative_path;
  return {};
}

namespace {

// The scene's plan loaded as `reasonnavi preprocess` loads it (see BuildPlanSite).
Result<FloorPlan> LoadScenePlan(const sim::Scene& scene) {
  const std::filesystem::path path = ScenePlanPath(scene);
  if (path.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "scene '", scene.name,
                     "' has no plan or map file to preprocess (it was not read from a "
                     "scene.json with a plan)");
  }
  preprocess::LoadOptions load;
  const bool is_plan_png = scene.plan.dxf.empty() && !scene.plan.png.empty();
  if (is_plan_png && scene.plan.resolution_m > 0) {
    load.image.resolution_m = scene.plan.resolution_m;
    load.image.origin = scene.plan.origin;
  } else if (!is_plan_png && scene.plan.dxf.empty()) {  // The map itself.
    load.image.resolution_m = scene.map.resolution_m;
    load.image.origin = scene.map.origin;
    if (scene.map.has_resolution) load.dxf.resolution_m = scene.map.resolution_m;
  }
  Result<FloorPlan> plan = preprocess::LoadFloorPlan(path, load);
  if (!plan) return WithContext(plan.error(), "plan of scene '" + scene.name + "'");
  return plan;
}

}  // namespace

Result<int> PlanTextLabels(const sim::Scene& scene) {
  RN_ASSIGN_OR_RETURN(FloorPlan plan, LoadScenePlan(scene));
  return static_cast<int>(plan.labels.size());
}

Result<SiteMap> BuildPlanSite(const sim::Scene& scene) {
  preprocess::PreprocessConfig config;
  config.map_name = scene.name;
  RN_RETURN_IF_ERROR(preprocess::Validate(config));
  const std::filesystem::path path = ScenePlanPath(scene);
  auto in_plan = [&](const Error& e) { return WithContext(e, "plan " + path.string()); };
  Result<FloorPlan> plan = LoadScenePlan(scene);
  if (!plan) return plan.error();
  Result<preprocess::MapCleaning> cleaning = preprocess::CleanStage(plan->grid, config);
  if (!cleaning) return in_plan(cleaning.error());
  Result<SiteMap> site = preprocess::PreprocessCleaned(std::move(*plan), *cleaning, config);
  if (!site) return in_plan(site.error());
  site->provenance.source_path = std::filesystem::absolute(path).lexically_normal().string();
  return site;
}

Result<std::shared_ptr<const SceneSite>> SceneSites::ForPlan(const sim::Scene& scene) {
  const std::string key = scene.name + "|" + scene.file.string();
  std::lock_guard<std::mutex> build(plan_mutex_);
  if (auto it = plan_sites_.find(key); it != plan_sites_.end()) return it->second;
  RN_ASSIGN_OR_RETURN(SiteMap site, BuildPlanSite(scene));
  auto built = std::make_shared<const SceneSite>(SceneSite{std::move(site)});
  plan_sites_.emplace(key, built);
  return built;
}

Result<std::shared_ptr<const SceneSite>> SceneSites::ForScene(const sim::Scene& scene) {
  const std::string key = scene.name + "|" + scene.file.string();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = sites_.find(key); it != sites_.end()) return it->second;
  }
  RN_ASSIGN_OR_RETURN(SiteMap site, BuildSceneSite(scene));
  auto built = std::make_shared<const SceneSite>(SceneSite{std::move(site)});
  std::lock_guard<std::mutex> lock(mutex_);
  auto [it, inserted] = sites_.emplace(key, std::move(built));
  return it->second;
}

}  // namespace reasonnavi::deploy
