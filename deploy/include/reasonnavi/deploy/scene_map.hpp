// reasonnavi/deploy/scene_map.hpp
//
// The one loader of scene maps (scene.json's "map"): preprocess::LoadFloorPlan with the
// resolution and origin the scene gives. Scenes (eval, navigate) block unknown cells, as
// sim::MapLoader promises; `scene from-map` keeps them so plan.png can draw them grey.
//
// Example:
//   RN_ASSIGN_OR_RETURN(sim::Scene scene, sim::LoadScene("house/scene.json", SceneMapLoader()));
#pragma once

#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace reasonnavi::deploy {

enum class UnknownCells {
  kWalls,  // Unknown cells become kOccupied (the evaluation world's rule).
  kKeep,   // As loaded (for drawings that show unknown space).
};

// Loads the map `ref` points to. The file's extension picks the loader (LoadFloorPlan) and must
// agree with `ref.kind` (image: anything but .yaml/.yml/.dxf).
// Errors: kInvalidArgument (extension contradicts the kind), and those of LoadFloorPlan
//         (kNotFound, kInvalidArgument, kResourceExhausted; messages name the file).
Result<OccupancyGrid> LoadSceneMap(const sim::MapRef& ref,
                                   UnknownCells unknown = UnknownCells::kWalls);

// LoadSceneMap with unknown cells as walls, for sim::LoadScene / LoadScenes.
sim::MapLoader SceneMapLoader();

}  // namespace reasonnavi::deploy
