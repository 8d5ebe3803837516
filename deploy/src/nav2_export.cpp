// `export --nav2`: the map, the route graph and the goal poses of one bundle map. See
// nav2_export.hpp.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "reasonnavi/deploy/nav2_export.hpp"

#include <string>
#include <vector>

#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/preprocess/nav2_export.hpp"

namespace reasonnavi::deploy {
namespace {

std::string GoalName(const cache::Goal& goal) {
  if (goal.kind == GoalKind::kImage && goal.text.empty()) {
    return "image " + goal.image_sha256.substr(0, 12);
  }
  return goal.text;
}

// The pose of every goal with a usable answer; the others are named in `summary.notes`.
Result<std::vector<preprocess::Nav2GoalPose>> GoalPoses(cache::Bundle& bundle, MapId map,
                                                        const SiteMap& site,
                                                        Nav2ExportSummary& summary) {
  RN_ASSIGN_OR_RETURN(const std::vector<cache::Goal> goals,
                      cache::GoalStore(bundle).ListGoals(map));
  summary.goals = static_cast<int>(goals.size());
  const cache::DecisionLog decisions(bundle);
  std::vector<preprocess::Nav2GoalPose> poses;
  for (const cache::Goal& goal : goals) {
    Result<cache::Waypoint> waypoint = decisions.WaypointLookup(map, goal.id);
    if (!waypoint && waypoint.error().code != ErrorCode::kNotFound) return waypoint.error();
    if (!waypoint) {
      summary.notes.push_back("goal '" + GoalName(goal) +
                              "' left out: " + waypoint.error().message);
      continue;
    }
    const preprocess::Nav2Goal request{.name = GoalName(goal),
                                       .kind = std::string(GoalKindName(goal.kind)),
                                       .source = std::string(WaypointSourceName(waypoint->source)),
                                       .room = waypoint->room,
                                       .node = waypoint->node,
                                       .position = waypoint->position};
    Result<preprocess::Nav2GoalPose> pose = preprocess::GoalPose(site, request);
    if (!pose) {
      summary.notes.push_back("goal '" + request.name + "' left out: " + pose.error().message);
      continue;
    }
    poses.push_back(*pose);
  }
  summary.goal_poses = static_cast<int>(poses.size());
  return poses;
}

}  // namespace

Result<Nav2ExportSummary> ExportNav2(cache::Bundle& bundle, MapId map,
                                     const std::filesystem::path& dir) {
  RN_ASSIGN_OR_RETURN(const SiteMap site, bundle.GetMap(map));
  Nav2ExportSummary summary;
  RN_ASSIGN_OR_RETURN(const std::vector<preprocess::Nav2GoalPose> poses,
                      GoalPoses(bundle, map, site, summary));
  RN_RETURN_IF_ERROR(preprocess::WriteNav2Map(site, dir));
  summary.files = {dir / "map.yaml", dir / "map.pgm"};
  const preprocess::RouteGraph graph = preprocess::BuildRouteGraph(site);
  summary.route_nodes = static_cast<int>(graph.nodes.size());
  summary.route_edges = static_cast<int>(graph.edges.size());
  summary.notes.insert(summary.notes.begin(), graph.notes.begin(), graph.notes.end());
  RN_RETURN_IF_ERROR(preprocess::WriteRouteGraph(site, graph, dir / "route_graph.geojson"));
  summary.files.push_back(dir / "route_graph.geojson");
  RN_RETURN_IF_ERROR(preprocess::WriteGoalPoses(site, poses, dir / "goal_poses.yaml"));
  summary.files.push_back(dir / "goal_poses.yaml");
  return summary;
}

}  // namespace reasonnavi::deploy
