#include "reasonnavi/executor/global_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "grid_world.hpp"
#include "reasonnavi/executor/grid_geodesic.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::BoxGrid;
using reasonnavi::testing::FillBox;
using reasonnavi::testing::TwoRooms;

void ExpectValidPath(const CostMap& cost, const std::vector<Point2>& path) {
  ASSERT_GE(path.size(), 2u);
  for (std::size_t i = 1; i < path.size(); ++i) {
    EXPECT_TRUE(cost.SegmentValid(path[i - 1], path[i])) << "segment " << i;
  }
}

TEST(GlobalPlanner, RrtConnectFindsValidPathThroughDoor) {
  auto cost = CostMap::Compute(TwoRooms());
  ASSERT_TRUE(cost.has_value());
  GlobalPlanner planner;
  auto plan = planner.Plan(*cost, {1.0, 1.0}, {9.0, 5.0});
  ASSERT_TRUE(plan.has_value()) << ToString(plan.error());
  ASSERT_EQ(plan->status, PlanStatus::kSolved);
  ExpectValidPath(*cost, plan->path);
  EXPECT_LT(Distance(plan->path.front(), {1.0, 1.0}), 1e-6);
  EXPECT_LT(Distance(plan->path.back(), {9.0, 5.0}), 1e-6);
  // Passes the door; the straight line is 8.9 m, the detour through the door ~9.0 m.
  EXPECT_LT(plan->length_m, 11.0);
  bool through_door = false;
  for (const Point2& p : plan->path)
    through_door |= std::abs(p.x - 5.0) < 0.06 && p.y > 2.6 && p.y < 3.4;
  EXPECT_TRUE(through_door);
}

TEST(GlobalPlanner, SameInputsGiveTheSamePath) {
  auto cost = CostMap::Compute(TwoRooms());
  ASSERT_TRUE(cost.has_value());
  GlobalPlanner a, b;
  auto pa = a.Plan(*cost, {1.0, 5.0}, {8.0, 1.0});
  auto pb = b.Plan(*cost, {1.0, 5.0}, {8.0, 1.0});
  auto pa2 = a.Plan(*cost, {1.0, 5.0}, {8.0, 1.0});
  ASSERT_TRUE(pa && pb && pa2);
  ASSERT_EQ(pa->status, PlanStatus::kSolved);
  EXPECT_EQ(pa->path, pb->path);
  EXPECT_EQ(pa->path, pa2->path);
}

TEST(GlobalPlanner, ReportsInvalidStartGoalAndNoPath) {
  auto cost = CostMap::Compute(TwoRooms(/*door_closed=*/true));
  ASSERT_TRUE(cost.has_value());
  PlannerConfig cfg;
  cfg.max_iterations = 2000;
  GlobalPlanner planner(cfg);
  auto s = planner.Plan(*cost, {5.0, 1.0}, {8.0, 3.0});
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->status, PlanStatus::kStartInvalid);
  auto g = planner.Plan(*cost, {2.0, 3.0}, {0.05, 3.0});
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->status, PlanStatus::kGoalInvalid);
  auto n = planner.Plan(*cost, {2.0, 3.0}, {8.0, 3.0});
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(n->status, PlanStatus::kNoPath);
}

TEST(GlobalPlanner, CostAwarePathKeepsClearOfWalls) {
  // A 2.4 m wide corridor: the path should not hug a wall where it has room.
  OccupancyGrid g = TwoRooms();
  auto cost = CostMap::Compute(g);
  ASSERT_TRUE(cost.has_value());
  GlobalPlanner planner;
  auto plan = planner.Plan(*cost, {1.0, 3.0}, {4.0, 3.0});
  ASSERT_TRUE(plan && plan->status == PlanStatus::kSolved);
  for (const Point2& p : plan->path) EXPECT_GT(cost->DistanceAt(p), 0.5);
}

// A 0.5 m channel 6 m long straight to the goal, or a 1.4 m wide way round above it: the cost
// objective alone prefers the way round (more than 15% longer).
OccupancyGrid ChannelOrDetour() {
  OccupancyGrid g = BoxGrid(100, 200);
  FillBox(g, {{2.0, 0.0}, {8.0, 1.75}}, CellState::kOccupied);
  FillBox(g, {{2.0, 2.25}, {8.0, 3.5}}, CellState::kOccupied);
  return g;
}

TEST(GlobalPlanner, LengthBoundKeepsTheShortWayThroughAChannel) {
  auto cost = CostMap::Compute(ChannelOrDetour());
  ASSERT_TRUE(cost.has_value());
  const Point2 start{1.0, 2.0}, goal{9.0, 2.0};
  auto by_length = ShortestGridPath(*cost, start, goal, GeodesicWeight::kLength);
  auto by_cost = ShortestGridPath(*cost, start, goal, GeodesicWeight::kCost);
  ASSERT_TRUE(by_length && by_cost);
  ASSERT_GT(by_cost->length_m, 1.15 * by_length->length_m);  // The premise.
  GlobalPlanner bounded;                                     // Default: max_length_excess 0.05.
  auto plan = bounded.Plan(*cost, start, goal);
  ASSERT_TRUE(plan && plan->status == PlanStatus::kSolved);
  ExpectValidPath(*cost, plan->path);
  EXPECT_LE(plan->length_m, 1.05 * by_length->length_m + 1e-9);
  EXPECT_TRUE(std::all_of(plan->path.begin(), plan->path.end(),
                          [](const Point2& p) { return p.y < 2.5; }));  // Through the channel.
  GlobalPlanner unbounded(
      PlannerConfig{.max_length_excess = std::numeric_limits<double>::infinity()});
  auto round = unbounded.Plan(*cost, start, goal);
  ASSERT_TRUE(round && round->status == PlanStatus::kSolved);
  EXPECT_GT(round->length_m, 1.15 * by_length->length_m);
  EXPECT_LT(round->cost, plan->cost);  // The bound costs clearance, and says so in the cost.
}

// A serpentine of 0.25 m cells (Moving AI style: every free cell valid, cost 1): the path must
// stay valid and within the bound, and the shortcut must straighten each leg, so the result is
// shorter than the 8-connected geodesic it started from.
TEST(GlobalPlanner, ShortcutStraightensALongSerpentine) {
  OccupancyGrid g = BoxGrid(80, 80, 0.25);  // 20 m x 20 m.
  for (int k = 0; k < 6; ++k) {             // Walls across from alternating sides, 2.5 m apart.
    const double y = 2.5 * (k + 1);
    const double x0 = k % 2 == 0 ? 0.0 : 3.0;
    FillBox(g, {{x0, y}, {x0 + 17.0, y + 0.5}}, CellState::kOccupied);
  }
  auto cost = CostMap::Compute(g, CostConfig{.robot_radius_m = 0.1,
                                             .inflation_radius_m = 0.1,
                                             .inflation_weight = 0.0,
                                             .unknown_penalty = 0.0});
  ASSERT_TRUE(cost.has_value());
  const Point2 start{1.0, 1.0}, goal{1.0, 19.0};
  auto geodesic = ShortestGridPath(*cost, start, goal, GeodesicWeight::kLength);
  ASSERT_TRUE(geodesic.has_value());
  ASSERT_GT(geodesic->length_m, 80.0);  // The premise: six legs of ~15 m.
  GlobalPlanner planner, again;
  auto plan = planner.Plan(*cost, start, goal);
  auto repeat = again.Plan(*cost, start, goal);
  ASSERT_TRUE(plan && plan->status == PlanStatus::kSolved);
  ExpectValidPath(*cost, plan->path);
  EXPECT_LT(plan->length_m, 0.99 * geodesic->length_m);
  ASSERT_TRUE(repeat.has_value());
  EXPECT_EQ(repeat->path, plan->path);
}

// In open space the 8-connected staircase shortcuts to the straight segment.
TEST(GlobalPlanner, OpenSpaceShortcutsToTheStraightLine) {
  auto cost = CostMap::Compute(BoxGrid(100, 200, 0.05), CostConfig{.robot_radius_m = 0.1,
                                                                   .inflation_radius_m = 0.1,
                                                                   .inflation_weight = 0.0,
                                                                   .unknown_penalty = 0.0});
  ASSERT_TRUE(cost.has_value());
  const Point2 start{1.0, 1.0}, goal{9.0, 3.7};
  GlobalPlanner planner;
  auto plan = planner.Plan(*cost, start, goal);
  ASSERT_TRUE(plan && plan->status == PlanStatus::kSolved);
  EXPECT_NEAR(plan->length_m, Distance(start, goal), 1e-6);
}

TEST(GlobalPlanner, QualityModesSolve) {
  auto cost = CostMap::Compute(TwoRooms());
  ASSERT_TRUE(cost.has_value());
  for (PlannerKind kind : {PlannerKind::kPrmStar, PlannerKind::kInformedRrtStar}) {
    PlannerConfig cfg;
    cfg.kind = kind;
    cfg.quality_time_s = 0.3;
    GlobalPlanner planner(cfg);
    auto plan = planner.Plan(*cost, {1.0, 1.0}, {9.0, 5.0});
    ASSERT_TRUE(plan.has_value());
    if (plan->status == PlanStatus::kSolved) ExpectValidPath(*cost, plan->path);
    EXPECT_EQ(plan->status, PlanStatus::kSolved) << static_cast<int>(kind);
  }
}

TEST(GlobalPlanner, RejectsBadConfig) {
  PlannerConfig cfg;
  cfg.time_limit_s = -1.0;
  auto cost = CostMap::Compute(TwoRooms());
  ASSERT_TRUE(cost.has_value());
  GlobalPlanner planner(cfg);
  auto r = planner.Plan(*cost, {1.0, 1.0}, {2.0, 2.0});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("time_limit_s"), std::string::npos);
}

TEST(GlobalPlanner, RejectsBadSimplifierFieldsNamingThem) {
  ASSERT_TRUE(Validate(PlannerConfig{}).has_value());
  auto rejects = [](PlannerConfig c, const char* field) {
    auto s = Validate(c);
    ASSERT_FALSE(s.has_value()) << field;
    EXPECT_NE(s.error().message.find(field), std::string::npos) << s.error().message;
  };
  rejects(PlannerConfig{.shortcut_passes = -1}, "shortcut_passes");
  rejects(PlannerConfig{.shortcut_spacing_m = 0.0}, "shortcut_spacing_m");
  rejects(PlannerConfig{.motion_check_step_cells = 0.0}, "motion_check_step_cells");
  rejects(PlannerConfig{.motion_check_step_cells = 2.0}, "motion_check_step_cells");
  rejects(PlannerConfig{.max_length_excess = -0.01}, "max_length_excess");
  rejects(PlannerConfig{.max_length_excess = std::nan("")}, "max_length_excess");
  rejects(PlannerConfig{.blend_steps = -1}, "blend_steps");
  rejects(PlannerConfig{.corridor_iterations_per_m = 0.0}, "corridor_iterations_per_m");
}

}  // namespace
}  // namespace reasonnavi::executor
