// reasonnavi/preprocess/nav2_export.hpp
//
// A preprocessed floor in the files Nav2 reads (issue 14, `reasonnavi export --nav2 DIR`):
//
// - map.yaml + map.pgm for nav2_map_server (and ROS 1 map_server): the site's grid cell for
//   cell, written in trinary mode: free 254, occupied 0, unknown 205; occupied_thresh 0.65 and
//   free_thresh 0.196 (the values of Nav2's map_saver: 205 stays unknown under both the strict
//   and the inclusive comparisons), negate 0, origin [x, y, 0] = the grid's lower-left corner.
//   Reading map.yaml back with LoadRosMap gives the same frame and the same cells.
// - route_graph.geojson in the shape nav2_route's GeoJSON graph loader reads: nodes are Point
//   features with properties id, frame "map" and metadata; edges are MultiLineString features
//   with properties id, startid, endid and metadata. Ids are unique over nodes and edges
//   (nodes 1..N, then edges). nav2_route edges are directed, so every link is written both ways.
//   Nodes: one per room at its label point, one per door at the door's midpoint, and "via"
//   nodes where a straight line from a room's node to its door would leave free space (the
//   free-space path between them, shortened by line of sight). Edges follow the adjacency
//   through doors: room node - door node - other room's node. Node metadata: kind ("room",
//   "door", "via"), room (number), name, and for doors rooms [a, b], names and width_m. Edge
//   metadata: room (the room the edge runs in) and door (the id of the door node it leads to).
//   The collection carries the same `crs` member as the GIS export (GeoJsonCrsMember).
// - goal_poses.yaml: the goal poses of cached decisions (built by deploy::ExportNav2), each a
//   geometry_msgs/PoseStamped in frame "map" ready for navigate_to_pose, plus one `poses` list
//   for the waypoint follower.
//
// Example:
//   RN_RETURN_IF_ERROR(WriteNav2Map(site, "nav2/"));
//   RouteGraph graph = BuildRouteGraph(site);
//   RN_RETURN_IF_ERROR(WriteRouteGraph(site, graph, "nav2/route_graph.geojson"));
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::preprocess {

// The map_server YAML text for `image_name` (a file beside the YAML) and the site's frame.
std::string Nav2MapYamlText(const SiteMap& site, const std::string& image_name);
// map.yaml and map.pgm in `dir` (created if missing).
// Errors: kInvalidArgument (the grid's cell count differs from its frame);
//         kPermissionDenied (cannot create `dir` or write a file in it).
Status WriteNav2Map(const SiteMap& site, const std::filesystem::path& dir);

enum class RouteNodeKind { kRoom, kDoor, kVia };

struct RouteNode {
  int id = 0;  // nav2_route id, 1..N.
  RouteNodeKind kind = RouteNodeKind::kRoom;
  Point2 position;       // World [m], the centre of a free cell.
  RoomId room;           // The room (for a door: the first of its two rooms).
  RoomId other_room;     // Doors only: the second room.
  double width_m = 0.0;  // Doors only: the door segment's length [m].
};

struct RouteEdge {
  int id = 0;  // nav2_route id, after the node ids.
  int start = 0;
  int end = 0;
  RoomId room;   // The room the edge runs in.
  int door = 0;  // Id of the door node the edge's chain leads to.
};

struct RouteGraph {
  std::vector<RouteNode> nodes;  // nodes[i].id == i + 1.
  std::vector<RouteEdge> edges;  // Both directions of every link.
  // What was left out and why: a room or door with no free cell nearby, a door its rooms cannot
  // reach through free space, a graph without edges (which nav2_route refuses).
  std::vector<std::string> notes;
};

// Deterministic. Every edge's straight segment crosses only free cells of its room or of the
// other room of its door.
RouteGraph BuildRouteGraph(const SiteMap& site);
std::string RouteGraphGeoJson(const SiteMap& site, const RouteGraph& graph);
// Errors: kPermissionDenied (cannot write `path`).
Status WriteRouteGraph(const SiteMap& site, const RouteGraph& graph,
                       const std::filesystem::path& path);

// One cached answer to export as a goal pose.
struct Nav2Goal {
  std::string name;    // The goal's text ("bed"), or "image <sha256 prefix>".
  std::string kind;    // "object", "text", "image".
  std::string source;  // "override", "approved", "decision".
  RoomId room;         // The decision's room; unset: the room at `position`.
  NodeId node;         // Unset for direct-coordinate decisions.
  Point2 position;     // The waypoint [m].
};

struct Nav2GoalPose {
  Nav2Goal goal;
  Pose2 pose;          // In free space in goal.room; yaw faces the room (see GoalPose).
  double moved_m = 0;  // How far the waypoint was moved to reach a free cell of its room.
};

// The pose for a goal: the waypoint, or the nearest free cell of its room within 1 m when the
// waypoint's cell is not free or not in that room; the yaw faces the room's centroid, or when
// the pose is within 0.3 m of it, the farthest vertex of the room's outline (a robot standing
// at the centre looks across the room). A goal without a room (a direct-coordinate decision)
// takes the room of the nearest free room cell; the result's goal.room is set either way.
// Errors: kNotFound (goal.room is not a room of the site, or no room cell within 1 m of a
// roomless goal); kFailedPrecondition (no free cell of the room within 1 m of the waypoint).
Result<Nav2GoalPose> GoalPose(const SiteMap& site, const Nav2Goal& goal);
std::string GoalPosesYaml(const SiteMap& site, const std::vector<Nav2GoalPose>& poses);
// Errors: kPermissionDenied (cannot write `path`).
Status WriteGoalPoses(const SiteMap& site, const std::vector<Nav2GoalPose>& poses,
                      const std::filesystem::path& path);

}  // namespace reasonnavi::preprocess
