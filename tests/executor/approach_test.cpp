#include "reasonnavi/executor/approach.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "grid_world.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::BoxGrid;
using reasonnavi::testing::FillBox;

TEST(Approach, AnotherSideIsAwayFromTheTriedOnes) {
  OccupancyGrid g = BoxGrid(120, 120);                         // 6 m x 6 m.
  FillBox(g, {{2.5, 2.5}, {3.5, 3.5}}, CellState::kOccupied);  // The object.
  auto cost = CostMap::Compute(g);
  ASSERT_TRUE(cost.has_value());
  const BinaryMask reachable = cost->ReachableMask({1.0, 1.0});
  const std::vector<Point2> surface = {{2.5, 3.0}, {3.5, 3.0}, {3.0, 2.5}, {3.0, 3.5}};
  const SideRetryConfig config;
  auto first = ApproachFromAnotherSide(*cost, reachable, surface, {}, config);
  ASSERT_TRUE(first.has_value());
  EXPECT_TRUE(cost->IsValidAt(*first));
  double d = 1e9;
  for (const Point2& q : surface) d = std::min(d, Distance(*first, q));
  EXPECT_LT(d, 0.5);  // Right by the object.
  const std::vector<Point2> tried = {*first};
  auto second = ApproachFromAnotherSide(*cost, reachable, surface, tried, config);
  ASSERT_TRUE(second.has_value());
  EXPECT_GT(Distance(*second, *first), config.separation_m);
  // Every side tried (a huge separation): none left.
  const SideRetryConfig wide{.separation_m = 10.0};
  EXPECT_FALSE(ApproachFromAnotherSide(*cost, reachable, surface, tried, wide));
  EXPECT_FALSE(ApproachFromAnotherSide(*cost, reachable, {}, {}, config));
  EXPECT_FALSE(ApproachFromAnotherSide(*cost, BinaryMask(3, 3, 1), surface, {}, config));
}

TEST(Approach, ValidateNamesTheField) {
  EXPECT_TRUE(Validate(SideRetryConfig{}).has_value());
  auto s = Validate(SideRetryConfig{.max_retries = -1});
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("max_retries"), std::string::npos);
  EXPECT_FALSE(Validate(SideRetryConfig{.radius_m = 0.0}).has_value());
}

}  // namespace
}  // namespace reasonnavi::executor

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::BoxGrid;
using reasonnavi::testing::FillBox;

// 6 m x 6 m, a wall at x = 3 with a near door (y in [1.0, 1.9]) and a far one (y in [5.0, 5.7]).
OccupancyGrid TwoDoors() {
  OccupancyGrid g = BoxGrid(120, 120);
  FillBox(g, {{2.95, 0.0}, {3.05, 6.0}}, CellState::kOccupied);
  FillBox(g, {{2.9, 1.0}, {3.1, 1.9}}, CellState::kFree);
  FillBox(g, {{2.9, 5.0}, {3.1, 5.7}}, CellState::kFree);
  return g;
}

BinaryMask WallsOf(const OccupancyGrid& g) {
  BinaryMask walls(g.frame.rows, g.frame.cols, 0);
  for (int r = 0; r < g.frame.rows; ++r) {
    for (int c = 0; c < g.frame.cols; ++c) {
      walls.at(r, c) = g.at({r, c}) == CellState::kOccupied ? 1 : 0;
    }
  }
  return walls;
}

constexpr Point2 kRobot{5.0, 1.4};
constexpr Box2 kTv{{2.45, 0.9}, {2.85, 3.0}};  // Against the wall right by the near door.

// The cost map of the plan with `object` filled in: seen by the robot, not a wall of the plan.
CostMap SeenCost(Box2 object) {
  OccupancyGrid seen = TwoDoors();
  FillBox(seen, object, CellState::kOccupied);
  auto cost = CostMap::Compute(seen);
  EXPECT_TRUE(cost.has_value());
  return cost ? std::move(*cost) : CostMap{};
}

TEST(ApproachWaypoint, AnObjectBlockingTheNearDoorIsApproachedThroughIt) {
  const OccupancyGrid plan = TwoDoors();
  // The TV: the robot cannot pass it, and the waypoint lies inside it.
  const Point2 waypoint{2.65, 1.45};
  const std::optional<CostMap> cost = SeenCost(kTv);
  const BinaryMask reachable = cost->ReachableMask(kRobot);
  const WaypointApproachConfig config;
  auto a = ApproachWaypoint(*cost, reachable, WallsOf(plan), kRobot, waypoint, {}, config);
  ASSERT_TRUE(a.has_value());
  EXPECT_GT(a->x, 3.0);  // On the robot's side of the near door, not round by the far one.
  EXPECT_LE(Distance(*a, waypoint), config.radius_m + 1e-9);
  EXPECT_TRUE(cost->IsValidAt(*a));
  // The nearest valid cell (what relocation picks) is inside the other room.
  auto nearest = cost->RelocateIn(reachable, waypoint);
  ASSERT_TRUE(nearest.has_value());
  EXPECT_LT(nearest->x, 3.0);
}

TEST(ApproachWaypoint, AReachableWaypointIsKeptAndNoCellBehindAWallIsTaken) {
  const OccupancyGrid plan = TwoDoors();
  auto cost = CostMap::Compute(plan);
  ASSERT_TRUE(cost.has_value());
  const BinaryMask reachable = cost->ReachableMask(kRobot);
  const BinaryMask walls = WallsOf(plan);
  const WaypointApproachConfig config;
  // In the open: the waypoint itself, even though a cell short of it is as short a route.
  const Point2 open{4.0, 3.0};
  auto a = ApproachWaypoint(*cost, reachable, walls, kRobot, open, {}, config);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(*a, open);
  // 0.5 m behind the wall, between the doors: a cell on the robot's side 0.8 m from it would be
  // a shorter route, but it cannot see the waypoint through the wall.
  const Point2 behind{2.5, 3.5};
  auto b = ApproachWaypoint(*cost, reachable, walls, kRobot, behind, {}, config);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(*b, behind);  // Reachable through a door: the waypoint itself.
  // Its room sealed off (both doors shut in what the robot saw): no approach at all.
  OccupancyGrid shut = plan;
  FillBox(shut, {{2.9, 0.0}, {3.1, 6.0}}, CellState::kOccupied);
  auto sealed = CostMap::Compute(shut);
  ASSERT_TRUE(sealed.has_value());
  EXPECT_FALSE(
      ApproachWaypoint(*sealed, sealed->ReachableMask(kRobot), walls, kRobot, behind, {}, config));
  // Bad masks: none.
  EXPECT_FALSE(ApproachWaypoint(*cost, BinaryMask(3, 3, 1), walls, kRobot, open, {}, config));
  EXPECT_FALSE(ApproachWaypoint(*cost, reachable, BinaryMask(3, 3, 0), kRobot, open, {}, config));
}

TEST(ApproachWaypoint, KeepsTheCurrentChoiceWithinTheHysteresis) {
  const OccupancyGrid plan = TwoDoors();
  const std::optional<CostMap> cost = SeenCost(kTv);
  const BinaryMask reachable = cost->ReachableMask(kRobot);
  const BinaryMask walls = WallsOf(plan);
  const Point2 waypoint{2.65, 1.45};
  const WaypointApproachConfig config;
  auto best = ApproachWaypoint(*cost, reachable, walls, kRobot, waypoint, {}, config);
  ASSERT_TRUE(best.has_value());
  // A neighbouring cell nearer the waypoint, a route within the hysteresis.
  const Point2 near_best{best->x, best->y + (waypoint.y > best->y ? 0.05 : -0.05)};
  ASSERT_LE(Distance(near_best, waypoint), config.radius_m);
  ASSERT_TRUE(cost->IsValidAt(near_best));
  auto kept = ApproachWaypoint(*cost, reachable, walls, kRobot, waypoint, near_best, config);
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ(*kept, near_best);
  const WaypointApproachConfig strict{.hysteresis_m = 0.0};
  auto moved = ApproachWaypoint(*cost, reachable, walls, kRobot, waypoint, near_best, strict);
  ASSERT_TRUE(moved.has_value());
  EXPECT_EQ(*moved, *best);
}

TEST(WaypointFromAnotherSide, SidesSeeTheWaypointAndAvoidTheTriedOnes) {
  const OccupancyGrid plan = TwoDoors();
  // A large table around the waypoint: no reachable cell within 1.1 m of it.
  const std::optional<CostMap> cost = SeenCost({{3.6, 1.6}, {5.4, 4.4}});
  const Point2 waypoint{4.5, 3.0};
  const BinaryMask reachable = cost->ReachableMask({5.0, 0.8});
  const BinaryMask walls = WallsOf(plan);
  const SideRetryConfig config;
  auto first = WaypointFromAnotherSide(*cost, reachable, walls, waypoint, {}, config);
  ASSERT_TRUE(first.has_value());
  EXPECT_GT(first->x, 3.0);  // Never behind the wall.
  EXPECT_LE(Distance(*first, waypoint), config.radius_m);
  const std::vector<Point2> tried = {*first};
  auto second = WaypointFromAnotherSide(*cost, reachable, walls, waypoint, tried, config);
  ASSERT_TRUE(second.has_value());
  EXPECT_GT(Distance(*second, *first), config.separation_m);
  EXPECT_GE(Distance(*second, waypoint), Distance(*first, waypoint));
  EXPECT_FALSE(WaypointFromAnotherSide(*cost, reachable, walls, waypoint, tried,
                                       SideRetryConfig{.separation_m = 10.0}));
  EXPECT_FALSE(WaypointFromAnotherSide(*cost, reachable, walls, waypoint, {},
                                       SideRetryConfig{.radius_m = 1.0}));
  EXPECT_FALSE(WaypointFromAnotherSide(*cost, BinaryMask(3, 3, 1), walls, waypoint, {}, config));
}

TEST(ApproachWaypoint, ValidateNamesTheField) {
  EXPECT_TRUE(Validate(WaypointApproachConfig{}).has_value());
  auto s = Validate(WaypointApproachConfig{.radius_m = 0.0});
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("WaypointApproachConfig.radius_m"), std::string::npos);
  EXPECT_FALSE(Validate(WaypointApproachConfig{.hysteresis_m = -1.0}).has_value());
  EXPECT_FALSE(Validate(WaypointApproachConfig{.seed_radius_m = std::nan("")}).has_value());
}

}  // namespace
}  // namespace reasonnavi::executor

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::BoxGrid;
using reasonnavi::testing::FillBox;

// Distance from `p` to the box [m].
double BoxDistance(const Box2& b, Point2 p) {
  return std::hypot(std::max({b.min.x - p.x, 0.0, p.x - b.max.x}),
                    std::max({b.min.y - p.y, 0.0, p.y - b.max.y}));
}

// 6 m x 6 m, a wall at y = 2 with a door at x in [4.5, 5.4]; an object in the upper room by the
// left wall. From the lower room, the region within 0.9 m of the object is entered where the
// route from the door meets it, not just above the wall where a straight line would.
TEST(NearestByRoute, EntersTheRegionWhereTheRouteMeetsIt) {
  OccupancyGrid g = BoxGrid(120, 120);
  FillBox(g, {{0.0, 1.95}, {6.0, 2.05}}, CellState::kOccupied);
  FillBox(g, {{4.5, 1.9}, {5.4, 2.1}}, CellState::kFree);
  const Box2 object{{1.0, 3.5}, {1.5, 4.0}};
  auto cost = CostMap::Compute(g);
  ASSERT_TRUE(cost.has_value());
  const Point2 centre{1.25, 3.75};
  const double radius = 0.9 + Distance(centre, object.max);
  auto inside = [&](Point2 p) { return BoxDistance(object, p) <= 0.9; };
  const Point2 below{1.0, 1.0};
  const BinaryMask reachable = cost->ReachableMask(below);
  auto q = NearestByRoute(*cost, reachable, below, centre, radius, inside, 0.5);
  ASSERT_TRUE(q.has_value());
  EXPECT_TRUE(inside(*q));
  EXPECT_TRUE(cost->IsValidAt(*q));
  EXPECT_GT(q->x, 2.0);  // Towards the door; the straight-line nearest has x <= 1.5.
  EXPECT_GT(q->y, 3.0);
  // In the object's room, with nothing in between: the straight-line nearest point.
  const Point2 level{4.0, 3.75};
  q = NearestByRoute(*cost, cost->ReachableMask(level), level, centre, radius, inside, 0.5);
  ASSERT_TRUE(q.has_value());
  EXPECT_LT(Distance(*q, {2.4, 3.75}), 0.08);
  // No region cell, or a mask of another size: none.
  EXPECT_FALSE(NearestByRoute(
      *cost, reachable, below, centre, radius, [](Point2) { return false; }, 0.5));
  EXPECT_FALSE(NearestByRoute(*cost, BinaryMask(3, 3, 1), below, centre, radius, inside, 0.5));
}

}  // namespace
}  // namespace reasonnavi::executor
