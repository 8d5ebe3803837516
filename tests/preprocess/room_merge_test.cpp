#include "reasonnavi/preprocess/room_merge.hpp"

#include <gtest/gtest.h>

namespace reasonnavi::preprocess {
namespace {

// Three rooms in a row on a 2x6 raster (labels 1 1 2 2 3 3), a node in each room, and two
// adjacencies: 0-1 and 1-2.
SiteMap ThreeRooms() {
  SiteMap site;
  site.name = "row";
  site.room_labels = LabelImage(2, 6, 0);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 6; ++c) site.room_labels.at(r, c) = c / 2 + 1;
  }
  for (int k = 0; k < 3; ++k) {
    site.rooms.push_back(
        Room{.id = RoomId{k},
             .number = k + 1,
             .name = "room " + std::to_string(k),
             .type = "office",
             .polygon = {.outer = {{{1.0 * k, 0}, {1.0 * k + 1, 0}, {1.0 * k, 1}}}},
             .area_m2 = 1.0 + k});
    site.nodes.push_back(
        NavNode{.id = NodeId{k}, .number = 1, .position = {0.5 + k, 0.5}, .room = RoomId{k}});
  }
  site.nodes.push_back(NavNode{.id = NodeId{3}, .number = 0, .position = {9, 9}});
  site.adjacency = {
      {.a = RoomId{0}, .b = RoomId{1}, .shared_boundary_m = 1.0, .doors = {{{1, 0}, {1, 1}}}},
      {.a = RoomId{1}, .b = RoomId{2}, .shared_boundary_m = 2.0, .doors = {{{2, 0}, {2, 1}}}}};
  return site;
}

TEST(MergeRooms, RelabelsCellsMovesNodesAndFoldsAdjacency) {
  const SiteMap site = ThreeRooms();
  auto merged = MergeRooms(site, RoomId{0}, RoomId{1});
  ASSERT_TRUE(merged) << ToString(merged.error());
  for (int c = 0; c < 6; ++c) {
    EXPECT_EQ(merged->room_labels.at(1, c), c < 4 ? 1 : 3) << c;
  }
  EXPECT_EQ(merged->nodes[1].room, RoomId{0});
  EXPECT_EQ(merged->nodes[2].room, RoomId{2});
  EXPECT_FALSE(merged->nodes[3].room.valid());
  ASSERT_EQ(merged->rooms.size(), 3u);
  EXPECT_DOUBLE_EQ(merged->rooms[0].area_m2, 3.0);
  EXPECT_EQ(merged->rooms[0].name, "room 0");
  EXPECT_EQ(merged->rooms[1].area_m2, 0.0);
  EXPECT_TRUE(merged->rooms[1].name.empty());
  EXPECT_TRUE(merged->rooms[1].type.empty());
  EXPECT_EQ(merged->rooms[1].polygon, site.rooms[1].polygon) << "no union given: unchanged";
  ASSERT_EQ(merged->adjacency.size(), 1u);
  EXPECT_EQ(merged->adjacency[0].a, RoomId{0});
  EXPECT_EQ(merged->adjacency[0].b, RoomId{2});
  EXPECT_DOUBLE_EQ(merged->adjacency[0].shared_boundary_m, 2.0);
  EXPECT_EQ(merged->adjacency[0].doors, site.adjacency[1].doors);
}

TEST(MergeRooms, FoldedPairsSumTheirBoundariesAndJoinDoors) {
  SiteMap site = ThreeRooms();
  site.adjacency.push_back(
      {.a = RoomId{0}, .b = RoomId{2}, .shared_boundary_m = 0.5, .doors = {{{5, 5}, {6, 6}}}});
  auto merged = MergeRooms(site, RoomId{2}, RoomId{1});
  ASSERT_TRUE(merged);
  ASSERT_EQ(merged->adjacency.size(), 1u);
  EXPECT_EQ(merged->adjacency[0].a, RoomId{0});
  EXPECT_EQ(merged->adjacency[0].b, RoomId{2});
  EXPECT_DOUBLE_EQ(merged->adjacency[0].shared_boundary_m, 1.5);
  ASSERT_EQ(merged->adjacency[0].doors.size(), 2u);
  EXPECT_EQ(merged->adjacency[0].doors[0], site.adjacency[0].doors[0]);
  EXPECT_EQ(merged->adjacency[0].doors[1], site.adjacency[2].doors[0]);
}

TEST(MergeRooms, UnionPolygonReplacesTheKeptAndClearsTheMerged) {
  const PolygonWithHoles2 union_polygon{.outer = {{{0, 0}, {2, 0}, {2, 1}, {0, 1}}}};
  auto merged = MergeRooms(ThreeRooms(), RoomId{0}, RoomId{1}, union_polygon);
  ASSERT_TRUE(merged);
  EXPECT_EQ(merged->rooms[0].polygon, union_polygon);
  EXPECT_TRUE(merged->rooms[1].polygon.outer.vertices.empty());
}

TEST(MergeRooms, SameOrMissingRoomIsInvalidArgument) {
  const SiteMap site = ThreeRooms();
  for (auto [keep, merged] : {std::pair{0, 0}, std::pair{0, 3}, std::pair{-1, 1}}) {
    auto result = MergeRooms(site, RoomId{keep}, RoomId{merged});
    ASSERT_FALSE(result) << keep << " " << merged;
    EXPECT_EQ(result.error().code, ErrorCode::kInvalidArgument);
  }
}

}  // namespace
}  // namespace reasonnavi::preprocess
