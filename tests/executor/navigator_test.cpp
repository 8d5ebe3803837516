#include "reasonnavi/executor/navigator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "grid_world.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::FillBox;
using reasonnavi::testing::GridWorld;
using reasonnavi::testing::TwoRooms;
using reasonnavi::testing::WorldObject;

struct Episode {
  StepResult last;
  int steps = 0;
  double final_distance = 0.0;
  std::vector<Action> actions;
  std::vector<StepResult> results;
};

// Runs one episode; `corrupt` may alter each observation (fault injection).
Episode RunEpisode(GridWorld& world, Navigator& nav, const std::string& category,
                   const std::function<void(Observation&)>& corrupt = {}, int max_steps = 500) {
  Episode e;
  for (int i = 0; i < max_steps; ++i) {
    Observation obs = world.Observe();
    if (corrupt) corrupt(obs);
    StepResult r = nav.Step(obs);
    if (std::getenv("RN_TRACE") != nullptr) {
      std::printf("%3d (%.2f,%.2f,%4.0f) a=%d %s c=%d goal=(%.2f,%.2f) wp=(%.2f,%.2f) tgt=%s %s\n",
                  i, obs.pose.x, obs.pose.y, obs.pose.yaw * 180 / std::numbers::pi,
                  static_cast<int>(r.action), std::string(ToString(r.debug.phase)).c_str(),
                  r.debug.candidate_index, r.debug.goal.x, r.debug.goal.y, r.debug.waypoint.x,
                  r.debug.waypoint.y, r.debug.target ? "yes" : "no", r.debug.note.c_str());
    }
    e.actions.push_back(r.action);
    if (const char* dump = std::getenv("RN_DUMP"); dump != nullptr && std::atoi(dump) == i) {
      const OccupancyGrid g = nav.map().ToGrid();
      FILE* f = std::fopen("/tmp/rn_map.pgm", "wb");
      std::fprintf(f, "P5 %d %d 255\n", g.frame.cols, g.frame.rows);
      for (CellState c : g.cells)
        std::fputc(c == CellState::kFree ? 255 : c == CellState::kOccupied ? 0 : 128, f);
      std::fclose(f);
    }
    e.results.push_back(r);
    e.last = r;
    world.Apply(r.action);
    ++e.steps;
    if (r.status != NavStatus::kRunning) break;
  }
  e.final_distance = world.DistanceTo(category);
  return e;
}

const WorldObject kBed{.category = "bed", .box = {{7.6, 4.0}, {9.0, 5.6}}, .height_m = 0.6};
const Pose2 kStart{.x = 1.5, .y = 1.5, .yaw = 0.0};

TEST(Navigator, ReachesAndVerifiesTargetInOtherRoom) {
  GridWorld world(TwoRooms(), {kBed}, kStart);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
  ASSERT_TRUE(nav.has_value()) << ToString(nav.error());
  Episode e = RunEpisode(world, *nav, "bed");
  EXPECT_EQ(e.last.status, NavStatus::kReached) << e.last.message << " after " << e.steps;
  EXPECT_LE(e.final_distance, 1.0);
  EXPECT_LT(e.steps, 200);
  EXPECT_EQ(e.last.action, Action::kStop);
  // Terminal: further steps keep returning stop with the same status.
  StepResult again = nav->Step(world.Observe());
  EXPECT_EQ(again.status, NavStatus::kReached);
  EXPECT_EQ(again.action, Action::kStop);
}

TEST(Navigator, IsDeterministic) {
  std::vector<Action> first;
  for (int run = 0; run < 2; ++run) {
    GridWorld world(TwoRooms(), {kBed}, kStart);
    auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
    ASSERT_TRUE(nav.has_value());
    Episode e = RunEpisode(world, *nav, "bed");
    if (run == 0) {
      first = e.actions;
    } else {
      EXPECT_EQ(e.actions, first);
    }
  }
}

TEST(Navigator, AvoidsFurnitureMissingFromThePlan) {
  OccupancyGrid truth = TwoRooms();
  FillBox(truth, {{2.5, 0.1}, {3.0, 4.5}}, CellState::kOccupied);  // a long sideboard
  GridWorld world(truth, {kBed}, kStart);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
  ASSERT_TRUE(nav.has_value());
  Episode e = RunEpisode(world, *nav, "bed");
  EXPECT_EQ(e.last.status, NavStatus::kReached) << e.last.message;
  EXPECT_LE(e.final_distance, 1.0);
}

TEST(Navigator, GoalInsideAWallIsRelocatedToTheRobotsSide) {
  GridWorld world(TwoRooms(), {kBed}, kStart);
  // The waypoint lies in the top wall of the right room, above the bed.
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.3, 5.97}}}, "bed");
  ASSERT_TRUE(nav.has_value());
  Episode e = RunEpisode(world, *nav, "bed");
  EXPECT_EQ(e.last.status, NavStatus::kReached) << e.last.message;
  EXPECT_LE(e.final_distance, 1.0);
}

TEST(Navigator, ClosedDoorEndsWithGoalUnreachable) {
  // The plan shows the door open; in the world it is closed.
  GridWorld world(TwoRooms(/*door_closed=*/true), {kBed}, kStart);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
  ASSERT_TRUE(nav.has_value());
  Episode e = RunEpisode(world, *nav, "bed");
  EXPECT_EQ(e.last.status, NavStatus::kFailed);
  EXPECT_EQ(e.last.reason, FailureReason::kGoalUnreachable) << e.last.message;
  EXPECT_LT(e.steps, 300);  // gives up well before the step limit
}

TEST(Navigator, TargetSeenBeyondALowFenceIsNotAVerifiedStop) {
  // A 0.3 m fence across the bedroom, 1.2 m before the bed: the robot sees the bed over it but
  // can get no closer than 1.2 m. Stopping at the nearest reachable point would be a false
  // success; the executor must say the target is out of reach.
  const WorldObject fence{.category = "fence", .box = {{6.2, 0.1}, {6.6, 5.9}}, .height_m = 0.3};
  GridWorld world(TwoRooms(), {kBed, fence}, kStart);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {7.0, 4.0}}}, "bed");
  ASSERT_TRUE(nav.has_value());
  Episode e = RunEpisode(world, *nav, "bed");
  EXPECT_EQ(e.last.status, NavStatus::kFailed) << e.last.message;
  // Out of reach, or (after recovery cleared the fence from the map and the robot bumped into
  // it again) no progress: either way a clear failure.
  EXPECT_TRUE(e.last.reason == FailureReason::kGoalUnreachable ||
              e.last.reason == FailureReason::kNoProgress)
      << e.last.message;
  EXPECT_GT(e.final_distance, 1.0);
  EXPECT_LT(e.steps, 300);
}

TEST(Navigator, StartingAtADoorJambStillPassesTheDoor) {
  // Start in the doorway's line but off its centre, facing the wall: the straight segment to the
  // waypoint grazes the jamb, so the path-following step (not VFH*'s enlarged obstacles) must
  // lead through the 0.9 m door.
  GridWorld world(TwoRooms(), {kBed}, Pose2{.x = 4.3, .y = 2.8, .yaw = std::numbers::pi / 2});
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
  ASSERT_TRUE(nav.has_value());
  Episode e = RunEpisode(world, *nav, "bed");
  EXPECT_EQ(e.last.status, NavStatus::kReached) << e.last.message;
  EXPECT_LE(e.final_distance, 1.0);
  EXPECT_LT(e.steps, 80);
}

TEST(Navigator, NanAndZeroPixelsAreIgnored) {
  GridWorld world(TwoRooms(), {kBed}, kStart);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
  ASSERT_TRUE(nav.has_value());
  int n = 0;
  Episode e = RunEpisode(world, *nav, "bed", [&n](Observation& o) {
    for (std::size_t i = 0; i < o.depth.depth_m.size(); ++i) {
      if ((i + static_cast<std::size_t>(n)) % 7 == 0)
        o.depth.depth_m[i] = std::numeric_limits<float>::quiet_NaN();
      if ((i + static_cast<std::size_t>(n)) % 11 == 0) o.depth.depth_m[i] = 0.0f;
    }
    if (n % 10 == 3)
      std::fill(o.depth.depth_m.begin(), o.depth.depth_m.end(),
                std::numeric_limits<float>::quiet_NaN());
    ++n;
  });
  EXPECT_EQ(e.last.status, NavStatus::kReached) << e.last.message;
  EXPECT_LE(e.final_distance, 1.0);
}

TEST(Navigator, DroppedFramesAreToleratedThenSensorFailureIsReported) {
  {
    GridWorld world(TwoRooms(), {kBed}, kStart);
    auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
    ASSERT_TRUE(nav.has_value());
    int n = 0;
    Episode e = RunEpisode(world, *nav, "bed", [&n](Observation& o) {
      if (n++ % 5 == 2) o.depth = DepthImage{};  // a dropped frame every 5 steps
    });
    EXPECT_EQ(e.last.status, NavStatus::kReached) << e.last.message;
  }
  {
    GridWorld world(TwoRooms(), {kBed}, kStart);
    auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
    ASSERT_TRUE(nav.has_value());
    int n = 0;
    Episode e = RunEpisode(world, *nav, "bed", [&n](Observation& o) {
      if (n++ >= 10) o.depth = DepthImage{};  // the camera dies
    });
    EXPECT_EQ(e.last.status, NavStatus::kFailed);
    EXPECT_EQ(e.last.reason, FailureReason::kSensorFailure) << e.last.message;
    EXPECT_LT(e.steps, 30);
  }
}

TEST(Navigator, PoseJumpIsRecoveredFrom) {
  GridWorld world(TwoRooms(), {kBed}, kStart);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
  ASSERT_TRUE(nav.has_value());
  int n = 0;
  bool jumped = false;
  Episode e = RunEpisode(world, *nav, "bed", [&](Observation& o) {
    if (n++ == 15) {
      world.set_pose({.x = 2.0, .y = 4.5, .yaw = 1.0});  // kidnapped robot
      o = world.Observe();
    }
  });
  for (const StepResult& r : e.results) jumped |= r.debug.pose_jump;
  EXPECT_TRUE(jumped);
  EXPECT_EQ(e.last.status, NavStatus::kReached) << e.last.message;
  EXPECT_LE(e.final_distance, 1.0);
}

TEST(Navigator, PoseOutsideTheMapFailsClearly) {
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
  ASSERT_TRUE(nav.has_value());
  GridWorld world(TwoRooms(), {kBed}, kStart);
  Observation o = world.Observe();
  o.pose = {.x = 100.0, .y = 0.0};
  StepResult r = nav->Step(o);
  EXPECT_EQ(r.status, NavStatus::kFailed);
  EXPECT_EQ(r.reason, FailureReason::kLocalizationLost);
  o.pose = {.x = std::numeric_limits<double>::quiet_NaN()};
  EXPECT_EQ(nav->Step(o).reason, FailureReason::kLocalizationLost);
}

TEST(Navigator, ScansThenTriesTheNextCandidateOutsidePaperMode) {
  // First candidate: an empty corner of the left room; second: the bed room.
  const std::vector<GoalCandidate> cands{{.position = {1.5, 4.8}}, {.position = {8.0, 3.5}}};
  {
    GridWorld world(TwoRooms(), {kBed}, kStart);
    auto nav = Navigator::Create(TwoRooms(), cands, "bed");
    ASSERT_TRUE(nav.has_value());
    Episode e = RunEpisode(world, *nav, "bed");
    EXPECT_EQ(e.last.status, NavStatus::kReached) << e.last.message;
    EXPECT_EQ(e.last.debug.candidate_index, 1);
    EXPECT_LE(e.final_distance, 1.0);
  }
  {
    NavigatorConfig paper;
    paper.paper_mode = true;
    GridWorld world(TwoRooms(), {kBed}, kStart);
    auto nav = Navigator::Create(TwoRooms(), cands, "bed", paper);
    ASSERT_TRUE(nav.has_value());
    Episode e = RunEpisode(world, *nav, "bed");
    EXPECT_EQ(e.last.status, NavStatus::kFailed);
    EXPECT_EQ(e.last.reason, FailureReason::kTargetNotFound) << e.last.message;
    bool scanned = false;
    for (const StepResult& r : e.results) scanned |= r.debug.phase == NavPhase::kVerifyScan;
    EXPECT_TRUE(scanned);
  }
}

TEST(Navigator, ContinuousControlEmitsVelocity) {
  NavigatorConfig cfg;
  cfg.continuous_control = true;
  GridWorld world(TwoRooms(), {kBed}, kStart);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", cfg);
  ASSERT_TRUE(nav.has_value());
  StepResult r = nav->Step(world.Observe());
  ASSERT_TRUE(r.velocity.has_value());
  if (r.action == Action::kMoveForward) {
    EXPECT_GT(r.velocity->linear_mps, 0.0);
  }
  if (r.action == Action::kTurnLeft) {
    EXPECT_GT(r.velocity->angular_radps, 0.0);
  }
}

TEST(Navigator, CreateRejectsBadInput) {
  EXPECT_FALSE(Navigator::Create(TwoRooms(), {}, "bed").has_value());
  EXPECT_FALSE(Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "").has_value());
  EXPECT_FALSE(Navigator::Create(OccupancyGrid{}, {{.position = {8.0, 3.5}}}, "bed").has_value());
  NavigatorConfig cfg;
  cfg.recovery.max_rounds = 0;
  auto r = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", cfg);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("recovery.max_rounds"), std::string::npos);
}

TEST(NavigatorAgent, ImplementsTheAgentInterface) {
  NavigatorAgent agent(
      TwoRooms(), [](const GoalSpec& g, const Observation&) -> Result<std::vector<GoalCandidate>> {
        if (g.category != "bed")
          return MakeError(ErrorCode::kNotFound, "no waypoint for ", g.category);
        return std::vector<GoalCandidate>{{.position = {8.0, 3.5}}};
      });
  GridWorld world(TwoRooms(), {kBed}, kStart);
  EXPECT_FALSE(agent.Reset(GoalSpec{.category = "sofa"}, world.Observe()).has_value());
  EXPECT_EQ(agent.Act(world.Observe()), Action::kStop);
  ASSERT_TRUE(agent.Reset(GoalSpec{.category = "bed"}, world.Observe()).has_value());
  EXPECT_EQ(agent.name(), "reasonnavi");
  for (int i = 0; i < 500 && !world.stopped(); ++i) world.Apply(agent.Act(world.Observe()));
  EXPECT_TRUE(world.stopped());
  EXPECT_EQ(agent.last_result().status, NavStatus::kReached);
  EXPECT_LE(world.DistanceTo("bed"), 1.0);
}

}  // namespace
}  // namespace reasonnavi::executor

namespace reasonnavi::executor {
namespace {

// The reference benchmark house: lower-left room to the bed in the upper-right room.
TEST(NavigatorIntegration, CrossesTheHouseToTheBed) {
  for (int width : {160, 640}) {
    GridWorld world(reasonnavi::testing::HouseGrid(), reasonnavi::testing::HouseFurniture(),
                    {.x = 1.5, .y = 1.5, .yaw = 0.0},
                    reasonnavi::testing::HabitatIntrinsics(width, width * 3 / 4));
    auto nav =
        Navigator::Create(reasonnavi::testing::HouseGrid(), {{.position = {17.5, 11.0}}}, "bed");
    ASSERT_TRUE(nav.has_value());
    Episode e = RunEpisode(world, *nav, "bed");
    EXPECT_EQ(e.last.status, NavStatus::kReached) << width << ": " << e.last.message;
    EXPECT_LE(e.final_distance, 1.0) << width;
  }
}

}  // namespace
}  // namespace reasonnavi::executor

namespace reasonnavi::executor {
namespace {

// A bed in plain view between the start and a waypoint 3 m away: detected on the way (outside
// the first threshold), it is approached at once; without en-route detection the robot first
// drives towards the waypoint.
TEST(Navigator, DetectsATargetOnTheWay) {
  const WorldObject bed{.category = "bed", .box = {{2.9, 0.9}, {3.5, 2.1}}, .height_m = 0.6};
  auto run = [&](bool en_route) {
    GridWorld world(TwoRooms(), {bed}, kStart);
    NavigatorConfig config;
    config.verification.detect_en_route = en_route;
    auto nav = Navigator::Create(TwoRooms(), {{.position = {4.5, 1.5}}}, "bed", config);
    EXPECT_TRUE(nav.has_value());
    return RunEpisode(world, *nav, "bed");
  };
  const Episode early = run(true);
  const Episode late = run(false);
  EXPECT_EQ(early.last.status, NavStatus::kReached) << early.last.message;
  EXPECT_EQ(late.last.status, NavStatus::kReached) << late.last.message;
  EXPECT_LE(early.final_distance, 1.0);
  EXPECT_LT(early.steps, late.steps);
  ASSERT_FALSE(early.results.empty());
  EXPECT_NE(early.results[2].debug.phase, NavPhase::kNavigate);  // Approaching by step 2.
}

}  // namespace
}  // namespace reasonnavi::executor

namespace reasonnavi::executor {
namespace {

// The waypoint lies inside a large table (furniture, not in the plan) that leaves no reachable
// cell within 2 m of it (the relocation radius; the sides are 2.3 m away): the robot looks from one
// side of the table, then from another, before it gives up on the candidate. Without side retries
// it ends unreachable.
TEST(Navigator, AnUnreachableWaypointIsTriedFromOtherSides) {
  OccupancyGrid truth = TwoRooms();
  FillBox(truth, {{5.9, 0.9}, {10.0, 5.1}}, CellState::kOccupied);
  const Point2 waypoint{8.0, 3.0};
  auto run = [&](int retries) {
    GridWorld world(truth, {}, kStart);
    NavigatorConfig config;
    config.verification.side_retry.max_retries = retries;
    auto nav = Navigator::Create(TwoRooms(), {{.position = waypoint}}, "bed", config);
    EXPECT_TRUE(nav.has_value());
    return RunEpisode(world, *nav, "bed");
  };
  const Episode sides = run(2);
  EXPECT_EQ(sides.last.status, NavStatus::kFailed);
  EXPECT_EQ(sides.last.reason, FailureReason::kTargetNotFound) << sides.last.message;
  std::vector<Point2> scanned_at;  // The goal of each 360-degree scan.
  for (std::size_t i = 1; i < sides.results.size(); ++i) {
    const StepDebug& d = sides.results[i].debug;
    if (d.phase == NavPhase::kVerifyScan && sides.results[i - 1].debug.phase != d.phase) {
      scanned_at.push_back(d.goal);
    }
  }
  ASSERT_EQ(scanned_at.size(), 2u);
  EXPECT_GT(Distance(scanned_at[0], scanned_at[1]), 1.0);
  for (const Point2& q : scanned_at) EXPECT_LE(Distance(q, waypoint), 2.5);
  const Episode none = run(0);
  EXPECT_EQ(none.last.status, NavStatus::kFailed);
  EXPECT_EQ(none.last.reason, FailureReason::kGoalUnreachable) << none.last.message;
}

}  // namespace
}  // namespace reasonnavi::executor
