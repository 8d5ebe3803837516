// reasonnavi/sim/eval_output.hpp
//
// The one trajectory picture of the evaluation world, drawn for every episode of
// WriteEvalOutputs (trajectories/*.png) and for `reasonnavi navigate` (trajectory.png).
//
// Example:
//   RN_RETURN_IF_ERROR(DrawTrajectory(results.episodes[0], scenes[0], "run/trajectory.png"));
#pragma once

#include <filesystem>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace reasonnavi::sim {

// Writes a PNG of the region of interest (path, start, targets and waypoint with a 1.5 m
// margin, clipped to the map), about 800 px on its long side: walls dark, unknown grey, objects
// (targets of `result.target_ids` green, labelled), the path, start and final poses, the
// waypoint and a title line (episode id, success, SPL, steps, DTG).
// Errors: kPermissionDenied (cannot write `path`), kInternal (encoding).
Status DrawTrajectory(const EpisodeResult& result, const Scene& scene,
                      const std::filesystem::path& path);

}  // namespace reasonnavi::sim
