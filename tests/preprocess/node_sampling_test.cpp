// Tests of reasonnavi/preprocess/node_sampling.hpp: spacing, padding, coverage, determinism,
// room assignment and numbering on synthetic grids, plus a real ROS map when available.
#include "reasonnavi/preprocess/node_sampling.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

namespace reasonnavi::preprocess {
namespace {

// rows x cols grid, all free except a one-cell wall ring, optionally a vertical wall at
// `wall_col` with a door gap of `door_cells` in the middle.
OccupancyGrid TwoRoomGrid(int rows, int cols, double res, int wall_col, int door_cells) {
  OccupancyGrid grid;
  grid.frame = GridFrame{.rows = rows, .cols = cols, .resolution_m = res, .origin = {-1.0, 2.0}};
  grid.cells.assign(grid.frame.size(), CellState::kFree);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const bool ring = r == 0 || c == 0 || r == rows - 1 || c == cols - 1;
      const bool door =
          r >= rows / 2 - door_cells / 2 && r < rows / 2 - door_cells / 2 + door_cells;
      if (ring || (c == wall_col && !door))
        grid.cells[grid.frame.Index({r, c})] = CellState::kOccupied;
    }
  }
  return grid;
}

LabelImage LeftRightRooms(const OccupancyGrid& grid, int wall_col) {
  LabelImage labels(grid.frame.rows, grid.frame.cols, 0);
  for (int r = 0; r < grid.frame.rows; ++r) {
    for (int c = 0; c < grid.frame.cols; ++c) {
      if (grid.at({r, c}) != CellState::kFree) continue;
      labels.at(r, c) = c < wall_col ? 1 : 2;
    }
  }
  return labels;
}

TEST(NodeSampling, ValidateNamesTheField) {
  NodeSamplingConfig config;
  config.radius_m = 0.0;
  auto status = Validate(config);
  ASSERT_FALSE(status.has_value());
  EXPECT_NE(status.error().message.find("radius_m"), std::string::npos);
  config = {};
  config.attempts = 0;
  EXPECT_NE(Validate(config).error().message.find("attempts"), std::string::npos);
  config = {};
  config.wall_padding_m = -0.1;
  EXPECT_NE(Validate(config).error().message.find("wall_padding_m"), std::string::npos);
  config = {};
  config.radius_m = std::nan("");
  EXPECT_FALSE(Validate(config).has_value());
  EXPECT_TRUE(Validate(NodeSamplingConfig{}).has_value());
}

TEST(NodeSampling, SpacingPaddingCoverageAndRooms) {
  const OccupancyGrid grid = TwoRoomGrid(200, 320, 0.05, 160, 20);
  const LabelImage labels = LeftRightRooms(grid, 160);
  const NodeSamplingConfig config;
  auto nodes = SampleNodes(grid, labels, config);
  ASSERT_TRUE(nodes.has_value()) << ToString(nodes.error());
  ASSERT_GT(nodes->size(), 50u);

  // Spacing: all pairs >= r.
  double min_d = 1e9;
  for (std::size_t i = 0; i < nodes->size(); ++i) {
    for (std::size_t j = i + 1; j < nodes->size(); ++j) {
      min_d = std::min(min_d, Distance((*nodes)[i].position, (*nodes)[j].position));
    }
  }
  EXPECT_GE(min_d, config.radius_m);

  // Every node on a walkable cell of the padded mask, with a room.
  auto walkable = ErodedWalkableMask(grid, config.wall_padding_m);
  ASSERT_TRUE(walkable.has_value());
  for (const NavNode& n : *nodes) {
    auto cell = grid.frame.WorldToCell(n.position);
    ASSERT_TRUE(cell.has_value());
    EXPECT_EQ(walkable->at(*cell), 1) << "node " << n.id.value;
    // 0.25 m padding: at least 0.25 m from the wall ring's inner edge (0.05 m thick).
    const Box2 b = grid.frame.WorldBounds();
    EXPECT_GE(n.position.x - b.min.x, 0.05 + 0.25 - 1e-9);
    EXPECT_GE(b.max.y - n.position.y, 0.05 + 0.25 - 1e-9);
    ASSERT_TRUE(n.room.valid());
    EXPECT_EQ(labels.at(*cell), n.room.value + 1);
  }

  // Coverage: no walkable cell centre farther than r from every node (maximal at cell level),
  // so certainly none farther than 2r.
  int far_r = 0;
  for (int r = 0; r < grid.frame.rows; ++r) {
    for (int c = 0; c < grid.frame.cols; ++c) {
      if (walkable->at(r, c) == 0) continue;
      const Point2 p = grid.frame.CellCenter({r, c});
      double best = 1e9;
      for (const NavNode& n : *nodes) best = std::min(best, Distance(p, n.position));
      if (best > config.radius_m) ++far_r;
      ASSERT_LE(best, 2.0 * config.radius_m);
    }
  }
  EXPECT_EQ(far_r, 0);

  // Density N r^2 / A in the Bridson range (boundary loss in a small map lowers it a bit).
  std::size_t walk_cells = 0;
  for (auto v : walkable->data) walk_cells += v;
  const double area = static_cast<double>(walk_cells) * 0.05 * 0.05;
  const double density = static_cast<double>(nodes->size()) * 0.25 / area;
  EXPECT_GT(density, 0.5);
  EXPECT_LT(density, 0.80);
}

TEST(NodeSampling, IdsDenseAndNumbersOneToNWithinEachRoomInReadingOrder) {
  const OccupancyGrid grid = TwoRoomGrid(120, 200, 0.05, 100, 20);
  auto nodes = SampleNodes(grid, LeftRightRooms(grid, 100));
  ASSERT_TRUE(nodes.has_value());
  std::map<std::int64_t, std::vector<NavNode>> by_room;
  for (std::size_t i = 0; i < nodes->size(); ++i) {
    EXPECT_EQ((*nodes)[i].id.value, static_cast<std::int64_t>(i));
    by_room[(*nodes)[i].room.value].push_back((*nodes)[i]);
  }
  ASSERT_EQ(by_room.size(), 2u);
  for (const auto& [room, list] : by_room) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      EXPECT_EQ(list[i].number, static_cast<int>(i) + 1);
      if (i > 0) {
        // Reading order: a later node is not in a higher band (band = radius).
        EXPECT_LE(std::floor(-list[i].position.y / 0.5 + 1e-9) -
                      std::floor(-list[i - 1].position.y / 0.5 + 1e-9),
                  1.0);
      }
    }
  }
}

TEST(NodeSampling, DeterministicForASeedAndDifferentForAnother) {
  const OccupancyGrid grid = TwoRoomGrid(100, 140, 0.05, 70, 20);
  const LabelImage labels = LeftRightRooms(grid, 70);
  auto a = SampleNodes(grid, labels);
  auto b = SampleNodes(grid, labels);
  ASSERT_TRUE(a.has_value() && b.has_value());
  EXPECT_EQ(*a, *b);
  NodeSamplingConfig other;
  other.random_seed = 7;
  auto c = SampleNodes(grid, labels, other);
  ASSERT_TRUE(c.has_value());
  EXPECT_NE(*a, *c);
}

TEST(NodeSampling, SeparateComponentsEachGetNodes) {
  // A full wall (no door) splits the map in two components; both are sampled.
  const OccupancyGrid grid = TwoRoomGrid(100, 200, 0.05, 100, 0);
  auto nodes = SampleNodes(grid, LeftRightRooms(grid, 100));
  ASSERT_TRUE(nodes.has_value());
  std::set<std::int64_t> rooms;
  for (const auto& n : *nodes) rooms.insert(n.room.value);
  EXPECT_EQ(rooms.size(), 2u);
}

TEST(NodeSampling, NarrowCorridorIsCoveredWhenWiderThanThePadding) {
  // A 0.6 m wide, 6 m long corridor: after 0.25 m padding a 0.1 m strip remains.
  OccupancyGrid grid;
  grid.frame = GridFrame{.rows = 20, .cols = 140, .resolution_m = 0.05};
  grid.cells.assign(grid.frame.size(), CellState::kOccupied);
  for (int r = 4; r < 16; ++r) {
    for (int c = 10; c < 130; ++c) grid.cells[grid.frame.Index({r, c})] = CellState::kFree;
  }
  auto nodes = SampleNodes(grid, LabelImage{});
  ASSERT_TRUE(nodes.has_value());
  // 6 m - 0.5 m of padding = 5.5 m of strip; spacing 0.5..1.0 m gives 6..12 nodes.
  EXPECT_GE(nodes->size(), 6u);
  EXPECT_LE(nodes->size(), 12u);
  for (const auto& n : *nodes) EXPECT_FALSE(n.room.valid());  // No labels given.
}

TEST(NodeSampling, UnknownAndOccupiedAreNeverWalkable) {
  OccupancyGrid grid;
  grid.frame = GridFrame{.rows = 60, .cols = 60, .resolution_m = 0.05};
  grid.cells.assign(grid.frame.size(), CellState::kUnknown);
  for (int r = 10; r < 50; ++r) {
    for (int c = 10; c < 50; ++c) grid.cells[grid.frame.Index({r, c})] = CellState::kFree;
  }
  auto mask = ErodedWalkableMask(grid, 0.25);
  ASSERT_TRUE(mask.has_value());
  for (int r = 0; r < 60; ++r) {
    for (int c = 0; c < 60; ++c) {
      const bool inside = r >= 15 && r < 45 && c >= 15 && c < 45;
      EXPECT_EQ(mask->at(r, c), inside ? 1 : 0) << r << "," << c;
    }
  }
}

TEST(NodeSampling, NothingWalkableIsFailedPrecondition) {
  OccupancyGrid grid;
  grid.frame = GridFrame{.rows = 10, .cols = 10, .resolution_m = 0.05};
  grid.cells.assign(grid.frame.size(), CellState::kFree);  // 0.5 m wide: all within padding.
  auto nodes = SampleNodes(grid, LabelImage{});
  ASSERT_FALSE(nodes.has_value());
  EXPECT_EQ(nodes.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(nodes.error().message.find("wall padding"), std::string::npos);
}

TEST(NodeSampling, AssignNodeRoomsGivesWhatSamplingWithTheNewLabelsGives) {
  // Rooms merged after sampling (two rooms become one): renumbering the nodes equals sampling
  // again with the merged labels, positions included, whatever the input order.
  const OccupancyGrid grid = TwoRoomGrid(120, 200, 0.05, 100, 20);
  const LabelImage two = LeftRightRooms(grid, 100);
  LabelImage one = two;
  for (auto& v : one.data) v = v != 0 ? 1 : 0;
  auto sampled = SampleNodes(grid, two);
  ASSERT_TRUE(sampled.has_value());
  std::vector<NavNode> reversed(sampled->rbegin(), sampled->rend());
  auto again = SampleNodes(grid, one);
  ASSERT_TRUE(again.has_value());
  for (const auto* input : {&*sampled, &reversed}) {
    auto assigned = AssignNodeRooms(*input, grid, one);
    ASSERT_TRUE(assigned.has_value()) << ToString(assigned.error());
    EXPECT_EQ(*assigned, *again);
  }
  // And back to two rooms.
  auto split = AssignNodeRooms(*again, grid, two);
  ASSERT_TRUE(split.has_value());
  EXPECT_EQ(*split, *sampled);
  // A node off the grid is refused.
  std::vector<NavNode> off = *sampled;
  off[0].position = {1000.0, 1000.0};
  EXPECT_EQ(AssignNodeRooms(off, grid, one).error().code, ErrorCode::kInvalidArgument);
}

TEST(NodeSampling, LabelSizeMismatchIsInvalidArgument) {
  const OccupancyGrid grid = TwoRoomGrid(40, 40, 0.05, 20, 10);
  auto nodes = SampleNodes(grid, LabelImage(10, 10, 1));
  ASSERT_FALSE(nodes.has_value());
  EXPECT_EQ(nodes.error().code, ErrorCode::kInvalidArgument);
}

TEST(NodeSampling, NodeInAnUnlabelledGapTakesTheNearestRoom) {
  const OccupancyGrid grid = TwoRoomGrid(80, 80, 0.05, 200, 0);  // One room, no inner wall.
  LabelImage labels(80, 80, 0);
  for (int r = 1; r < 79; ++r) {
    for (int c = 1; c < 79; ++c) labels.at(r, c) = (r + c) % 7 == 0 ? 0 : 1;  // Holes.
  }
  auto nodes = SampleNodes(grid, labels);
  ASSERT_TRUE(nodes.has_value());
  for (const auto& n : *nodes) EXPECT_EQ(n.room.value, 0);
}

}  // namespace
}  // namespace reasonnavi::preprocess
