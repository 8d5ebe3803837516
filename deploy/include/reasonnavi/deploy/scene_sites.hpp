// reasonnavi/deploy/scene_sites.hpp
//
// A scene of the evaluation world as a site (core::SiteMap): the static map, rooms from the
// scene's room annotations (rasterised into a label image) or, when it has none, from room
// segmentation, and Poisson-disk navigation nodes. SceneSites builds each scene's site once and
// shares it.
//
// Example:
//   SceneSites sites;
//   RN_ASSIGN_OR_RETURN(std::shared_ptr<const SceneSite> site, sites.ForScene(scene));
#pragma once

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

// Each scene's site, built at first use and kept (keyed by name and file). Thread-safe; two
// threads asking for a new scene at once may both build it, and the first one kept wins.
class SceneSites {
 public:
  // Errors: those of BuildSceneSite (not cached: the next call tries again).
  Result<std::shared_ptr<const SceneSite>> ForScene(const sim::Scene& scene);

 private:
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const SceneSite>> sites_;
};

}  // namespace reasonnavi::deploy
