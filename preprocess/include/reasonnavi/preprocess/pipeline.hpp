// reasonnavi/preprocess/pipeline.hpp
//
// One-time preprocessing of a floor (docs/design.md §3.2): map cleaning -> room segmentation of
// the cleaned map -> room polygon graph -> Poisson-disk nodes -> MLLM renders, collected into a
// SiteMap ready for the bundle.
//
// The site keeps the input grid (what the robot navigates on). Room labels come from the
// cleaned grid and lie only on cells that are free in both: cells cleaning removed (rays,
// specks, slivers) have no room, and free cells under added wall lines take the room next to
// them. Every room holds at least one node: a room where no node could be placed (a sliver
// along a wall or between double wall lines; with wall_padding_m >= 0.18 m it is also a room a
// robot of radius 0.18 m does not fit in) is merged into the adjacent room that shares the most
// boundary with it, or left without a room when it touches none.
//
// Example:
//   RN_ASSIGN_OR_RETURN(FloorPlan plan, LoadFloorPlan("plan.dxf"));
//   Progress progress("preprocess", kPreprocessStages);
//   RN_ASSIGN_OR_RETURN(SiteMap site, Preprocess(std::move(plan), {}, &progress));
#pragma once

#include <string>

#include "reasonnavi/core/progress.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/preprocess/map_cleaning.hpp"
#include "reasonnavi/preprocess/node_sampling.hpp"
#include "reasonnavi/preprocess/render.hpp"
#include "reasonnavi/preprocess/room_graph.hpp"
#include "reasonnavi/preprocess/room_segmentation.hpp"

namespace reasonnavi::preprocess {

// Stages that Preprocess advances a Progress by: cleaning, rooms, room graph, nodes, renders.
inline constexpr int kPreprocessStages = 5;

struct PreprocessConfig {
  MapCleaningConfig cleaning;
  RoomSegmentationConfig segmentation;
  RoomGraphConfig graph;
  NodeSamplingConfig nodes;
  RenderConfig render;
  std::string map_name = "floor";  // SiteMap::name, unique within a bundle.
};

// Errors: kInvalidArgument naming the field with its path, e.g. "nodes.radius_m".
Status Validate(const PreprocessConfig& config);

// The parameters of `config` as one JSON object (what SiteMap::parameters_json stores).
std::string ParametersJson(const PreprocessConfig& config);

// Runs the stages, advancing `progress` (if given) by one per stage (kPreprocessStages). Fills
// every SiteMap field; plan.notes gets the cleaning summary; provenance gets source_path,
// reasonnavi_version and created_utc (now, UTC); source_sha256 is left empty for the caller,
// who knows the input files. Deterministic except for created_utc.
// Errors: those of Validate, CleanMap, SegmentRooms, BuildRoomGraph, SampleNodes and
// RenderForMllm, prefixed with the stage ("segmentation: ..."); kInvalidArgument when the grid's
// resolution is outside [0.001, 5] m/cell or its origin farther than 1e7 m from zero.
Result<SiteMap> Preprocess(FloorPlan plan, const PreprocessConfig& config = {},
                           Progress* progress = nullptr);

// Preprocess in two calls, for a caller that wants the cleaning itself (e.g. to write its debug
// render): CleanStage is the first stage (CleanMap with config.cleaning, advancing `progress`
// by one; errors prefixed "cleaning: "), PreprocessCleaned the rest, with `cleaning` from
// CleanStage on plan.grid (advancing `progress` by kPreprocessStages - 1).
Result<MapCleaning> CleanStage(const OccupancyGrid& grid, const PreprocessConfig& config = {},
                               Progress* progress = nullptr);
// Errors: as Preprocess; kInvalidArgument if `cleaning` does not match the plan's grid.
Result<SiteMap> PreprocessCleaned(FloorPlan plan, const MapCleaning& cleaning,
                                  const PreprocessConfig& config = {},
                                  Progress* progress = nullptr);

}  // namespace reasonnavi::preprocess
