#include "reasonnavi/executor/occupancy_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "grid_world.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::BoxGrid;
using reasonnavi::testing::FillBox;
using reasonnavi::testing::GridWorld;

TEST(OccupancyMap, SeedsFromStaticGridWithUnknownBorder) {
  const OccupancyGrid g = BoxGrid(40, 60);
  auto map = OccupancyMap::Create(g);
  ASSERT_TRUE(map.has_value());
  EXPECT_EQ(map->frame().rows, 80);  // 1 m border at 5 cm on each side.
  EXPECT_EQ(map->frame().cols, 100);
  EXPECT_EQ(map->State({0, 0}), CellState::kUnknown);
  const Cell wall = map->frame().WorldToCellUnchecked({0.05, 1.0});
  EXPECT_EQ(map->State(wall), CellState::kOccupied);
  const Cell inside = map->frame().WorldToCellUnchecked({1.5, 1.0});
  EXPECT_EQ(map->State(inside), CellState::kFree);
}

TEST(OccupancyMap, RejectsBadConfigNamingTheField) {
  OccupancyMapConfig c;
  c.obstacle_max_height_m = 0.1;
  auto s = Validate(c);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("obstacle_max_height_m"), std::string::npos);
}

TEST(OccupancyMap, RejectsBadRayStepsNamingTheField) {
  ASSERT_TRUE(Validate(OccupancyMapConfig{}).has_value());
  for (double bad : {-0.1, 1.5}) {
    auto s = Validate(OccupancyMapConfig{.hit_inset_cells = bad});
    ASSERT_FALSE(s.has_value());
    EXPECT_NE(s.error().message.find("hit_inset_cells"), std::string::npos);
  }
  for (double bad : {0.0, 1.5}) {
    auto s = Validate(OccupancyMapConfig{.clear_step_cells = bad});
    ASSERT_FALSE(s.has_value());
    EXPECT_NE(s.error().message.find("clear_step_cells"), std::string::npos);
  }
}

TEST(OccupancyMap, DepthMarksUnmappedObstacleAndClearsFreeSpace) {
  OccupancyGrid truth = BoxGrid(80, 120);                          // 6 m x 4 m
  FillBox(truth, {{3.0, 1.5}, {3.3, 2.5}}, CellState::kOccupied);  // a box the plan lacks
  GridWorld world(truth, {}, {.x = 1.0, .y = 2.0, .yaw = 0.0});
  OccupancyGrid plan = BoxGrid(80, 120);
  FillBox(plan, {{0.2, 0.2}, {5.8, 3.8}}, CellState::kUnknown);  // interior never observed
  auto map = OccupancyMap::Create(plan);
  ASSERT_TRUE(map.has_value());
  const Observation obs = world.Observe();
  auto stats = map->Integrate(obs.depth, obs.intrinsics, obs.pose);
  ASSERT_TRUE(stats.has_value()) << ToString(stats.error());
  EXPECT_GT(stats->cells_marked, 0);
  EXPECT_GT(stats->cells_cleared, 0);
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(map->Integrate(obs.depth, obs.intrinsics, obs.pose));
  EXPECT_TRUE(map->IsOccupied(map->frame().WorldToCellUnchecked({3.02, 2.0})));
  EXPECT_EQ(map->State(map->frame().WorldToCellUnchecked({2.0, 2.0})), CellState::kFree);
  // Behind the box: not observed.
  EXPECT_EQ(map->State(map->frame().WorldToCellUnchecked({4.0, 2.0})), CellState::kUnknown);
}

TEST(OccupancyMap, InvalidAndClippedDepthNeitherMarksNorClears) {
  auto map = OccupancyMap::Create(BoxGrid(80, 120));
  ASSERT_TRUE(map.has_value());
  const OccupancyGrid before = map->ToGrid();
  const CameraIntrinsics k = reasonnavi::testing::HabitatIntrinsics(32, 24);
  DepthImage d{.width = 32, .height = 24};
  for (float value : {std::numeric_limits<float>::quiet_NaN(), 0.0f,
                      static_cast<float>(k.min_depth_m), static_cast<float>(k.max_depth_m)}) {
    d.depth_m.assign(std::size_t{32} * 24, value);
    auto stats = map->Integrate(d, k, {.x = 3.0, .y = 2.0});
    ASSERT_TRUE(stats.has_value());
    EXPECT_EQ(stats->cells_marked, 0) << value;
    EXPECT_EQ(stats->cells_cleared, 0) << value;
  }
  EXPECT_EQ(map->ToGrid(), before);
}

TEST(OccupancyMap, RejectsMalformedFramesAndKeepsTheMap) {
  auto map = OccupancyMap::Create(BoxGrid(40, 40));
  ASSERT_TRUE(map.has_value());
  const CameraIntrinsics k = reasonnavi::testing::HabitatIntrinsics(32, 24);
  EXPECT_FALSE(map->Integrate(DepthImage{}, k, {}).has_value());
  DepthImage wrong{
      .width = 16, .height = 12, .depth_m = std::vector<float>(std::size_t{16} * 12, 1.0f)};
  auto r = map->Integrate(wrong, k, {});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("intrinsics"), std::string::npos);
  DepthImage truncated{.width = 32, .height = 24, .depth_m = std::vector<float>(10, 1.0f)};
  EXPECT_FALSE(map->Integrate(truncated, k, {}).has_value());
  CameraIntrinsics bad = k;
  bad.fx = 0.0;
  DepthImage ok{
      .width = 32, .height = 24, .depth_m = std::vector<float>(std::size_t{32} * 24, 1.0f)};
  EXPECT_FALSE(map->Integrate(ok, bad, {}).has_value());
}

TEST(OccupancyMap, CollisionMarksStripAheadAndClearingSparesSaturatedCells) {
  auto map = OccupancyMap::Create(BoxGrid(80, 80));
  ASSERT_TRUE(map.has_value());
  const Pose2 pose{.x = 2.0, .y = 2.0, .yaw = 0.0};
  map->MarkCollision(pose, 3);
  const Cell ahead = map->frame().WorldToCellUnchecked({2.27, 2.0});
  EXPECT_TRUE(map->IsOccupied(ahead));
  EXPECT_TRUE(map->IsOccupied(map->frame().WorldToCellUnchecked({2.27, 2.05})));
  EXPECT_FALSE(map->IsOccupied(map->frame().WorldToCellUnchecked({2.1, 2.0})));
  EXPECT_EQ(map->ClearObstacles({2.0, 2.0}, 1.0), 0);  // saturated: kept
  // Static walls are pinned: depth never clears them.
  EXPECT_TRUE(map->IsOccupied(map->frame().WorldToCellUnchecked({0.02, 2.0})));
}

}  // namespace
}  // namespace reasonnavi::executor
