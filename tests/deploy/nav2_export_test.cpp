// deploy::ExportNav2 on the sample apartment (samples/apartment/apartment.dxf) in a bundle with
// cached decisions: the exports are read back with the project's ROS YAML loader, a JSON parser
// and yaml-cpp. The grid is the bundle's, every route edge joins two existing nodes through a
// door and stays in free space, and every goal pose lies in free space in its decision's room.
#include "reasonnavi/deploy/nav2_export.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/core/grid_traversal.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/preprocess/pipeline.hpp"
#include "test_data.hpp"

namespace reasonnavi::deploy {
namespace {

const std::filesystem::path kApartment =
    testing::TestDataDir().parent_path().parent_path() / "samples" / "apartment" / "apartment.dxf";

const Room* RoomNamed(const SiteMap& site, const std::string& name) {
  for (const Room& r : site.rooms) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

const NavNode* NodeIn(const SiteMap& site, const Room& room) {
  for (const NavNode& n : site.nodes) {
    if (n.room == room.id) return &n;
  }
  return nullptr;
}

class Nav2ExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto plan = preprocess::LoadFloorPlan(kApartment);
    ASSERT_TRUE(plan.has_value()) << plan.error().message;
    auto site = preprocess::Preprocess(std::move(*plan));
    ASSERT_TRUE(site.has_value()) << site.error().message;
    site->name = "apartment";
    dir_ = testing::ScratchDir("nav2");
    auto bundle = cache::Bundle::Open(dir_ / "site.db", cache::OpenMode::kCreate);
    ASSERT_TRUE(bundle.has_value()) << bundle.error().message;
    auto map = bundle->PutMap(*site);
    ASSERT_TRUE(map.has_value()) << map.error().message;
    map_ = *map;
    auto stored = bundle->GetMap(map_);
    ASSERT_TRUE(stored.has_value());
    site_ = *stored;
    bundle_ = std::make_unique<cache::Bundle>(std::move(*bundle));
  }

  // A goal with an ok decision at `node` (or, without a node, at `position` in `room`).
  void Decide(const std::string& text, const NavNode* node, Point2 position = {},
              RoomId room = {}) {
    auto goal = cache::GoalStore(*bundle_).PutGoal({.map = map_, .text = text});
    ASSERT_TRUE(goal.has_value()) << goal.error().message;
    cache::Decision d{.goal = *goal, .strategy = node ? "two_stage" : "direct"};
    if (node != nullptr) {
      d.room = node->room;
      d.node = node->id;
      d.position = node->position;
    } else {
      d.room = room;
      d.position = position;
    }
    ASSERT_TRUE(cache::DecisionLog(*bundle_).RecordDecision(d, {}).has_value());
  }

  std::filesystem::path dir_;
  MapId map_;
  SiteMap site_;
  std::unique_ptr<cache::Bundle> bundle_;
};

// The centre of an occupied cell beside a free cell of `room`.
Point2 WallBeside(const SiteMap& site, const Room& room) {
  const GridFrame& frame = site.plan.grid.frame;
  for (int r = 1; r + 1 < frame.rows; ++r) {
    for (int c = 1; c + 1 < frame.cols; ++c) {
      const Cell cell{.row = r, .col = c};
      if (!site.plan.grid.IsFree(cell) || site.room_labels.at(cell) != room.number) continue;
      const Cell wall{.row = r, .col = c - 1};
      if (site.plan.grid.at(wall) == CellState::kOccupied) return frame.CellCenter(wall);
    }
  }
  ADD_FAILURE() << "no wall beside room " << room.number;
  return room.centroid;
}

bool InFree(const SiteMap& site, Point2 a, Point2 b) {
  return TraverseSegment(site.plan.grid.frame, a, b, [&](const CellSpan& s) {
    return site.plan.grid.IsFree(s.cell) && site.room_labels.at(s.cell) > 0;
  });
}

void ExpectRouteGraph(const SiteMap& site, const nlohmann::json& doc) {
  std::map<unsigned, nlohmann::json> nodes;
  std::map<unsigned, std::set<unsigned>> links;
  std::set<unsigned> ids;
  for (const auto& f : doc["features"]) {
    const unsigned id = f["properties"]["id"].get<unsigned>();
    EXPECT_TRUE(ids.insert(id).second) << "duplicate id " << id;
    if (f["geometry"]["type"] == "Point") nodes[id] = f;
  }
  int room_nodes = 0;
  for (const auto& [id, f] : nodes) {
    const auto& meta = f["properties"]["metadata"];
    EXPECT_EQ(f["properties"]["frame"], "map");
    if (meta["kind"] != "room") continue;
    ++room_nodes;
    const Room& room = site.rooms.at(meta["room"].get<std::size_t>() - 1);
    EXPECT_EQ(meta["name"], room.name);
  }
  EXPECT_EQ(room_nodes, static_cast<int>(site.rooms.size()));
  for (const auto& f : doc["features"]) {
    if (f["geometry"]["type"] != "MultiLineString") continue;
    const auto& p = f["properties"];
    ASSERT_TRUE(nodes.contains(p["startid"]) && nodes.contains(p["endid"])) << p.dump();
    const auto& door = nodes.at(p["metadata"]["door"].get<unsigned>())["properties"]["metadata"];
    ASSERT_EQ(door["kind"], "door");
    const int room = p["metadata"]["room"].get<int>();
    EXPECT_TRUE(door["rooms"][0] == room || door["rooms"][1] == room);  // Its door's rooms.
    for (const auto& end : {nodes.at(p["startid"]), nodes.at(p["endid"])}) {
      const auto& meta = end["properties"]["metadata"];
      EXPECT_TRUE(meta["room"] == room || (meta["kind"] == "door" && meta["rooms"][1] == room));
    }
    const auto a = nodes.at(p["startid"])["geometry"]["coordinates"];
    const auto b = nodes.at(p["endid"])["geometry"]["coordinates"];
    EXPECT_TRUE(InFree(site, {a[0], a[1]}, {b[0], b[1]})) << p.dump();
    links[p["startid"]].insert(p["endid"].get<unsigned>());
  }
  // The apartment is one connected flat: every room reaches room 1 along directed edges.
  std::set<unsigned> seen{1};
  std::deque<unsigned> queue{1};
  while (!queue.empty()) {
    for (unsigned next : links[queue.front()]) {
      if (seen.insert(next).second) queue.push_back(next);
    }
    queue.pop_front();
  }
  for (const auto& [id, f] : nodes) EXPECT_TRUE(seen.contains(id)) << "node " << id;
}

TEST_F(Nav2ExportTest, ExportsReadBackAsTheBundlesMapGraphAndPoses) {
  const Room* bedroom = RoomNamed(site_, "BEDROOM");
  const Room* kitchen = RoomNamed(site_, "KITCHEN");
  const Room* living = RoomNamed(site_, "LIVING ROOM");
  ASSERT_TRUE(bedroom && kitchen && living);
  Decide("bed", NodeIn(site_, *bedroom));
  Decide("oven", NodeIn(site_, *kitchen));
  // A direct-coordinate answer on a wall of the living room: moved into free space.
  Decide("sofa", nullptr, WallBeside(site_, *living), living->id);
  ASSERT_TRUE(cache::GoalStore(*bundle_).PutGoal({.map = map_, .text = "piano"}).has_value());

  auto done = ExportNav2(*bundle_, map_, dir_ / "nav2");
  ASSERT_TRUE(done.has_value()) << done.error().message;
  EXPECT_EQ(done->goals, 4);
  EXPECT_EQ(done->goal_poses, 3);
  ASSERT_EQ(done->notes.size(), 1u);
  EXPECT_NE(done->notes[0].find("'piano'"), std::string::npos) << done->notes[0];
  EXPECT_EQ(done->files.size(), 4u);

  // map.yaml through the project's own ROS loader: the bundle's grid, cell for cell.
  auto plan = preprocess::LoadRosMap(dir_ / "nav2" / "map.yaml");
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(plan->grid, site_.plan.grid);

  std::ifstream graph_file(dir_ / "nav2" / "route_graph.geojson");
  const auto graph = nlohmann::json::parse(graph_file);
  ExpectRouteGraph(site_, graph);

  const YAML::Node poses = YAML::LoadFile((dir_ / "nav2" / "goal_poses.yaml").string());
  ASSERT_EQ(poses["goals"].size(), 3u);
  const std::map<std::string, const Room*> want = {
      {"bed", bedroom}, {"oven", kitchen}, {"sofa", living}};
  for (const auto& goal : poses["goals"]) {
    const std::string name = goal["name"].as<std::string>();
    const Room& room = *want.at(name);
    EXPECT_EQ(goal["room"].as<int>(), room.number) << name;
    const auto& p = goal["pose"]["pose"]["position"];
    const Point2 at{p["x"].as<double>(), p["y"].as<double>()};
    const auto cell = site_.plan.grid.frame.WorldToCell(at);
    ASSERT_TRUE(cell.has_value()) << name;
    EXPECT_TRUE(site_.plan.grid.IsFree(*cell)) << name;
    EXPECT_EQ(site_.room_labels.at(*cell), static_cast<int>(room.id.value) + 1) << name;
    const double yaw = goal["yaw"].as<double>();
    if (Distance(at, room.centroid) > 0.3) {
      EXPECT_NEAR(yaw, std::atan2(room.centroid.y - at.y, room.centroid.x - at.x), 1e-9) << name;
    }
    EXPECT_EQ(goal["moved_m"].as<double>() > 0.0, name == "sofa") << name;
  }
}

TEST_F(Nav2ExportTest, AMapWithoutGoalsStillExportsMapAndGraph) {
  auto done = ExportNav2(*bundle_, map_, dir_ / "empty");
  ASSERT_TRUE(done.has_value()) << done.error().message;
  EXPECT_EQ(done->goal_poses, 0);
  EXPECT_GT(done->route_edges, 0);
  const YAML::Node poses = YAML::LoadFile((dir_ / "empty" / "goal_poses.yaml").string());
  EXPECT_EQ(poses["goals"].size(), 0u);
  auto missing = ExportNav2(*bundle_, MapId{99}, dir_ / "none");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "none" / "map.yaml"));
}

}  // namespace
}  // namespace reasonnavi::deploy
