// reasonnavi/deploy/scene_sites.hpp
//
// A scene of the evaluation world as a site (core::SiteMap): the static map, rooms from the
// scene's room annotations (rasterised into a label image) or, when it has none, from room
// segmentation, and Poisson-disk navigation nodes. SceneSites builds each scene's site once and
// shares it. That site is ground truth (the scene's room annotations); the site a user would
// have, preprocessed from the scene's plan drawing, is BuildPlanSite's.
//
// Example:
//   SceneSites sites;
//   RN_ASSIGN_OR_RETURN(std::shared_ptr<const SceneSite> site, sites.ForScene(scene));
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace reasonnavi::deploy {

// A scene as a site: static map, rooms (polygons, names, types, label raster) and nodes.
struct SceneSite {
  SiteMap site;
};

// Builds the site of `scene`; deterministic. Room k of scene.rooms is room id k, number k + 1,
// and labels the free cells whose centres lie in its polygon (first room wins).
// Errors: kFailedPrecondition (no navigation node), errors of preprocess::SegmentRooms and
//         preprocess::SampleNodes.
Result<SiteMap> BuildSceneSite(const sim::Scene& scene);

// The drawing a user would preprocess for `scene`: scene.json's plan.dxf if it names one, else
// its plan.png, else the scene's map file; resolved against the scene file's folder. Empty when
// the scene was not read from a file or has none of them.
std::filesystem::path ScenePlanPath(const sim::Scene& scene);

// The site `reasonnavi preprocess PLAN --map-name <scene name>` writes with default settings,
// through the same library calls (preprocess::LoadFloorPlan, CleanStage, PreprocessCleaned) on
// ScenePlanPath: rooms segmented from the drawing, named and typed only by the drawing's text
// labels (CAD TEXT; a raster plan has none). Nothing of scene.json's ground truth (rooms,
// objects) is used. A plan.png or map image is read at scene.json's resolution and origin.
// Errors: kFailedPrecondition (no plan file: the message names the scene), kNotFound (the file
//         is missing), errors of the loader and of preprocessing, prefixed with the file.
Result<SiteMap> BuildPlanSite(const sim::Scene& scene);

// How many text labels preprocess reads from the scene's plan (ScenePlanPath): CAD TEXT inside
// the building; 0 for a raster plan. Errors: those of BuildPlanSite's loading.
Result<int> PlanTextLabels(const sim::Scene& scene);

// Each scene's sites, built at first use and kept (keyed by name and file). Thread-safe; two
// threads asking ForScene for a new scene at once may both build it, and the first one kept
// wins; ForPlan builds one plan at a time (seconds each), so no plan is preprocessed twice.
class SceneSites {
 public:
  // Ground truth (BuildSceneSite). Errors: those of BuildSceneSite (not cached: the next call
  // tries again).
  Result<std::shared_ptr<const SceneSite>> ForScene(const sim::Scene& scene);
  // The preprocessed plan (BuildPlanSite). Errors: those of BuildPlanSite (not cached).
  Result<std::shared_ptr<const SceneSite>> ForPlan(const sim::Scene& scene);

 private:
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const SceneSite>> sites_;
  std::mutex plan_mutex_;  // Held while a plan is preprocessed.
  std::map<std::string, std::shared_ptr<const SceneSite>> plan_sites_;
};

}  // namespace reasonnavi::deploy
