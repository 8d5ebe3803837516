#include "reasonnavi/executor/path_smoothing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "grid_world.hpp"
#include "reasonnavi/executor/global_planner.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::TwoRooms;

constexpr double kTurn = std::numbers::pi / 6.0;
constexpr double kStep = 0.25;

double Deg(double d) { return d * std::numbers::pi / 180.0; }

Point2 At(double bearing_rad, double distance_m) {
  return {distance_m * std::cos(bearing_rad), distance_m * std::sin(bearing_rad)};
}

TEST(PathSmoothing, LineOfSightTargetStopsAtTheWallAndSeesThroughTheDoor) {
  auto cost = CostMap::Compute(TwoRooms());
  ASSERT_TRUE(cost.has_value());
  auto plan = GlobalPlanner().Plan(*cost, {1.0, 1.0}, {9.0, 1.0});
  ASSERT_TRUE(plan && plan->status == PlanStatus::kSolved);
  const std::vector<Point2>& path = plan->path;
  const SmoothingConfig config{.max_lookahead_m = 20.0};
  const std::size_t from_start = LineOfSightTarget(*cost, path, 0, path.front(), config);
  EXPECT_GT(from_start, 0u);
  EXPECT_LT(path[from_start].x, 6.0);  // Not far past the door: the wall hides the rest.
  EXPECT_LT(from_start + 1, path.size());
  EXPECT_GT(path[from_start].x, 3.0);  // But up to near the door.
  EXPECT_TRUE(cost->SegmentValid(path.front(), path[from_start]));
  // In the doorway the whole rest of the path is in sight.
  std::size_t door = 0;
  while (door < path.size() && path[door].x < 5.0) ++door;
  ASSERT_LT(door, path.size());
  EXPECT_EQ(LineOfSightTarget(*cost, path, door, path[door], config), path.size() - 1);
  // A short lookahead bounds the arc.
  const SmoothingConfig short_config{.max_lookahead_m = 1.0};
  const std::size_t near = LineOfSightTarget(*cost, path, door, path[door], short_config);
  double arc = 0.0;
  for (std::size_t i = door + 1; i <= near; ++i) arc += Distance(path[i - 1], path[i]);
  EXPECT_LE(arc, 1.0);
  EXPECT_GT(arc, 0.8);
}

TEST(PathSmoothing, ActionTowardsKeepsTheConeAndTurnsOnlyWhenNeeded) {
  const Pose2 pose{.x = 0.0, .y = 0.0, .yaw = 0.0};
  auto always = [](double) { return true; };
  auto never = [](double) { return false; };
  EXPECT_EQ(ActionTowards(pose, At(Deg(10), 5.0), kTurn, kStep, always), Action::kMoveForward);
  EXPECT_EQ(ActionTowards(pose, At(Deg(25), 5.0), kTurn, kStep, always), Action::kMoveForward);
  EXPECT_EQ(ActionTowards(pose, At(Deg(45), 5.0), kTurn, kStep, always), Action::kTurnLeft);
  EXPECT_EQ(ActionTowards(pose, At(Deg(-40), 5.0), kTurn, kStep, always), Action::kTurnRight);
  // 25 degrees but close: the step would leave the cone (the bearing becomes ~41 degrees).
  EXPECT_EQ(ActionTowards(pose, At(Deg(25), 0.6), kTurn, kStep, always), Action::kTurnLeft);
  // 14 degrees and close: no heading keeps the cone, the nearest one (this) moves.
  EXPECT_EQ(ActionTowards(pose, At(Deg(14), 0.4), kTurn, kStep, always), Action::kMoveForward);
  // Blocked ahead: turn towards the target's side.
  EXPECT_EQ(ActionTowards(pose, At(Deg(-10), 5.0), kTurn, kStep, never), Action::kTurnRight);
}

// Drives the action set to a point and returns the distance driven.
double Drive(Point2 target, int* turns) {
  Pose2 pose{.x = 0.0, .y = 0.0, .yaw = 0.0};
  double driven = 0.0;
  for (int step = 0; step < 500 && Distance(pose.position(), target) > kStep; ++step) {
    const Action a = ActionTowards(pose, target, kTurn, kStep, [](double) { return true; });
    if (a == Action::kMoveForward) {
      pose.x += kStep * std::cos(pose.yaw);
      pose.y += kStep * std::sin(pose.yaw);
      driven += kStep;
    } else {
      pose.yaw = NormalizeAngle(pose.yaw + (a == Action::kTurnLeft ? kTurn : -kTurn));
      ++*turns;
    }
  }
  return driven;
}

TEST(PathSmoothing, DrivenLengthIsTheShortestStaircase) {
  // At 15 degrees (the worst bearing for 30-degree headings) the shortest path with two headings
  // is L / cos(15 deg) = 1.035 L; the greedy half-turn rule zigzags no shorter and turns more.
  for (double bearing : {0.0, 7.0, 15.0, 22.0, 40.0, 75.0}) {
    const Point2 target = At(Deg(bearing), 6.0);
    int turns = 0;
    const double driven = Drive(target, &turns);
    const double offset = std::fmod(bearing, 30.0);
    const double best = 6.0 / std::cos(Deg(std::min(offset, 30.0 - offset)));
    EXPECT_LE(driven, best + kStep + 1e-9) << "bearing " << bearing;
    EXPECT_LE(turns, 8) << "bearing " << bearing;
  }
}

TEST(PathSmoothing, ValidateNamesTheField) {
  SmoothingConfig c;
  EXPECT_TRUE(Validate(c).has_value());
  c.clearance_m = -0.1;
  auto s = Validate(c);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("clearance_m"), std::string::npos);
  c = SmoothingConfig{.stride_points = 0};
  EXPECT_FALSE(Validate(c).has_value());
}

}  // namespace
}  // namespace reasonnavi::executor
