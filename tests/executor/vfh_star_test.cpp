#include "reasonnavi/executor/vfh_star.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "grid_world.hpp"
#include "map_fixture.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::BoxGrid;
using reasonnavi::testing::FillBox;
using reasonnavi::testing::MakeMapFixture;
using Fixture = reasonnavi::testing::MapFixture;

TEST(VfhStar, HeadsStraightForTheTargetInOpenSpace) {
  Fixture f = MakeMapFixture(BoxGrid(120, 120));
  VfhStar vfh;
  VfhDecision d = vfh.Select(f.map, f.cost, {.x = 2.0, .y = 3.0, .yaw = 0.0}, {5.0, 3.0}, 0.0);
  ASSERT_TRUE(d.found);
  EXPECT_EQ(d.heading_index, 0);
  EXPECT_GE(d.depth_reached, 1);
}

TEST(VfhStar, AvoidsAnObstacleOnTheDirectLine) {
  OccupancyGrid g = BoxGrid(120, 120);
  FillBox(g, {{3.6, 2.0}, {3.9, 4.0}}, CellState::kOccupied);  // a 2 m wide block ahead
  Fixture f = MakeMapFixture(g);
  VfhStar vfh;
  const Pose2 pose{.x = 3.0, .y = 3.0, .yaw = 0.0};
  VfhDecision d = vfh.Select(f.map, f.cost, pose, {5.5, 3.0}, 0.0);
  ASSERT_TRUE(d.found);
  EXPECT_NE(d.heading_index, 0);  // straight ahead is blocked
  const std::vector<std::uint8_t> b = vfh.BinaryHistogram(f.map, pose.position());
  EXPECT_EQ(b[0], 1);   // sector towards +x blocked
  EXPECT_EQ(b[36], 0);  // behind is free
  for (const Point2& p : d.branch) EXPECT_TRUE(f.cost.IsValidAt(p));
}

TEST(VfhStar, ReturnsNotFoundWhenBoxedIn) {
  OccupancyGrid g = BoxGrid(120, 120);
  FillBox(g, {{1.6, 2.6}, {2.4, 3.4}}, CellState::kOccupied);
  FillBox(g, {{1.75, 2.75}, {2.25, 3.25}}, CellState::kFree);  // a 0.5 m cell
  Fixture f = MakeMapFixture(g);
  VfhStar vfh;
  VfhDecision d = vfh.Select(f.map, f.cost, {.x = 2.0, .y = 3.0, .yaw = 0.0}, {5.0, 3.0}, 0.0);
  EXPECT_FALSE(d.found);
}

TEST(VfhStar, RejectsBadConfig) {
  VfhConfig c;
  c.headings = 7;
  EXPECT_FALSE(Validate(c).has_value());
  c = {};
  c.tau_high = 0.5;
  auto s = Validate(c);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("tau_high"), std::string::npos);
}

TEST(VfhStar, RejectsBadLookAheadFieldsNamingThem) {
  ASSERT_TRUE(Validate(VfhConfig{}).has_value());
  auto rejects = [](VfhConfig c, const char* field) {
    auto s = Validate(c);
    ASSERT_FALSE(s.has_value()) << field;
    EXPECT_NE(s.error().message.find(field), std::string::npos) << s.error().message;
  };
  rejects(VfhConfig{.candidate_target_weight = -1}, "candidate_target_weight");
  rejects(VfhConfig{.max_candidates = 0}, "max_candidates");
  rejects(VfhConfig{.merge_cell_min_m = 0.0}, "merge_cell_min_m");
  rejects(VfhConfig{.merge_cells = -1.0}, "merge_cells");
}

}  // namespace
}  // namespace reasonnavi::executor
