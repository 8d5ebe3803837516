// reasonnavi/deploy/nav2_export.hpp
//
// `reasonnavi export site.db --nav2 DIR`: one map of a bundle as the files Nav2 reads (formats in
// reasonnavi/preprocess/nav2_export.hpp): map.yaml + map.pgm for map_server, route_graph.geojson
// for nav2_route, and goal_poses.yaml with one pose per goal that has a usable cached answer
// (the same lookup as `navigate`: the human override first, then approved, then ok decisions).
//
// Example:
//   RN_ASSIGN_OR_RETURN(Nav2ExportSummary done, ExportNav2(bundle, map, "nav2"));
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::deploy {

struct Nav2ExportSummary {
  std::vector<std::filesystem::path> files;  // Written, in order.
  int route_nodes = 0;
  int route_edges = 0;  // Directed edges (every link both ways).
  int goals = 0;        // Goals of the map.
  int goal_poses = 0;   // Goals written to goal_poses.yaml.
  // What was left out and why: route graph notes, goals without a usable answer or pose.
  std::vector<std::string> notes;
};

// Errors: those of Bundle::GetMap, GoalStore::ListGoals and DecisionLog::WaypointLookup (a goal
// whose lookup is kNotFound, or whose pose finds no free cell, is left out with a note instead);
// kInvalidArgument, kPermissionDenied (cannot write in `dir`).
Result<Nav2ExportSummary> ExportNav2(cache::Bundle& bundle, MapId map,
                                     const std::filesystem::path& dir);

}  // namespace reasonnavi::deploy
