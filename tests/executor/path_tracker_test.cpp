// The regulated pure pursuit tracker in closed loop with an exact unicycle: a straight line, a
// curve, rotate-to-heading, an obstacle stop through the VFH* safety layer, and the speed, rate
// and acceleration limits frame to frame.
#include "reasonnavi/executor/path_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "grid_world.hpp"
#include "map_fixture.hpp"
#include "reasonnavi/core/unicycle.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::BoxGrid;
using reasonnavi::testing::FillBox;
using reasonnavi::testing::MakeMapFixture;
using Fixture = reasonnavi::testing::MapFixture;

double DistanceToPath(Point2 p, const std::vector<Point2>& path) {
  double best = std::numeric_limits<double>::infinity();
  for (const Point2& q : path) best = std::min(best, Distance(p, q));
  return best;
}

std::vector<Point2> Line(Point2 a, Point2 b, double step = 0.05) {
  const int n = static_cast<int>(std::ceil(Distance(a, b) / step));
  std::vector<Point2> out;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
  }
  return out;
}

struct Trace {
  std::vector<Pose2> poses;
  std::vector<TrackCommand> commands;
};

// Tracks `path` for `periods`, stopping within `done_m` of its end; checks every limit frame to
// frame on the way.
Trace Drive(PathTracker& tracker, const Fixture& f, Pose2 pose, const std::vector<Point2>& path,
            int periods, double done_m = 0.1) {
  const PathTrackerConfig& c = tracker.config();
  Trace run{.poses = {pose}, .commands = {}};
  VelocityCommand prev;
  for (int i = 0; i < periods && Distance(pose.position(), path.back()) > done_m; ++i) {
    const TrackCommand cmd = tracker.Track(pose, path, f.map, f.cost);
    const VelocityCommand& v = cmd.velocity;
    EXPECT_GE(v.linear_mps, 0.0);
    EXPECT_LE(v.linear_mps, c.max_linear_mps + 1e-12);
    EXPECT_LE(std::abs(v.angular_radps), c.max_angular_radps + 1e-12);
    EXPECT_LE(std::abs(v.linear_mps - prev.linear_mps),
              c.max_linear_accel_mps2 * c.control_period_s + 1e-12)
        << "period " << i;
    EXPECT_LE(std::abs(v.angular_radps - prev.angular_radps),
              c.max_angular_accel_radps2 * c.control_period_s + 1e-12)
        << "period " << i;
    prev = v;
    pose = IntegrateArc(pose, v.linear_mps, v.angular_radps, c.control_period_s);
    run.poses.push_back(pose);
    run.commands.push_back(cmd);
  }
  return run;
}

TEST(PathTracker, FollowsAStraightLineAndSlowsAtItsEnd) {
  const Fixture f = MakeMapFixture(BoxGrid(120, 160));
  PathTracker tracker({}, {});
  const std::vector<Point2> path = Line({1.0, 3.0}, {6.0, 3.0});
  const Trace run = Drive(tracker, f, {1.0, 3.0, 0.0}, path, 40);
  EXPECT_LT(Distance(run.poses.back().position(), path.back()), 0.1);
  for (const Pose2& p : run.poses) EXPECT_LT(std::abs(p.y - 3.0), 1e-9);
  // Accelerates to the speed limit, then approaches slowly.
  double top = 0.0;
  for (const TrackCommand& c : run.commands) top = std::max(top, c.velocity.linear_mps);
  EXPECT_NEAR(top, tracker.config().max_linear_mps, 1e-12);
  EXPECT_LT(run.commands.back().velocity.linear_mps, 0.3);
  // 5 m at 0.5 m/s (0.25 m a period) plus the ramps: about 20 periods.
  EXPECT_LE(run.commands.size(), 26u);
}

TEST(PathTracker, TracksACurveWithinAFewCentimetres) {
  const Fixture f = MakeMapFixture(BoxGrid(160, 160));
  std::vector<Point2> path;  // A half circle of radius 1.5 m around (4, 4), from (4, 2.5).
  for (int i = 0; i <= 90; ++i) {
    const double a = -std::numbers::pi / 2 + std::numbers::pi * i / 90.0;
    path.push_back({4.0 + 1.5 * std::cos(a), 4.0 + 1.5 * std::sin(a)});
  }
  PathTracker tracker({}, {});
  const Trace run = Drive(tracker, f, {4.0, 2.5, 0.0}, path, 80);
  EXPECT_LT(Distance(run.poses.back().position(), path.back()), 0.1);
  for (const Pose2& p : run.poses) EXPECT_LT(DistanceToPath(p.position(), path), 0.12);
  for (const TrackCommand& c : run.commands) EXPECT_EQ(c.mode, TrackMode::kPursuit);
}

TEST(PathTracker, RotatesToHeadingBeforeDriving) {
  const Fixture f = MakeMapFixture(BoxGrid(120, 160));
  PathTracker tracker({}, {});
  const std::vector<Point2> path = Line({3.0, 3.0}, {3.0, 5.0});  // Straight to the left.
  const TrackCommand first = tracker.Track({3.0, 3.0, 0.0}, path, f.map, f.cost);
  EXPECT_EQ(first.mode, TrackMode::kRotate);
  EXPECT_EQ(first.velocity.linear_mps, 0.0);
  EXPECT_GT(first.velocity.angular_radps, 0.0);
  const Trace run = Drive(tracker, f, {3.0, 3.0, 0.0}, path, 30);
  EXPECT_LT(Distance(run.poses.back().position(), path.back()), 0.1);
}

TEST(PathTracker, StopsBeforeAnObstacleWhenVfhFindsNoWay) {
  // A wall across a 1 m corridor, 1.5 m ahead; the (stale) path runs through it.
  OccupancyGrid g = BoxGrid(120, 160);
  FillBox(g, {{0.0, 0.0}, {8.0, 2.5}}, CellState::kOccupied);
  FillBox(g, {{0.0, 3.5}, {8.0, 6.0}}, CellState::kOccupied);
  FillBox(g, {{3.5, 2.5}, {3.7, 3.5}}, CellState::kOccupied);
  const Fixture f = MakeMapFixture(g);
  PathTracker tracker({}, {});
  const std::vector<Point2> path = Line({1.5, 3.0}, {6.0, 3.0});
  const Trace run = Drive(tracker, f, {1.5, 3.0, 0.0}, path, 30);
  for (const Pose2& p : run.poses) EXPECT_TRUE(f.cost.IsValidAt(p.position())) << p.x;
  EXPECT_LT(run.poses.back().x, 3.5 - 0.18);
  EXPECT_EQ(run.commands.back().velocity.linear_mps, 0.0);
  bool blocked = false;
  for (const TrackCommand& c : run.commands) blocked |= c.mode == TrackMode::kBlocked;
  EXPECT_TRUE(blocked);
}

TEST(PathTracker, KeepsClearOfABlockOnAStalePathThroughVfh) {
  // A block on the (stale) straight path in open space: the safety layer steers off the line
  // and never into the block (getting past it for good is the navigator's replanning).
  OccupancyGrid g = BoxGrid(120, 160);
  FillBox(g, {{3.0, 2.7}, {3.3, 3.3}}, CellState::kOccupied);
  const Fixture f = MakeMapFixture(g);
  PathTracker tracker({}, {});
  const std::vector<Point2> path = Line({1.5, 3.0}, {6.0, 3.0});
  const Trace run = Drive(tracker, f, {1.5, 3.0, 0.0}, path, 60, 0.15);
  double off_line = 0.0;
  for (const Pose2& p : run.poses) {
    EXPECT_TRUE(f.cost.IsValidAt(p.position())) << p.x << ", " << p.y;
    off_line = std::max(off_line, std::abs(p.y - 3.0));
  }
  bool vfh = false;
  for (const TrackCommand& c : run.commands) vfh |= c.mode == TrackMode::kVfh;
  EXPECT_TRUE(vfh);
  EXPECT_GT(off_line, 0.2);
}

TEST(PathTracker, TurnAndStraightFitOnePeriodWithinTheLimits) {
  const Fixture f = MakeMapFixture(BoxGrid(120, 160));
  PathTracker tracker({}, {});
  const double turn = std::numbers::pi / 6;
  TrackCommand t = tracker.Turn(turn);
  EXPECT_EQ(t.mode, TrackMode::kTurn);
  EXPECT_NEAR(t.velocity.angular_radps * tracker.config().control_period_s, turn, 1e-12);
  // Reversing the turn is limited by the angular acceleration.
  t = tracker.Turn(-turn);
  EXPECT_NEAR(t.velocity.angular_radps,
              turn / 0.5 - tracker.config().max_angular_accel_radps2 * 0.5, 1e-12);
  const TrackCommand s = tracker.Straight(0.25, {2.0, 3.0, 0.0}, f.cost);
  EXPECT_NEAR(s.velocity.linear_mps, 0.5, 1e-12);
  // Facing the outer wall from 0.3 m: braking, not driving.
  const TrackCommand blocked = tracker.Straight(0.25, {0.4, 3.0, std::numbers::pi}, f.cost);
  EXPECT_EQ(blocked.velocity.linear_mps, 0.0);
  EXPECT_EQ(tracker.Stop().velocity, VelocityCommand{});
}

TEST(PathTracker, ValidateNamesTheField) {
  PathTrackerConfig c;
  c.max_linear_accel_mps2 = 0.0;
  auto s = Validate(c);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("tracker.max_linear_accel_mps2"), std::string::npos);
  c = {};
  c.max_lookahead_m = 0.1;
  s = Validate(c);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("tracker.max_lookahead_m"), std::string::npos);
  c = {};
  c.regulated_min_speed_mps = 2.0;
  EXPECT_FALSE(Validate(c).has_value());
  EXPECT_TRUE(Validate(PathTrackerConfig{}).has_value());
}

}  // namespace
}  // namespace reasonnavi::executor
