// The nav2_route graph of a site: room and door nodes, via nodes where a straight edge would
// leave free space, and the GeoJSON nav2_route's loader reads. See nav2_export.hpp.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include <algorithm>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "export_files.hpp"
#include "nav2_grid.hpp"
#include "reasonnavi/core/text.hpp"
#include "reasonnavi/preprocess/export.hpp"
#include "reasonnavi/preprocess/nav2_export.hpp"

namespace reasonnavi::preprocess {
namespace {

// How far a label point or a door midpoint may move to reach a free cell of its room(s) [m].
constexpr double kSnapRadius_m = 1.0;
// Edges keep this far from walls where the room allows (a robot's radius and a margin) [m].
constexpr double kWantedClearance_m = 0.3;
// A shortcut of the path may pass this close to a wall even where the path kept further away [m].
constexpr double kShortcutClearance_m = 0.2;

const Room* FindRoom(const SiteMap& site, RoomId id) {
  for (const Room& r : site.rooms) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

int LabelOf(RoomId room) { return static_cast<int>(room.value) + 1; }

class GraphBuilder {
 public:
  explicit GraphBuilder(const SiteMap& site) : site_(site) {}

  RouteGraph Build() {
    for (const Room& room : site_.rooms) AddRoomNode(room);
    for (const RoomAdjacency& adj : site_.adjacency) {
      for (const Segment2& door : adj.doors) AddDoor(adj, door);
    }
    if (graph_.edges.empty()) {
      graph_.notes.push_back(
          "route graph: no edges (no two rooms joined by a door); nav2_route refuses a graph "
          "without edges");
    }
    int next_id = static_cast<int>(graph_.nodes.size()) + 1;
    for (RouteEdge& edge : graph_.edges) edge.id = next_id++;
    return std::move(graph_);
  }

 private:
  std::string RoomText(RoomId id) const {
    const Room* room = FindRoom(site_, id);
    return room != nullptr ? "room " + std::to_string(room->number) : "a room";
  }

  int AddNode(RouteNode node) {
    node.id = static_cast<int>(graph_.nodes.size()) + 1;
    graph_.nodes.push_back(node);
    return node.id;
  }

  void AddRoomNode(const Room& room) {
    const internal::FreeSpace space(site_, {LabelOf(room.id)});
    const std::optional<Cell> cell = space.Nearest(room.label_point, kSnapRadius_m);
    if (!cell) {
      graph_.notes.push_back("route graph: " + RoomText(room.id) + " has no free cell within " +
                             JsonNumber(kSnapRadius_m) + " m of its label point; left out");
      return;
    }
    room_node_[room.id.value] = AddNode({.kind = RouteNodeKind::kRoom,
                                         .position = site_.plan.grid.frame.CellCenter(*cell),
                                         .room = room.id});
  }

  void AddDoor(const RoomAdjacency& adj, const Segment2& door) {
    const auto a = room_node_.find(adj.a.value);
    const auto b = room_node_.find(adj.b.value);
    if (a == room_node_.end() || b == room_node_.end()) return;  // Noted in AddRoomNode.
    const internal::FreeSpace space(site_, {LabelOf(adj.a), LabelOf(adj.b)});
    const Point2 mid{.x = (door.a.x + door.b.x) / 2, .y = (door.a.y + door.b.y) / 2};
    const std::optional<Cell> cell = space.Nearest(mid, kSnapRadius_m);
    const std::string what = "the door between " + RoomText(adj.a) + " and " + RoomText(adj.b) +
                             " at (" + JsonNumber(mid.x) + ", " + JsonNumber(mid.y) + ")";
    if (!cell) {
      graph_.notes.push_back("route graph: " + what + " has no free cell nearby; left out");
      return;
    }
    const Point2 at = site_.plan.grid.frame.CellCenter(*cell);
    const Cell cell_a = *site_.plan.grid.frame.WorldToCell(graph_.nodes[a->second - 1].position);
    const Cell cell_b = *site_.plan.grid.frame.WorldToCell(graph_.nodes[b->second - 1].position);
    const std::vector<Cell> path_a = space.Path(cell_a, *cell, kWantedClearance_m);
    const std::vector<Cell> path_b = space.Path(*cell, cell_b, kWantedClearance_m);
    if (path_a.empty() || path_b.empty()) {
      graph_.notes.push_back("route graph: " + what +
                             " cannot be reached through free space from both rooms; left out");
      return;
    }
    const int door_id = AddNode({.kind = RouteNodeKind::kDoor,
                                 .position = at,
                                 .room = adj.a,
                                 .other_room = adj.b,
                                 .width_m = Distance(door.a, door.b)});
    Connect(space, path_a, a->second, door_id, adj.a, door_id);
    Connect(space, path_b, door_id, b->second, adj.b, door_id);
  }

  // Links `from` and `to` (the ends of `path`) both ways, through via nodes at the corners of
  // the line-of-sight shortening of `path`. A shortcut may not pass closer to a wall than the
  // stretch of path it replaces, nor than kShortcutClearance_m where that stretch keeps further.
  void Connect(const internal::FreeSpace& space, const std::vector<Cell>& path, int from, int to,
               RoomId room, int door) {
    const GridFrame& frame = site_.plan.grid.frame;
    int previous = from;
    std::size_t i = 0;
    do {
      std::size_t j = std::min(i + 1, path.size() - 1);
      double floor_m = std::min(space.Clearance(path[i]), space.Clearance(path[j]));
      while (j + 1 < path.size()) {
        const double next_floor = std::min(floor_m, space.Clearance(path[j + 1]));
        if (!space.Clear(frame.CellCenter(path[i]), frame.CellCenter(path[j + 1]),
                         std::min(next_floor, kShortcutClearance_m))) {
          break;
        }
        floor_m = next_floor;
        ++j;
      }
      const int next = j + 1 >= path.size() ? to
                                            : AddNode({.kind = RouteNodeKind::kVia,
                                                       .position = frame.CellCenter(path[j]),
                                                       .room = room});
      graph_.edges.push_back({.start = previous, .end = next, .room = room, .door = door});
      graph_.edges.push_back({.start = next, .end = previous, .room = room, .door = door});
      previous = next;
      i = j;
    } while (i + 1 < path.size());
  }

  const SiteMap& site_;
  RouteGraph graph_;
  std::map<std::int64_t, int> room_node_;  // RoomId value -> node id.
};

std::string Coordinates(Point2 p) { return "[" + JsonNumber(p.x) + "," + JsonNumber(p.y) + "]"; }

std::string RoomMeta(const SiteMap& site, RoomId id, const std::string& key_suffix) {
  const Room* room = FindRoom(site, id);
  return "\"room" + key_suffix + "\":" + (room ? std::to_string(room->number) : "0") + ",\"name" +
         key_suffix + "\":" + JsonQuote(room ? room->name : "");
}

std::string NodeFeature(const SiteMap& site, const RouteNode& node) {
  const char* kind = node.kind == RouteNodeKind::kRoom   ? "room"
                     : node.kind == RouteNodeKind::kDoor ? "door"
                                                         : "via";
  std::string meta = std::string("{\"kind\":\"") + kind + "\"," + RoomMeta(site, node.room, "");
  if (node.kind == RouteNodeKind::kRoom) {
    const Room* room = FindRoom(site, node.room);
    meta += ",\"type\":" + JsonQuote(room ? room->type : "");
  }
  if (node.kind == RouteNodeKind::kDoor) {
    const Room* a = FindRoom(site, node.room);
    const Room* b = FindRoom(site, node.other_room);
    meta += ",\"rooms\":[" + std::to_string(a ? a->number : 0) + "," +
            std::to_string(b ? b->number : 0) + "],\"names\":[" + JsonQuote(a ? a->name : "") +
            "," + JsonQuote(b ? b->name : "") + "],\"width_m\":" + JsonNumber(node.width_m);
  }
  return "{\"type\":\"Feature\",\"geometry\":{\"type\":\"Point\",\"coordinates\":" +
         Coordinates(node.position) + "},\"properties\":{\"id\":" + std::to_string(node.id) +
         ",\"frame\":\"map\",\"metadata\":" + meta + "}}}";
}

std::string EdgeFeature(const SiteMap& site, const RouteGraph& graph, const RouteEdge& edge) {
  const Room* room = FindRoom(site, edge.room);
  return "{\"type\":\"Feature\",\"geometry\":{\"type\":\"MultiLineString\",\"coordinates\":[[" +
         Coordinates(graph.nodes[edge.start - 1].position) + "," +
         Coordinates(graph.nodes[edge.end - 1].position) +
         "]]},\"properties\":{\"id\":" + std::to_string(edge.id) +
         ",\"startid\":" + std::to_string(edge.start) + ",\"endid\":" + std::to_string(edge.end) +
         ",\"metadata\":{\"room\":" + std::to_string(room ? room->number : 0) +
         ",\"door\":" + std::to_string(edge.door) + "}}}";
}

}  // namespace

RouteGraph BuildRouteGraph(const SiteMap& site) { return GraphBuilder(site).Build(); }

std::string RouteGraphGeoJson(const SiteMap& site, const RouteGraph& graph) {
  std::string out =
      "{\"type\":\"FeatureCollection\",\"name\":" + JsonQuote(site.name + " route graph") + ",\n" +
      GeoJsonCrsMember(site.name) + ",\n\"features\":[";
  bool first = true;
  for (const RouteNode& node : graph.nodes) {
    out += (first ? "\n" : ",\n") + NodeFeature(site, node);
    first = false;
  }
  for (const RouteEdge& edge : graph.edges) {
    out += (first ? "\n" : ",\n") + EdgeFeature(site, graph, edge);
    first = false;
  }
  return out + "\n]}\n";
}

Status WriteRouteGraph(const SiteMap& site, const RouteGraph& graph,
                       const std::filesystem::path& path) {
  return internal::WriteTextAtomically(path, RouteGraphGeoJson(site, graph));
}

}  // namespace reasonnavi::preprocess
