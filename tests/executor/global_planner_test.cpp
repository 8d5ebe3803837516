#include "reasonnavi/executor/global_planner.hpp"

#include <gtest/gtest.h>

#include "grid_world.hpp"

namespace reasonnavi::executor {
namespace {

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
}

}  // namespace
}  // namespace reasonnavi::executor
