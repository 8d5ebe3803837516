// The stop rule (VerificationConfig::stop_margin_m): the robot stops at the first pose whose
// estimated distance to the target's seen surface is within success distance minus the margin,
// and never stops beyond it.
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "grid_world.hpp"
#include "reasonnavi/executor/navigator.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::GridWorld;
using reasonnavi::testing::TwoRooms;
using reasonnavi::testing::WorldObject;

const WorldObject kBed{.category = "bed", .box = {{7.6, 4.0}, {9.0, 5.6}}, .height_m = 0.6};

struct StopRun {
  std::vector<StepResult> results;
  double true_distance_m = 0.0;  // The robot's final distance to the bed's footprint.
};

StopRun RunToStop(Pose2 start, const NavigatorConfig& config) {
  GridWorld world(TwoRooms(), {kBed}, start);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", config);
  EXPECT_TRUE(nav.has_value()) << (nav ? "" : ToString(nav.error()));
  StopRun run;
  if (!nav) return run;
  for (int i = 0; i < 500; ++i) {
    StepResult r = nav->Step(world.Observe());
    world.Apply(r.action);
    run.results.push_back(r);
    if (r.status != NavStatus::kRunning) break;
  }
  run.true_distance_m = world.DistanceTo("bed");
  return run;
}

// From seven starts and for two margins: the stop lies within the stop distance (so inside
// the success region under any estimate error up to the margin), and the step before it was
// still outside (no step walked inside the margin). The rule of a fixed 0.75 m stand-off plus
// 0.05 m tolerance fails the second check with the default margin: it walks on from 0.8-0.95 m.
TEST(NavigatorStop, StopsAtTheFirstPoseInsideTheMarginAndNeverBeyondIt) {
  std::vector<Pose2> starts;  // Across the left room, facing several ways.
  for (double x : {1.0, 2.5}) {
    for (double y : {1.0, 3.0, 5.0}) starts.push_back({.x = x, .y = y, .yaw = x + y});
  }
  starts.push_back({.x = 6.5, .y = 1.0, .yaw = 1.5});  // In the bedroom, below the bed.
  for (double margin : {0.05, 0.3}) {
    NavigatorConfig config;
    config.verification.stop_margin_m = margin;
    const double stop_m = config.verification.success_distance_m - margin;
    for (const Pose2& start : starts) {
      const StopRun run = RunToStop(start, config);
      ASSERT_FALSE(run.results.empty());
      const StepResult& last = run.results.back();
      const std::string where = "margin " + std::to_string(margin) + " from (" +
                                std::to_string(start.x) + ", " + std::to_string(start.y) + ")";
      ASSERT_EQ(last.status, NavStatus::kReached) << where << ": " << last.message;
      ASSERT_TRUE(last.debug.target_distance_m.has_value()) << where;
      EXPECT_LE(*last.debug.target_distance_m, stop_m) << where;
      // The estimate is the nearest seen surface point: the truth is no farther than it plus a
      // cell of back-projection error, well inside the margin.
      EXPECT_LE(run.true_distance_m, stop_m + 0.05) << where;
      ASSERT_GE(run.results.size(), 2u) << where;
      const std::optional<double> before =
          run.results[run.results.size() - 2].debug.target_distance_m;
      if (before) {
        EXPECT_GT(*before, stop_m) << where << ": walked on inside the stop distance";
      }
    }
  }
}

TEST(NavigatorStop, MarginOutsideTheSuccessRadiusIsRejected) {
  for (double margin : {-0.01, 1.0, 1.5}) {
    NavigatorConfig config;
    config.verification.stop_margin_m = margin;
    const Status s = Validate(config);
    ASSERT_FALSE(s.has_value()) << margin;
    EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(s.error().message.find("verification.stop_margin_m"), std::string::npos)
        << s.error().message;
  }
  NavigatorConfig ok;
  ok.verification.stop_margin_m = 0.0;
  EXPECT_TRUE(Validate(ok).has_value());
}

}  // namespace
}  // namespace reasonnavi::executor
