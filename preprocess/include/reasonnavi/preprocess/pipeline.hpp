// reasonnavi/preprocess/pipeline.hpp
//
// One-time preprocessing of a floor (DESIGN.md §1.1, §2): room segmentation -> room polygon
// graph -> Poisson-disk nodes -> MLLM renders, collected into a SiteMap ready for the bundle.
//
// Example:
//   RN_ASSIGN_OR_RETURN(FloorPlan plan, LoadFloorPlan("plan.dxf"));
//   Progress progress("preprocess", 4);
//   RN_ASSIGN_OR_RETURN(SiteMap site, Preprocess(std::move(plan), {}, &progress));
#pragma once

#include <string>

#include "reasonnavi/core/progress.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/preprocess/node_sampling.hpp"
#include "reasonnavi/preprocess/render.hpp"
#include "reasonnavi/preprocess/room_graph.hpp"
#include "reasonnavi/preprocess/room_segmentation.hpp"

namespace reasonnavi::preprocess {

struct PreprocessConfig {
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

// Runs the four stages, advancing `progress` (if given) by one per stage (total 4). Fills every
// SiteMap field; provenance gets source_path, reasonnavi_version and created_utc (now, UTC);
// source_sha256 is left empty for the caller, who knows the input files.
// Deterministic except for created_utc.
// Errors: those of Validate, SegmentRooms, BuildRoomGraph, SampleNodes and RenderForMllm,
// prefixed with the stage ("segmentation: ...").
Result<SiteMap> Preprocess(FloorPlan plan, const PreprocessConfig& config = {},
                           Progress* progress = nullptr);

}  // namespace reasonnavi::preprocess
