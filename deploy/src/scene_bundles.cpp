// Scene bundles: which bundle and map belong to a scene, opened once per scene.
#include "reasonnavi/deploy/scene_bundles.hpp"

#include <filesystem>
#include <utility>
#include <vector>

namespace reasonnavi::deploy {
namespace {

namespace fs = std::filesystem;

// Where the scene's bundle is: the shared one, else <scene folder>/site.db (empty when the
// scene was not read from a file).
fs::path BundlePath(const SceneBundlesConfig& config, const sim::Scene& scene) {
  if (!config.bundle.empty()) return config.bundle;
  if (!scene.file.empty()) return scene.file.parent_path() / "site.db";
  return {};
}

// The scene's bundle (see SceneBundles::ForScene).
Result<std::shared_ptr<SceneBundle>> OpenSceneBundle(const SceneBundlesConfig& config,
                                                     const sim::Scene& scene) {
  const bool given = !config.bundle.empty();
  const fs::path path = BundlePath(config, scene);
  if (path.empty()) {
    if (!config.required) return std::shared_ptr<SceneBundle>();
    return MakeError(ErrorCode::kNotFound, "--reasoner cached: scene '", scene.name,
                     "' was not read from a scene.json, so it has no <scene folder>/site.db; "
                     "pass --bundle FILE");
  }
  std::error_code ec;
  if (!given && !fs::exists(path, ec)) {
    if (!config.required) return std::shared_ptr<SceneBundle>();
    return MakeError(ErrorCode::kNotFound, "--reasoner cached: no bundle for scene '", scene.name,
                     "': tried ", path.string(),
                     " (pass --bundle FILE, or preprocess the scene's "
                     "plan into that file and run `reasonnavi reason` on it)");
  }
  Result<cache::Bundle> opened = cache::Bundle::Open(path, cache::OpenMode::kReadOnly);
  if (!opened) {
    return WithContext(opened.error(),
                       (given ? "--bundle for scene '" : "bundle of scene '") + scene.name + "'");
  }
  // A shared --bundle is matched by map name only; the scene's own site.db may hold one map of
  // any name.
  Result<MapId> map = FindSceneMap(*opened, scene.name, "", /*allow_only_map=*/!given);
  if (!map) {
    if (!config.required) return std::shared_ptr<SceneBundle>();
    return MakeError(map.error().code, "--reasoner cached: no map for scene '", scene.name, "' in ",
                     path.string(), ": ", map.error().message);
  }
  return MakeSceneBundle(std::move(*opened), *map);
}

}  // namespace

Result<MapId> FindSceneMap(const cache::Bundle& bundle, const std::string& scene_name,
                           const std::string& map_name, bool allow_only_map) {
  if (!map_name.empty()) return bundle.FindMap(map_name);
  Result<MapId> by_name = bundle.FindMap(scene_name);
  if (by_name || !allow_only_map) {
    if (by_name) return by_name;
    return WithContext(by_name.error(), "scene '" + scene_name + "'");
  }
  RN_ASSIGN_OR_RETURN(std::vector<cache::MapSummary> maps, bundle.ListMaps());
  if (maps.size() == 1) return maps.front().id;
  std::string names;
  for (const auto& m : maps) names += (names.empty() ? "" : ", ") + m.name;
  return MakeError(ErrorCode::kInvalidArgument, bundle.path().string(), " has ", maps.size(),
                   " maps (", names, ") and none is named '", scene_name, "': pick one with --map");
}

Result<std::shared_ptr<SceneBundle>> MakeSceneBundle(cache::Bundle bundle, MapId map) {
  auto out = std::make_shared<SceneBundle>(std::move(bundle));
  out->map = map;
  RN_ASSIGN_OR_RETURN(SiteMap site, out->bundle.GetMap(map));
  out->site = std::make_shared<const SceneSite>(SceneSite{std::move(site)});
  return out;
}

Result<SceneBundleLocation> LocateSceneBundle(const SceneBundlesConfig& config,
                                              const sim::Scene& scene) {
  SceneBundlesConfig required = config;
  required.required = true;
  RN_ASSIGN_OR_RETURN(std::shared_ptr<SceneBundle> b, OpenSceneBundle(required, scene));
  RN_ASSIGN_OR_RETURN(cache::MapSummary summary, b->bundle.GetMapSummary(b->map));
  return SceneBundleLocation{.path = b->bundle.path(), .map = summary.name};
}

Result<std::shared_ptr<SceneBundle>> SceneBundles::ForScene(const sim::Scene& scene) {
  const std::string key = scene.name + "|" + scene.file.string();
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = bundles_.find(key); it != bundles_.end()) return it->second;
  RN_ASSIGN_OR_RETURN(std::shared_ptr<SceneBundle> b, OpenSceneBundle(config_, scene));
  bundles_.emplace(key, b);
  return b;
}

}  // namespace reasonnavi::deploy
