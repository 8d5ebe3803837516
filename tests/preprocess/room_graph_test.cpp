// Tests for BuildRoomGraph (CGAL polygons, adjacency, names) on synthetic maps.

#include "reasonnavi/preprocess/room_graph.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/room_segmentation.hpp"
#include "room_test_maps.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

// An n x n grid at 0.05 m filled with `fill` and an empty label image for `rooms` rooms; tests
// mark room cells free and labelled.
struct DrawnMap {
  OccupancyGrid grid;
  RoomSegmentation seg;
};

DrawnMap EmptyMap(int n, CellState fill, int rooms) {
  DrawnMap m{.seg = {.labels = LabelImage(n, n, 0), .room_count = rooms}};
  m.grid.frame = GridFrame{.rows = n, .cols = n, .resolution_m = 0.05};
  m.grid.cells.assign(m.grid.frame.size(), fill);
  return m;
}

struct Built {
  OccupancyGrid grid;
  RoomSegmentation seg;
  RoomGraph graph;
};

Built Build(const OccupancyGrid& grid, const std::vector<TextLabel>& labels = {},
            const RoomGraphConfig& config = {}) {
  Built b{.grid = grid};
  auto seg = SegmentRooms(grid);
  EXPECT_TRUE(seg) << ToString(seg.error());
  b.seg = *seg;
  auto graph = BuildRoomGraph(grid, b.seg, labels, config);
  EXPECT_TRUE(graph) << ToString(graph.error());
  if (graph) b.graph = *graph;
  return b;
}

// area_tolerance: allowed |polygon area - cell area| as a fraction of the room's area (the
// simplified boundary moves by at most the tolerance, 0.05 m, along the perimeter).
void ExpectValidRooms(const Built& b, double area_tolerance) {
  ASSERT_EQ(b.graph.rooms.size(), static_cast<std::size_t>(b.seg.room_count));
  for (std::size_t k = 0; k < b.graph.rooms.size(); ++k) {
    const Room& room = b.graph.rooms[k];
    EXPECT_EQ(room.id.value, static_cast<std::int64_t>(k));
    EXPECT_EQ(room.number, static_cast<int>(k) + 1);
    EXPECT_TRUE(Contains(room.polygon, room.label_point)) << "room " << room.number;
    // The label point lies on a cell of that room.
    const auto cell = b.grid.frame.WorldToCell(room.label_point);
    ASSERT_TRUE(cell);
    EXPECT_EQ(b.seg.labels.at(*cell), room.number);
    EXPECT_GT(SignedArea(room.polygon.outer), 0.0) << "outer must be CCW";
    for (const Polygon2& hole : room.polygon.holes) EXPECT_LT(SignedArea(hole), 0.0);
    // Area: exact cell count; the polygon agrees within the simplification tolerance.
    std::int64_t cells = 0;
    for (auto v : b.seg.labels.data) cells += v == room.number;
    EXPECT_DOUBLE_EQ(room.area_m2, static_cast<double>(cells) * 0.05 * 0.05);
    EXPECT_NEAR(Area(room.polygon), room.area_m2, area_tolerance * room.area_m2)
        << "room " << room.number;
  }
}

TEST(BuildRoomGraph, TwoRoomsHavePolygonsAreasAndADoorAdjacency) {
  const Built b = Build(testmaps::TwoRooms());
  ASSERT_EQ(b.graph.rooms.size(), 2U);
  ExpectValidRooms(b, 0.01);
  // Rooms are about 4.85 m x 4.8 m plus the door cells.
  EXPECT_NEAR(b.graph.rooms[0].area_m2 + b.graph.rooms[1].area_m2,
              4.8 * 9.8 - 0.15 * 4.8 + 0.15 * 0.9, 1e-9);
  EXPECT_LT(b.graph.rooms[0].centroid.x, 5.0);
  EXPECT_GT(b.graph.rooms[1].centroid.x, 5.0);
  ASSERT_EQ(b.graph.adjacency.size(), 1U);
  const RoomAdjacency& adj = b.graph.adjacency[0];
  EXPECT_EQ(adj.a.value, 0);
  EXPECT_EQ(adj.b.value, 1);
  ASSERT_EQ(adj.doors.size(), 1U);
  EXPECT_NEAR(adj.doors[0].length(), 0.9, 0.15);
  // They share the wall (4.8 m, through its 0.15 m thickness) including the door.
  EXPECT_GT(adj.shared_boundary_m, 4.0);
  EXPECT_LT(adj.shared_boundary_m, 6.0);
}

TEST(BuildRoomGraph, ExactPolygonWhenToleranceIsZero) {
  RoomGraphConfig config;
  config.simplify_tolerance_m = 0.0;
  const Built b = Build(testmaps::LShape(), {}, config);
  ASSERT_EQ(b.graph.rooms.size(), 1U);
  ExpectValidRooms(b, 1e-9);
  // An L has 6 corners.
  EXPECT_EQ(b.graph.rooms[0].polygon.outer.vertices.size(), 6U);
  EXPECT_TRUE(b.graph.adjacency.empty());
}

TEST(BuildRoomGraph, PillarBecomesAHole) {
  testmaps::Canvas canvas(120, 120);
  canvas.Free(2, 2, 116, 116);
  canvas.Wall(50, 50, 20, 20);  // 1 m x 1 m pillar.
  const Built b = Build(canvas.Grid());
  ASSERT_EQ(b.graph.rooms.size(), 1U);
  ExpectValidRooms(b, 0.01);
  const Room& room = b.graph.rooms[0];
  ASSERT_EQ(room.polygon.holes.size(), 1U);
  EXPECT_NEAR(std::abs(SignedArea(room.polygon.holes[0])), 1.0, 1e-9);
  EXPECT_FALSE(Contains(room.polygon, Point2{.x = 3.0, .y = 3.0}));  // Inside the pillar.
  EXPECT_TRUE(Contains(room.polygon, Point2{.x = 1.0, .y = 1.0}));
}

TEST(BuildRoomGraph, CorridorIsAdjacentToEveryRoomThroughItsDoor) {
  const Built b = Build(testmaps::CorridorWithRooms());
  ASSERT_EQ(b.graph.rooms.size(), 5U);
  ExpectValidRooms(b, 0.01);
  int corridor = -1;
  for (const Room& r : b.graph.rooms) {
    if (r.centroid.y < 1.5) corridor = static_cast<int>(r.id.value);
  }
  ASSERT_GE(corridor, 0);
  int door_edges = 0;
  for (const RoomAdjacency& adj : b.graph.adjacency) {
    EXPECT_LT(adj.a, adj.b);
    if (adj.a.value == corridor || adj.b.value == corridor) {
      ASSERT_EQ(adj.doors.size(), 1U);
      ++door_edges;
    } else {
      EXPECT_TRUE(adj.doors.empty());  // Neighbouring rooms share a wall, not a door.
    }
  }
  EXPECT_EQ(door_edges, 4);
  // Rooms side by side share a 0.15 m wall: adjacent across it.
  EXPECT_EQ(b.graph.adjacency.size(), 4U + 3U);
}

TEST(BuildRoomGraph, TextLabelNamesTheRoomItLiesIn) {
  const std::vector<TextLabel> labels = {
      {.text = "KITCHEN", .position = {.x = 2.5, .y = 2.5}},
      {.text = "  Master Bedroom ", .position = {.x = 7.5, .y = 2.5}},
      {.text = "OUTSIDE", .position = {.x = 50.0, .y = 50.0}},
  };
  const Built b = Build(testmaps::TwoRooms(), labels);
  ASSERT_EQ(b.graph.rooms.size(), 2U);
  EXPECT_EQ(b.graph.rooms[0].name, "KITCHEN");
  EXPECT_EQ(b.graph.rooms[0].type, "kitchen");
  EXPECT_EQ(b.graph.rooms[1].name, "Master Bedroom");
  EXPECT_EQ(b.graph.rooms[1].type, "bedroom");
}

TEST(InferRoomType, RecognisesCommonWords) {
  EXPECT_EQ(InferRoomType("KITCHEN"), "kitchen");
  EXPECT_EQ(InferRoomType("Bedroom 2"), "bedroom");
  EXPECT_EQ(InferRoomType("WC"), "bathroom");
  EXPECT_EQ(InferRoomType("guest toilet"), "bathroom");
  EXPECT_EQ(InferRoomType("Living Room"), "living room");
  EXPECT_EQ(InferRoomType("TV room"), "living room");
  EXPECT_EQ(InferRoomType("lounge"), "living room");
  EXPECT_EQ(InferRoomType("DINING"), "dining room");
  EXPECT_EQ(InferRoomType("Study"), "office");
  EXPECT_EQ(InferRoomType("Corridor"), "hallway");
  EXPECT_EQ(InferRoomType("ENTRANCE"), "hallway");
  EXPECT_EQ(InferRoomType("Storage"), "");
  EXPECT_EQ(InferRoomType("bedside"), "");  // Words, not substrings.
}

TEST(BuildRoomGraph, SameInputGivesSameGraph) {
  const Built a = Build(testmaps::CorridorWithRooms());
  const Built b = Build(testmaps::CorridorWithRooms());
  EXPECT_EQ(a.graph.rooms, b.graph.rooms);
  EXPECT_EQ(a.graph.adjacency, b.graph.adjacency);
}

TEST(BuildRoomGraph, SameGraphForEveryThreadCount) {
  const OccupancyGrid grid = testmaps::CorridorWithRooms();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg);
  RoomGraphConfig serial;
  serial.threads = 1;
  auto one = BuildRoomGraph(grid, *seg, {}, serial);
  ASSERT_TRUE(one) << ToString(one.error());
  for (int threads : {2, 3, 16}) {
    RoomGraphConfig config;
    config.threads = threads;
    auto many = BuildRoomGraph(grid, *seg, {}, config);
    ASSERT_TRUE(many) << ToString(many.error());
    EXPECT_EQ(many->rooms, one->rooms) << threads;
    EXPECT_EQ(many->adjacency, one->adjacency) << threads;
  }
  RoomGraphConfig bad;
  bad.threads = -1;
  EXPECT_NE(Validate(bad).error().message.find("threads"), std::string::npos);
}

TEST(BuildRoomGraph, AdjacencyAcrossAWallOnALargeMapWithEmptyAreas) {
  // 700 x 700 cells at 0.05 m: rooms 1 and 2 meet across a two-cell wall at columns 255..256
  // (where the partition's tiles meet), room 3 lies far away; most of the map is unknown.
  const int n = 700;
  DrawnMap map = EmptyMap(n, CellState::kUnknown, 3);
  OccupancyGrid& grid = map.grid;
  RoomSegmentation& seg = map.seg;
  auto room = [&](int r0, int r1, int c0, int c1, int label) {
    for (int r = r0; r < r1; ++r) {
      for (int c = c0; c < c1; ++c) {
        grid.cells[grid.frame.Index({r, c})] = CellState::kFree;
        seg.labels.at(r, c) = label;
      }
    }
  };
  room(100, 300, 150, 255, 1);
  room(100, 300, 257, 400, 2);
  room(600, 680, 600, 680, 3);
  for (int r = 100; r < 300; ++r) {
    for (int c = 255; c < 257; ++c) grid.cells[grid.frame.Index({r, c})] = CellState::kOccupied;
  }
  auto graph = BuildRoomGraph(grid, seg, {});
  ASSERT_TRUE(graph) << ToString(graph.error());
  ASSERT_EQ(graph->adjacency.size(), 1u);
  EXPECT_EQ(graph->adjacency[0].a, RoomId{0});
  EXPECT_EQ(graph->adjacency[0].b, RoomId{1});
  // The wall is 200 cells (10 m) long; the Voronoi boundary between the rooms runs along it.
  EXPECT_NEAR(graph->adjacency[0].shared_boundary_m, 10.0, 0.5);
}

TEST(BuildRoomGraph, SimplificationDoesNotDependOnMemoryLayout) {
  // A round room (a staircase boundary: many exactly tied simplification costs) with 2x2
  // pillars. CGAL visits tied vertices in an address-dependent order; allocations between the
  // runs move the addresses, and the polygons must not change.
  const int n = 200;
  DrawnMap map = EmptyMap(n, CellState::kOccupied, 1);
  OccupancyGrid& grid = map.grid;
  RoomSegmentation& seg = map.seg;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const int half = n / 2;  // The centre cell (integer division on purpose).
      const double dr = r - half + 0.5, dc = c - half + 0.5;
      const bool pillar = r % 15 < 2 && c % 15 < 2;
      if (dr * dr + dc * dc < 90.0 * 90.0 && !pillar) {
        grid.cells[grid.frame.Index({r, c})] = CellState::kFree;
        seg.labels.at(r, c) = 1;
      }
    }
  }
  auto first = BuildRoomGraph(grid, seg, {});
  ASSERT_TRUE(first) << ToString(first.error());
  ASSERT_GT(first->rooms[0].polygon.holes.size(), 100u);
  for (int run = 1; run < 6; ++run) {
    std::vector<std::vector<int>> churn;
    churn.reserve(static_cast<std::size_t>(run) * 37);
    for (int k = 0; k < run * 37; ++k) churn.emplace_back(static_cast<std::size_t>(3 * k + 1));
    auto again = BuildRoomGraph(grid, seg, {});
    ASSERT_TRUE(again);
    EXPECT_EQ(again->rooms, first->rooms) << "run " << run;
  }
}

TEST(BuildRoomGraph, RingGroupsSharedWithAThreadGiveTheSamePolygon) {
  // A room with over 256 rings (2x2 pillars every 9 cells, a ragged outer boundary) has its
  // ring groups simplified on two threads unless threads == 1; the polygons must be the same.
  const int n = 240;
  DrawnMap map = EmptyMap(n, CellState::kOccupied, 1);
  OccupancyGrid& grid = map.grid;
  RoomSegmentation& seg = map.seg;
  for (int r = 2; r < n - 2; ++r) {
    for (int c = 2; c < n - 2; ++c) {
      const bool pillar = r % 9 < 2 && c % 9 < 2 && r > 3 && c > 3;
      const bool notch = (r + c) % 37 == 0 && r < 6;  // A ragged outer boundary.
      if (pillar || notch) continue;
      grid.cells[grid.frame.Index({r, c})] = CellState::kFree;
      seg.labels.at(r, c) = 1;
    }
  }
  RoomGraphConfig one_thread;
  one_thread.threads = 1;
  auto serial = BuildRoomGraph(grid, seg, {}, one_thread);
  ASSERT_TRUE(serial) << ToString(serial.error());
  ASSERT_GT(serial->rooms[0].polygon.holes.size(), 256u);
  RoomGraphConfig two_threads;
  two_threads.threads = 2;
  for (int run = 0; run < 3; ++run) {
    auto shared = BuildRoomGraph(grid, seg, {}, two_threads);
    ASSERT_TRUE(shared) << ToString(shared.error());
    EXPECT_EQ(shared->rooms, serial->rooms) << "run " << run;
  }
}

TEST(BuildRoomGraph, LabelImageOfWrongSizeIsInvalidArgument) {
  const OccupancyGrid grid = testmaps::TwoRooms();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg);
  RoomSegmentation bad = *seg;
  bad.labels = LabelImage(10, 10, 0);
  auto graph = BuildRoomGraph(grid, bad, {});
  ASSERT_FALSE(graph);
  EXPECT_EQ(graph.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(graph.error().message.find("10x10"), std::string::npos) << graph.error().message;
}

TEST(BuildRoomGraph, LabelOutsideRoomCountIsInvalidArgument) {
  const OccupancyGrid grid = testmaps::TwoRooms();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg);
  RoomSegmentation bad = *seg;
  bad.room_count = 1;
  auto graph = BuildRoomGraph(grid, bad, {});
  ASSERT_FALSE(graph);
  EXPECT_EQ(graph.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(graph.error().message.find("room_count"), std::string::npos);
}

TEST(BuildRoomGraph, BadConfigIsInvalidArgument) {
  RoomGraphConfig config;
  config.simplify_tolerance_m = -0.1;
  EXPECT_FALSE(Validate(config));
  const OccupancyGrid grid = testmaps::TwoRooms();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg);
  auto graph = BuildRoomGraph(grid, *seg, {}, config);
  ASSERT_FALSE(graph);
  EXPECT_EQ(graph.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(graph.error().message.find("simplify_tolerance_m"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::preprocess

namespace reasonnavi::preprocess {
namespace {

// Real scanned and drawn maps (IPA benchmark): every room gets a valid polygon.
TEST(BuildRoomGraphIntegration, IpaMapsGiveValidPolygonsForEveryRoom) {
  RN_REQUIRE_SHARED_DATA("room_segmentation");
  const auto root = testing::SharedDataDir() / "room_segmentation";
  for (const char* file : {"maps/lab_a_scan.png", "maps_furnished/NLB_furnitures.png",
                           "maps/office_e.png", "maps_furnished/lab_intel_furnitures.png"}) {
    auto image = ReadImageFile(root / file);
    ASSERT_TRUE(image) << ToString(image.error());
    OccupancyGrid grid;
    grid.frame = GridFrame{.rows = image->height,
                           .cols = image->width,
                           .resolution_m = 0.05,
                           .origin = {.x = -10.0, .y = 5.0}};
    grid.cells.resize(grid.frame.size());
    for (std::size_t i = 0; i < grid.cells.size(); ++i) {
      grid.cells[i] = image->pixels[i * static_cast<std::size_t>(image->channels)] >= 250
                          ? CellState::kFree
                          : CellState::kOccupied;
    }
    const Built b = Build(grid);
    ASSERT_GT(b.seg.room_count, 5) << file;
    SCOPED_TRACE(file);
    ExpectValidRooms(b, 0.05);
    EXPECT_FALSE(b.graph.adjacency.empty());
  }
}

}  // namespace
}  // namespace reasonnavi::preprocess
