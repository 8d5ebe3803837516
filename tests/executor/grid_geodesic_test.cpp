#include "reasonnavi/executor/grid_geodesic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "grid_world.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::BoxGrid;
using reasonnavi::testing::FillBox;
using reasonnavi::testing::TwoRooms;

// Robot radius 0.4 cells, no inflation: every free cell is valid and costs 1.
CostConfig PlainCells(double res) {
  return {.robot_radius_m = 0.4 * res,
          .inflation_radius_m = 0.4 * res,
          .inflation_weight = 0.0,
          .unknown_penalty = 0.0};
}

TEST(GridGeodesic, OctileLengthInOpenSpace) {
  auto cost = CostMap::Compute(BoxGrid(40, 40, 1.0), PlainCells(1.0));
  ASSERT_TRUE(cost.has_value());
  const GridFrame& f = cost->frame();
  // 20 columns and 10 rows apart: 10 diagonal + 10 straight steps.
  auto g = ShortestGridPath(*cost, f.CellCenter({10, 5}), f.CellCenter({20, 25}),
                            GeodesicWeight::kLength);
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->length_m, 10.0 * std::sqrt(2.0) + 10.0, 1e-9);
  EXPECT_NEAR(g->cost, g->length_m, 1e-9);
  EXPECT_EQ(g->cells.front(), (Cell{10, 5}));
  EXPECT_EQ(g->cells.back(), (Cell{20, 25}));
  for (std::size_t i = 1; i < g->cells.size(); ++i) {
    EXPECT_LE(std::abs(g->cells[i].row - g->cells[i - 1].row), 1);
    EXPECT_LE(std::abs(g->cells[i].col - g->cells[i - 1].col), 1);
  }
}

TEST(GridGeodesic, NoCornerCuttingBetweenDiagonalBlocks) {
  OccupancyGrid g = BoxGrid(10, 10, 1.0);
  // Two blocked cells touching at a corner: (4,4) and (5,5) blocked, (4,5)-(5,4) diagonal only.
  g.cells[g.frame.Index({4, 4})] = CellState::kOccupied;
  g.cells[g.frame.Index({5, 5})] = CellState::kOccupied;
  auto cost = CostMap::Compute(g, PlainCells(1.0));
  ASSERT_TRUE(cost.has_value());
  auto path = ShortestGridPath(*cost, g.frame.CellCenter({4, 5}), g.frame.CellCenter({5, 4}),
                               GeodesicWeight::kLength);
  ASSERT_TRUE(path.has_value());
  EXPECT_GT(path->length_m, std::sqrt(2.0) + 0.5);  // Around a block, not through the corner.
}

TEST(GridGeodesic, CostWeightingStaysOffWallsAndDisconnectedIsNullopt) {
  auto cost = CostMap::Compute(TwoRooms());
  ASSERT_TRUE(cost.has_value());
  auto by_length = ShortestGridPath(*cost, {1.0, 1.0}, {9.0, 5.0}, GeodesicWeight::kLength);
  auto by_cost = ShortestGridPath(*cost, {1.0, 1.0}, {9.0, 5.0}, GeodesicWeight::kCost);
  ASSERT_TRUE(by_length && by_cost);
  EXPECT_GE(by_cost->length_m, by_length->length_m - 1e-9);
  EXPECT_GT(by_cost->cost, by_cost->length_m);  // Inflation costs more than 1 near the door.
  auto closed = CostMap::Compute(TwoRooms(/*door_closed=*/true));
  ASSERT_TRUE(closed.has_value());
  EXPECT_FALSE(ShortestGridPath(*closed, {1.0, 1.0}, {9.0, 5.0}, GeodesicWeight::kLength));
  EXPECT_FALSE(ShortestGridPath(*closed, {0.02, 1.0}, {9.0, 5.0}, GeodesicWeight::kLength));
}

TEST(GridGeodesic, BlendedSharesSpanLengthToCost) {
  auto cost = CostMap::Compute(TwoRooms());
  ASSERT_TRUE(cost.has_value());
  const Point2 a{1.0, 1.0}, b{9.0, 5.0};
  auto by_length = ShortestGridPath(*cost, a, b, GeodesicWeight::kLength);
  auto by_cost = ShortestGridPath(*cost, a, b, GeodesicWeight::kCost);
  auto zero = ShortestBlendedGridPath(*cost, a, b, 0.0);
  auto one = ShortestBlendedGridPath(*cost, a, b, 1.0);
  auto half = ShortestBlendedGridPath(*cost, a, b, 0.5);
  ASSERT_TRUE(by_length && by_cost && zero && one && half);
  EXPECT_EQ(zero->cells, by_length->cells);
  EXPECT_EQ(one->cells, by_cost->cells);
  EXPECT_GE(half->length_m, by_length->length_m - 1e-9);
  EXPECT_LE(half->length_m, by_cost->length_m + 1e-9);
  // Its cost is length + half the inflation excess; between the two extremes' costs.
  EXPECT_GT(half->cost, half->length_m);
  EXPECT_FALSE(ShortestBlendedGridPath(*cost, a, b, 1.5));
  EXPECT_FALSE(ShortestBlendedGridPath(*cost, a, b, -0.1));
  EXPECT_FALSE(ShortestBlendedGridPath(*cost, a, b, std::nan("")));
}

TEST(GridGeodesic, PolylineKeepsTurnsAndCorridorCoversThePath) {
  const GridFrame f{.rows = 20, .cols = 20, .resolution_m = 1.0};
  const std::vector<Cell> path = {{5, 5}, {5, 6}, {5, 7}, {6, 8}, {7, 9}, {7, 10}};
  const std::vector<Point2> line = GeodesicPolyline(f, path, {5.4, 14.6}, {10.5, 12.5});
  // start, then the cells where the direction changes ((5,7) and (7,9)), then the goal.
  ASSERT_EQ(line.size(), 4u);
  EXPECT_EQ(line.front(), (Point2{5.4, 14.6}));
  EXPECT_EQ(line[1], f.CellCenter({5, 7}));
  EXPECT_EQ(line[2], f.CellCenter({7, 9}));
  EXPECT_EQ(line.back(), (Point2{10.5, 12.5}));
  const BinaryMask corridor = Corridor(f, path, 2.0);
  for (const Cell& c : path) EXPECT_EQ(corridor.at(c), 1);
  EXPECT_EQ(corridor.at(Cell{5, 3}), 1);   // 2 cells from (5, 5).
  EXPECT_EQ(corridor.at(Cell{12, 5}), 0);  // Far from the path.
}

// The sphere-traced check must give CostMap::SegmentValid's answer, on a fine inflated map and
// on a coarse map with scattered blocks, for segments of every length and direction.
TEST(GridGeodesic, SegmentValidTracedAgreesWithSegmentValid) {
  OccupancyGrid coarse = BoxGrid(60, 80, 0.25);
  std::mt19937 block_rng(7);
  std::uniform_real_distribution<double> bx(0.0, 20.0), by(0.0, 15.0), bs(0.2, 1.5);
  for (int k = 0; k < 25; ++k) {
    const Point2 lo{bx(block_rng), by(block_rng)};
    FillBox(coarse, {lo, {lo.x + bs(block_rng), lo.y + bs(block_rng)}}, CellState::kOccupied);
  }
  auto fine = CostMap::Compute(TwoRooms());
  auto plain = CostMap::Compute(coarse, PlainCells(0.25));
  ASSERT_TRUE(fine.has_value() && plain.has_value());
  for (const CostMap* cost : {&*fine, &*plain}) {
    const Box2 box = cost->frame().WorldBounds();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> x(box.min.x, box.max.x), y(box.min.y, box.max.y);
    int valid = 0, invalid = 0;
    for (int k = 0; k < 4000; ++k) {
      const Point2 a{x(rng), y(rng)};
      // Half the segments short (near obstacles the trace steps sample by sample).
      const Point2 b = k % 2 == 0 ? Point2{x(rng), y(rng)}
                                  : Point2{a.x + 0.1 * (x(rng) - a.x), a.y + 0.1 * (y(rng) - a.y)};
      const bool expected = cost->SegmentValid(a, b);
      ASSERT_EQ(SegmentValidTraced(*cost, a, b), expected)
          << "(" << a.x << ", " << a.y << ") -> (" << b.x << ", " << b.y << ")";
      (expected ? valid : invalid) += 1;
    }
    EXPECT_GT(valid, 400);  // Both answers occur often, so agreement says something.
    EXPECT_GT(invalid, 400);
  }
}

}  // namespace
}  // namespace reasonnavi::executor
