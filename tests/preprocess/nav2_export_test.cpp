// Tests of reasonnavi/preprocess/nav2_export.hpp on a small two-room site: the map_server files
// read back through LoadRosMap, the route graph's structure and free-space edges, its GeoJSON,
// goal poses (snapping, yaw) and their YAML, and unwritable outputs.
#include "reasonnavi/preprocess/nav2_export.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "reasonnavi/core/grid_traversal.hpp"
#include "reasonnavi/preprocess/export.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

constexpr int kRows = 20;
constexpr int kCols = 30;

// 3.0 x 2.0 m at 0.1 m, origin (-1, 0.5). A wall at column 15 with a door in rows 8..11 splits
// room 1 (left) from room 2 (right); room 1 has an inner wall at column 8, rows 0..14, so its
// label point (column 3) sees the door only around the wall's end. Row 18 of room 2 is unknown.
SiteMap TwoRoomSite() {
  SiteMap site;
  site.name = "two \"rooms\"";
  const GridFrame frame{.rows = kRows, .cols = kCols, .resolution_m = 0.1, .origin = {-1, 0.5}};
  site.plan.grid = {.frame = frame,
                    .cells = std::vector<CellState>(frame.size(), CellState::kFree)};
  site.room_labels = LabelImage(kRows, kCols, 0);
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      const bool border = r == 0 || c == 0 || r == kRows - 1 || c == kCols - 1;
      const bool wall = (c == 15 && (r < 8 || r > 11)) || (c == 8 && r < 15);
      CellState& cell = site.plan.grid.cells[frame.Index({.row = r, .col = c})];
      if (border || wall) cell = CellState::kOccupied;
      if (!border && r == 18 && c > 18) cell = CellState::kUnknown;
      if (cell == CellState::kFree) site.room_labels.at(r, c) = c < 15 ? 1 : 2;
    }
  }
  auto world = [&](int row, int col) { return frame.CellCenter({.row = row, .col = col}); };
  auto rect = [](double x0, double y0, double x1, double y1) {
    return Polygon2{.vertices = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
  };
  site.rooms = {Room{.id = RoomId{0},
                     .number = 1,
                     .name = "STUDY",
                     .type = "office",
                     .polygon = {.outer = rect(-0.9, 0.6, 0.5, 2.4)},
                     .centroid = {-0.2, 1.5},
                     .label_point = world(5, 3)},
                Room{.id = RoomId{1},
                     .number = 2,
                     .name = "HALL",
                     .polygon = {.outer = rect(0.6, 0.6, 1.9, 2.4)},
                     .centroid = {1.25, 1.5},
                     .label_point = world(9, 22)}};
  site.adjacency = {RoomAdjacency{.a = RoomId{0},
                                  .b = RoomId{1},
                                  .shared_boundary_m = 0.4,
                                  .doors = {{.a = {0.55, 1.7}, .b = {0.55, 1.3}}}}};
  return site;
}

std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(Nav2Map, ReadsBackThroughTheRosLoaderAsTheSameGrid) {
  const SiteMap site = TwoRoomSite();
  const auto dir = testing::ScratchDir("map") / "nav2";
  ASSERT_TRUE(WriteNav2Map(site, dir).has_value());
  const std::string pgm = ReadText(dir / "map.pgm");
  ASSERT_EQ(pgm.rfind("P5\n30 20\n255\n", 0), 0u);
  EXPECT_EQ(pgm.size(), 13u + kRows * kCols);
  auto plan = LoadRosMap(dir / "map.yaml");
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(plan->grid.frame, site.plan.grid.frame);  // Origin and resolution exactly.
  EXPECT_EQ(plan->grid.cells, site.plan.grid.cells);  // Free, occupied and unknown cells.
  EXPECT_EQ(plan->notes.find("warning"), std::string::npos) << plan->notes;
  const YAML::Node yaml = YAML::LoadFile((dir / "map.yaml").string());
  EXPECT_EQ(yaml["mode"].as<std::string>(), "trinary");
  EXPECT_EQ(yaml["negate"].as<int>(), 0);
  EXPECT_DOUBLE_EQ(yaml["occupied_thresh"].as<double>(), 0.65);
  EXPECT_DOUBLE_EQ(yaml["free_thresh"].as<double>(), 0.196);
  EXPECT_EQ(yaml["origin"][0].Scalar(), "-1.0");  // A float to every YAML reader.
  EXPECT_FALSE(std::filesystem::exists(dir / "map.yaml.tmp"));
}

TEST(Nav2Map, UnwritableDirectoryIsPermissionDenied) {
  const auto dir = testing::ScratchDir("blocked");
  std::ofstream(dir / "file") << "x";
  auto status = WriteNav2Map(TwoRoomSite(), dir / "file" / "nav2");
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().code, ErrorCode::kPermissionDenied);
  SiteMap broken = TwoRoomSite();
  broken.plan.grid.cells.pop_back();
  status = WriteNav2Map(broken, dir / "nav2");
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().code, ErrorCode::kInvalidArgument);
}

bool SegmentInFree(const SiteMap& site, Point2 a, Point2 b) {
  return TraverseSegment(site.plan.grid.frame, a, b, [&](const CellSpan& span) {
    return site.plan.grid.IsFree(span.cell) && site.room_labels.at(span.cell) > 0;
  });
}

TEST(RouteGraph, RoomsMeetThroughTheirDoorAlongFreeSpace) {
  const SiteMap site = TwoRoomSite();
  const RouteGraph graph = BuildRouteGraph(site);
  EXPECT_TRUE(graph.notes.empty());
  std::map<int, RouteNode> nodes;
  int rooms = 0, doors = 0, vias = 0;
  for (const RouteNode& n : graph.nodes) {
    nodes[n.id] = n;
    rooms += n.kind == RouteNodeKind::kRoom;
    doors += n.kind == RouteNodeKind::kDoor;
    vias += n.kind == RouteNodeKind::kVia;
    EXPECT_TRUE(site.plan.grid.IsFree(*site.plan.grid.frame.WorldToCell(n.position)));
  }
  EXPECT_EQ(rooms, 2);
  EXPECT_EQ(doors, 1);
  EXPECT_GE(vias, 1);  // Around the inner wall of room 1.
  std::set<int> ids;
  for (const auto& [id, n] : nodes) ids.insert(id);
  for (const RouteEdge& e : graph.edges) {
    EXPECT_TRUE(ids.insert(e.id).second) << "duplicate id " << e.id;
    ASSERT_TRUE(nodes.contains(e.start) && nodes.contains(e.end));
    EXPECT_EQ(nodes[e.door].kind, RouteNodeKind::kDoor);
    EXPECT_TRUE(SegmentInFree(site, nodes[e.start].position, nodes[e.end].position))
        << "edge " << e.id << " leaves free space";
    for (int end : {e.start, e.end}) {  // An edge's ends belong to its room or its door.
      const RouteNode& n = nodes[end];
      EXPECT_TRUE(n.room == e.room || (n.kind == RouteNodeKind::kDoor && n.other_room == e.room));
    }
  }
  EXPECT_EQ(graph.edges.size() % 2, 0u);
  EXPECT_EQ(graph.edges.size(), 2u * (2u + static_cast<std::size_t>(vias)));  // A chain.
}

TEST(RouteGraph, ABlockedDoorIsLeftOutWithNotes) {
  SiteMap site = TwoRoomSite();
  for (int r = 8; r <= 11; ++r) {
    site.plan.grid.cells[site.plan.grid.frame.Index({.row = r, .col = 15})] = CellState::kOccupied;
  }
  const RouteGraph graph = BuildRouteGraph(site);
  EXPECT_EQ(graph.nodes.size(), 2u);
  EXPECT_TRUE(graph.edges.empty());
  ASSERT_EQ(graph.notes.size(), 2u);
  EXPECT_NE(graph.notes[0].find("between room 1 and room 2"), std::string::npos) << graph.notes[0];
  EXPECT_NE(graph.notes[1].find("nav2_route refuses"), std::string::npos) << graph.notes[1];
}

TEST(RouteGraph, GeoJsonHasTheShapeNav2RouteReads) {
  const SiteMap site = TwoRoomSite();
  const RouteGraph graph = BuildRouteGraph(site);
  const auto doc = nlohmann::json::parse(RouteGraphGeoJson(site, graph));
  EXPECT_EQ(doc["type"], "FeatureCollection");
  EXPECT_EQ(doc["crs"]["type"], "name");
  EXPECT_EQ(doc["crs"]["properties"]["name"].get<std::string>().rfind("ENGCRS[", 0), 0u);
  std::map<unsigned, nlohmann::json> points;
  std::size_t lines = 0;
  for (const auto& f : doc["features"]) {
    const auto& p = f["properties"];
    ASSERT_TRUE(p["id"].is_number_unsigned());
    if (f["geometry"]["type"] == "Point") {
      EXPECT_EQ(p["frame"], "map");
      EXPECT_TRUE(p["metadata"]["room"].is_number_integer());
      EXPECT_TRUE(p["metadata"]["name"].is_string());
      points[p["id"].get<unsigned>()] = f;
      continue;
    }
    ASSERT_EQ(f["geometry"]["type"], "MultiLineString");
    ++lines;
    const auto& start = points.at(p["startid"].get<unsigned>());  // Nodes come first.
    const auto& end = points.at(p["endid"].get<unsigned>());
    EXPECT_EQ(f["geometry"]["coordinates"][0][0], start["geometry"]["coordinates"]);
    EXPECT_EQ(f["geometry"]["coordinates"][0][1], end["geometry"]["coordinates"]);
    EXPECT_EQ(points.at(p["metadata"]["door"].get<unsigned>())["properties"]["metadata"]["kind"],
              "door");
  }
  EXPECT_EQ(points.size(), graph.nodes.size());
  EXPECT_EQ(lines, graph.edges.size());
  const auto& room1 = points.at(1)["properties"]["metadata"];
  EXPECT_EQ(room1["kind"], "room");
  EXPECT_EQ(room1["room"], 1);
  EXPECT_EQ(room1["name"], "STUDY");
  EXPECT_EQ(room1["type"], "office");
}

TEST(GisGeoJson, DeclaresTheLocalCrsAndHoldsGridDoorsAndAdjacency) {
  const SiteMap site = TwoRoomSite();
  const auto doc = nlohmann::json::parse(GeoJsonText(site));
  EXPECT_EQ(doc["crs"]["type"], "name");
  const std::string wkt = doc["crs"]["properties"]["name"];
  EXPECT_EQ(wkt, LocalCrsWkt(site.name));
  EXPECT_NE(wkt.find("EDATUM[\"two \"\"rooms\"\" map origin\"]"), std::string::npos) << wkt;
  EXPECT_NE(wkt.find("LENGTHUNIT[\"metre\",1]"), std::string::npos);
  EXPECT_FALSE(doc.contains("crs_note"));
  EXPECT_EQ(doc["grid"]["frame"], "map");
  EXPECT_DOUBLE_EQ(doc["grid"]["resolution_m"].get<double>(), 0.1);
  EXPECT_EQ(doc["grid"]["origin"], nlohmann::json::parse("[-1, 0.5]"));
  EXPECT_EQ(doc["grid"]["rows"], kRows);
  EXPECT_EQ(doc["grid"]["cols"], kCols);
  std::map<std::string, nlohmann::json> by_kind;
  for (const auto& f : doc["features"]) by_kind[f["properties"]["kind"]] = f;
  const auto& door = by_kind.at("door");
  EXPECT_EQ(door["geometry"]["type"], "LineString");
  EXPECT_EQ(door["geometry"]["coordinates"], nlohmann::json::parse("[[0.55,1.7],[0.55,1.3]]"));
  EXPECT_EQ(door["properties"]["rooms"], nlohmann::json::parse("[1,2]"));
  EXPECT_NEAR(door["properties"]["width_m"].get<double>(), 0.4, 1e-12);
  const auto& adjacency = by_kind.at("adjacency");
  EXPECT_EQ(adjacency["properties"]["rooms"], nlohmann::json::parse("[1,2]"));
  EXPECT_EQ(adjacency["properties"]["doors"], 1);
  EXPECT_DOUBLE_EQ(adjacency["properties"]["shared_boundary_m"].get<double>(), 0.4);
  EXPECT_EQ(doc["features"].size(), 4u);  // 2 rooms, no nodes, 1 door, 1 adjacency.
}

TEST(GoalPose, FacesTheRoomCentreFromFreeSpaceInTheRoom) {
  const SiteMap site = TwoRoomSite();
  auto at = GoalPose(site, {.name = "bed", .room = RoomId{1}, .position = {0.85, 1.5}});
  ASSERT_TRUE(at.has_value()) << at.error().message;
  EXPECT_DOUBLE_EQ(at->pose.x, 0.85);
  EXPECT_NEAR(at->pose.yaw, 0.0, 1e-12);  // The centroid (1.25, 1.5) is due east.
  EXPECT_EQ(at->moved_m, 0.0);
  // At the centroid itself: towards the farthest outline vertex.
  auto centre = GoalPose(site, {.name = "tv", .room = RoomId{1}, .position = {1.25, 1.45}});
  ASSERT_TRUE(centre.has_value());
  EXPECT_NE(centre->pose.yaw, 0.0);
  // On the wall between the rooms: moved to the nearest free cell of room 2.
  auto wall = GoalPose(site, {.name = "sofa", .room = RoomId{1}, .position = {0.55, 2.15}});
  ASSERT_TRUE(wall.has_value()) << wall.error().message;
  const Cell cell = *site.plan.grid.frame.WorldToCell(wall->pose.position());
  EXPECT_TRUE(site.plan.grid.IsFree(cell));
  EXPECT_EQ(site.room_labels.at(cell), 2);
  EXPECT_NEAR(wall->moved_m, 0.1, 1e-9);
}

TEST(GoalPose, ARoomlessDecisionTakesTheRoomAtItsPosition) {
  const SiteMap site = TwoRoomSite();
  auto direct = GoalPose(site, {.name = "lamp", .position = {0.56, 1.95}});  // On the wall.
  ASSERT_TRUE(direct.has_value()) << direct.error().message;
  const Cell cell = *site.plan.grid.frame.WorldToCell(direct->pose.position());
  EXPECT_TRUE(site.plan.grid.IsFree(cell));
  EXPECT_EQ(site.room_labels.at(cell), static_cast<int>(direct->goal.room.value) + 1);
  EXPECT_EQ(direct->goal.room, RoomId{1});  // x = 0.56 is nearer room 2's first column.
  auto outside = GoalPose(site, {.name = "lamp", .position = {5.0, 5.0}});
  ASSERT_FALSE(outside.has_value());
  EXPECT_EQ(outside.error().code, ErrorCode::kNotFound);
}

TEST(GoalPose, RefusesAnUnknownRoomOrAFarWaypoint) {
  const SiteMap site = TwoRoomSite();
  auto unknown = GoalPose(site, {.name = "bed", .room = RoomId{7}, .position = {1.0, 1.5}});
  ASSERT_FALSE(unknown.has_value());
  EXPECT_EQ(unknown.error().code, ErrorCode::kNotFound);
  EXPECT_NE(unknown.error().message.find("'bed'"), std::string::npos);
  auto far = GoalPose(site, {.name = "bed", .room = RoomId{1}, .position = {-0.8, 1.5}});
  ASSERT_FALSE(far.has_value());
  EXPECT_EQ(far.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(far.error().message.find("room 2"), std::string::npos) << far.error().message;
}

TEST(GoalPose, YamlHoldsPoseStampedGoalsAndAWaypointList) {
  const SiteMap site = TwoRoomSite();
  auto bed = GoalPose(site, {.name = "a \"bed\"",
                             .kind = "object",
                             .source = "approved",
                             .room = RoomId{1},
                             .node = NodeId{4},
                             .position = {1.05, 2.0}});
  ASSERT_TRUE(bed.has_value());
  const auto path = testing::ScratchDir("poses") / "goal_poses.yaml";
  ASSERT_TRUE(WriteGoalPoses(site, {*bed}, path).has_value());
  const YAML::Node doc = YAML::LoadFile(path.string());
  EXPECT_EQ(doc["frame_id"].as<std::string>(), "map");
  ASSERT_EQ(doc["goals"].size(), 1u);
  const YAML::Node goal = doc["goals"][0];
  EXPECT_EQ(goal["name"].as<std::string>(), "a \"bed\"");
  EXPECT_EQ(goal["source"].as<std::string>(), "approved");
  EXPECT_EQ(goal["room"].as<int>(), 2);
  EXPECT_EQ(goal["room_name"].as<std::string>(), "HALL");
  EXPECT_EQ(goal["node"].as<int>(), 4);
  const YAML::Node pose = goal["pose"];
  EXPECT_EQ(pose["header"]["frame_id"].as<std::string>(), "map");
  EXPECT_DOUBLE_EQ(pose["pose"]["position"]["x"].as<double>(), 1.05);
  const double yaw = goal["yaw"].as<double>();
  EXPECT_NEAR(pose["pose"]["orientation"]["z"].as<double>(), std::sin(yaw / 2), 1e-12);
  EXPECT_NEAR(pose["pose"]["orientation"]["w"].as<double>(), std::cos(yaw / 2), 1e-12);
  EXPECT_NEAR(yaw, std::atan2(1.5 - 2.0, 1.25 - 1.05), 1e-12);
  ASSERT_EQ(doc["poses"].size(), 1u);
  EXPECT_DOUBLE_EQ(doc["poses"][0]["pose"]["position"]["y"].as<double>(), 2.0);
  const YAML::Node empty = YAML::Load(GoalPosesYaml(site, {}));
  EXPECT_EQ(empty["goals"].size(), 0u);
  EXPECT_EQ(empty["poses"].size(), 0u);
}

}  // namespace
}  // namespace reasonnavi::preprocess
