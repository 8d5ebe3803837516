// The scene map loader: LoadFloorPlan with the scene's resolution/origin, unknown cells blocked.
#include "reasonnavi/deploy/scene_map.hpp"

#include <string>

#include "reasonnavi/core/text.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"

namespace reasonnavi::deploy {
namespace {

// The kind LoadFloorPlan dispatches `path` to (by extension, case-insensitive).
sim::MapRefKind KindOfFile(const std::filesystem::path& path) {
  const std::string ext = ToLower(path.extension().string());
  if (ext == ".yaml" || ext == ".yml") return sim::MapRefKind::kYaml;
  if (ext == ".dxf") return sim::MapRefKind::kDxf;
  return sim::MapRefKind::kImage;
}

const char* KindName(sim::MapRefKind kind) {
  switch (kind) {
    case sim::MapRefKind::kImage:
      return "image";
    case sim::MapRefKind::kYaml:
      return "yaml";
    case sim::MapRefKind::kDxf:
      return "dxf";
  }
  return "?";
}

}  // namespace

Result<OccupancyGrid> LoadSceneMap(const sim::MapRef& ref, UnknownCells unknown) {
  if (KindOfFile(ref.path) != ref.kind) {
    return MakeError(ErrorCode::kInvalidArgument, ref.path.string(), ": a scene's '",
                     KindName(ref.kind), "' map cannot be a ", KindName(KindOfFile(ref.path)),
                     " file");
  }
  preprocess::LoadOptions options;
  options.image.resolution_m = ref.resolution_m;
  options.image.origin = ref.origin;
  if (ref.has_resolution) options.dxf.resolution_m = ref.resolution_m;
  RN_ASSIGN_OR_RETURN(FloorPlan plan, preprocess::LoadFloorPlan(ref.path, options));
  OccupancyGrid grid = std::move(plan.grid);
  if (unknown == UnknownCells::kWalls) {
    for (CellState& c : grid.cells) {
      if (c == CellState::kUnknown) c = CellState::kOccupied;
    }
  }
  return grid;
}

sim::MapLoader SceneMapLoader() {
  return [](const sim::MapRef& ref) { return LoadSceneMap(ref, UnknownCells::kWalls); };
}

}  // namespace reasonnavi::deploy
