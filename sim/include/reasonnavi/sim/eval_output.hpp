// reasonnavi/sim/eval_output.hpp
//
// The one trajectory picture of the evaluation world, drawn for every episode of
// WriteEvalOutputs (trajectories/*.png) and for `reasonnavi navigate` (trajectory.png); the
// results table in the layout of the paper's Table 1 (ObjectNav, ImageNav, TextNav SR and SPL,
// one row per agent, reasoner and what the reasoner saw), merged from one or more eval output
// folders, with SR and SPL against episode length (the start's geodesic distance to the goal).
//
// Example:
//   RN_RETURN_IF_ERROR(DrawTrajectory(results.episodes[0], scenes[0], "run/trajectory.png"));
//   RN_RETURN_IF_ERROR(WriteResultsTable({"runs/oracle", "runs/prior"}, "table.md"));
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace reasonnavi::sim {

// Writes a PNG of the region of interest (path, start, targets and waypoint with a 1.5 m
// margin, clipped to the map), about 800 px on its long side: walls dark, unknown grey, objects
// (targets of `result.target_ids` green, labelled), the path, start and final poses, the goal
// candidates (numbered in rank order), the waypoint (the candidate the agent headed for last),
// a title line (episode id, success, SPL, steps, DTG) and a legend naming each mark.
// Errors: kPermissionDenied (cannot write `path`), kInternal (encoding).
Status DrawTrajectory(const EpisodeResult& result, const Scene& scene,
                      const std::filesystem::path& path);

// Which row of the results table one run is, beyond its agent: the reasoner behind the agent
// (empty for agents without one) and what that reasoner saw, in words that start with "ground
// truth", "plan labels", "no labels" or "cached decisions" (e.g. "plan labels: text on 3 of 5
// plans (preprocessed plan.dxf)").
struct EvalRunLabel {
  std::string reasoner;
  std::string input;
};

// WriteEvalOutputs (evaluation.hpp) with the run's row label: summary.json's task entry gets
// "reasoner" and "reasoner_input", results.md (WriteResultsTable of `dir` alone) the row.
// Errors: as WriteEvalOutputs.
Status WriteEvalOutputs(const EvalResults& results, const std::vector<Scene>& scenes,
                        const EvalConfig& config, const std::filesystem::path& dir,
                        const EvalRunLabel& label, bool trajectory_pngs = true);

// Reads each folder's summary.json and episodes.csv (as WriteEvalOutputs writes them) and
// writes `out_md`: Table 1 (one row per agent, reasoner and reasoner input; ObjectNav, ImageNav
// and TextNav SR and SPL in %, "-" for a task no run covered; episodes per task), then per row
// SR and SPL by episode length (start geodesic in 2 m bins, 12 m and more in one), the detector
// of every run, and `<out_md stem>_vs_length.png` beside it (SR and SPL against length, one
// colour per row). Two folders giving the same row the same task are an error.
// Errors: kInvalidArgument (no folders; a summary.json or episodes.csv that is missing, not
// JSON or lacks a field, named with the file; a row and task given twice, naming both folders);
// kPermissionDenied / kInternal (cannot write).
Status WriteResultsTable(const std::vector<std::filesystem::path>& run_dirs,
                         const std::filesystem::path& out_md);

}  // namespace reasonnavi::sim
