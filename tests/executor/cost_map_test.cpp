#include "reasonnavi/executor/cost_map.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "grid_world.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::FillBox;
using reasonnavi::testing::TwoRooms;

TEST(CostMap, ValidityKeepsRobotRadiusFromWalls) {
  auto cost = CostMap::Compute(TwoRooms());
  ASSERT_TRUE(cost.has_value());
  EXPECT_TRUE(cost->IsValidAt({2.5, 3.0}));
  EXPECT_FALSE(cost->IsValidAt({0.2, 3.0}));  // 0.1 m from the outer wall
  EXPECT_TRUE(cost->IsValidAt({0.4, 3.0}));
  EXPECT_FALSE(cost->IsValidAt({5.0, 1.0}));  // inside the middle wall
  EXPECT_TRUE(cost->IsValidAt({5.0, 3.0}));   // door centre
  // Cost decays away from walls and is 1 in the open.
  EXPECT_GT(cost->StateCost({0.45, 3.0}), cost->StateCost({1.0, 3.0}));
  EXPECT_DOUBLE_EQ(cost->StateCost({2.5, 3.0}), 1.0);
  EXPECT_TRUE(std::isinf(cost->StateCost({5.0, 1.0})));
}

TEST(CostMap, UnknownSpaceIsValidButPenalised) {
  OccupancyGrid g = TwoRooms();
  FillBox(g, {{6.0, 1.0}, {9.0, 5.0}}, CellState::kUnknown);
  auto cost = CostMap::Compute(g);
  ASSERT_TRUE(cost.has_value());
  EXPECT_TRUE(cost->IsValidAt({7.5, 3.0}));
  EXPECT_DOUBLE_EQ(cost->StateCost({7.5, 3.0}), 2.0);
}

TEST(CostMap, RelocationNeverPicksACellBehindAWall) {
  // The goal sits inside the middle wall, 0.5 m from the door; the robot is in the left room
  // and the door is closed, so the right room is not reachable.
  auto cost = CostMap::Compute(TwoRooms(/*door_closed=*/true));
  ASSERT_TRUE(cost.has_value());
  const Point2 robot{2.0, 3.0};
  auto g = cost->RelocateReachable(robot, {5.0, 1.0});
  ASSERT_TRUE(g.has_value());
  EXPECT_LT(g->x, 5.0);  // left side only
  EXPECT_TRUE(cost->IsValidAt(*g));
  EXPECT_LT(Distance(*g, {5.0, 1.0}), 0.35);
  // A goal deep in the right room has no reachable cell within 2 m.
  EXPECT_FALSE(cost->RelocateReachable(robot, {8.0, 3.0}).has_value());
  // A goal just behind the wall (0.6 m into the right room) has reachable cells within 1 m, but
  // all of them on the robot's side of the wall: none may be picked.
  EXPECT_FALSE(cost->RelocateReachable(robot, {5.65, 3.0}).has_value());
  // A reachable, valid goal is returned unchanged.
  EXPECT_EQ(cost->RelocateReachable(robot, {3.0, 3.0}), (Point2{3.0, 3.0}));
}

TEST(CostMap, RelocationOpenDoorReachesOtherRoom) {
  auto cost = CostMap::Compute(TwoRooms());
  ASSERT_TRUE(cost.has_value());
  auto g = cost->RelocateReachable({2.0, 3.0}, {8.0, 5.95});  // inside the top wall
  ASSERT_TRUE(g.has_value());
  EXPECT_GT(g->x, 5.0);
  EXPECT_TRUE(cost->IsValidAt(*g));
}

TEST(CostMap, RejectsBadConfig) {
  CostConfig c;
  c.inflation_radius_m = 0.1;
  auto r = CostMap::Compute(TwoRooms(), c);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("inflation_radius_m"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::executor
