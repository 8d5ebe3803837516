// reasonnavi/deploy/scene_bundles.hpp
//
// Scene bundles for the `cached` and `builtin:prior` reasoners: one bundle file with a map per
// scene (matched by map name = scene name), or `<scene folder>/site.db` (its map named like the
// scene, or its only map). Each scene's bundle is opened read-only once and shared between
// episode threads.
//
// Example:
//   SceneBundles bundles({.bundle = "", .required = true});
//   RN_ASSIGN_OR_RETURN(std::shared_ptr<SceneBundle> b, bundles.ForScene(scene));
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/deploy/scene_sites.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace reasonnavi::deploy {

// One scene's bundle, opened read-only, and its map as a site. Lock `mutex` around every use of
// `bundle` (cache::Bundle is not thread-safe); `map` and `site` are immutable after opening.
struct SceneBundle {
  explicit SceneBundle(cache::Bundle b) : bundle(std::move(b)) {}
  std::mutex mutex;
  cache::Bundle bundle;
  MapId map;
  std::shared_ptr<const SceneSite> site;
};

// The bundle's map for a scene: `map_name` if given, else the map named like the scene, else
// (with `allow_only_map`) the bundle's only map. Errors: kNotFound / kInvalidArgument naming
// the bundle, the scene and the maps present.
Result<MapId> FindSceneMap(const cache::Bundle& bundle, const std::string& scene_name,
                           const std::string& map_name = "", bool allow_only_map = true);

// `bundle` with its map `map` read as a site (SceneBundle::site).
// Errors: those of cache::Bundle::GetMap.
Result<std::shared_ptr<SceneBundle>> MakeSceneBundle(cache::Bundle bundle, MapId map);

struct SceneBundlesConfig {
  // One bundle for every scene (matched by map name only); empty = <scene folder>/site.db.
  std::string bundle;
  // Whether a scene without a bundle or map is an error (cached) or nullptr (builtin:prior).
  bool required = false;
};

// Where a scene's bundle and map are (SceneBundles' rule), for writing into it.
struct SceneBundleLocation {
  std::filesystem::path path;
  std::string map;  // The map's name in the bundle.
};

// Errors: kNotFound (no bundle file or no map for the scene; the message names the scene, the
// path and what to run), errors of cache::Bundle::Open.
Result<SceneBundleLocation> LocateSceneBundle(const SceneBundlesConfig& config,
                                              const sim::Scene& scene);

// Each scene's bundle, opened at first use and kept (nullptr kept too). Thread-safe.
class SceneBundles {
 public:
  explicit SceneBundles(SceneBundlesConfig config) : config_(std::move(config)) {}

  // nullptr when the scene has no bundle (or no map for it) and the config does not require
  // one. Errors: kNotFound (required: no bundle or map; the message names the scene and the
  // paths tried); errors of cache::Bundle::Open (even when not required) and GetMap.
  Result<std::shared_ptr<SceneBundle>> ForScene(const sim::Scene& scene);

 private:
  SceneBundlesConfig config_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<SceneBundle>> bundles_;
};

}  // namespace reasonnavi::deploy
