// Kinematics, collisions, the depth camera against analytic geometry, the instance buffer and the
// detector model.
#include "reasonnavi/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim_fixtures.hpp"

namespace reasonnavi::sim {
namespace {

using testing::Box;
using testing::MakeWorld;
using testing::RoomScene;

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Simulator, ForwardMovesQuarterMetreAndTurnsAreThirtyDegrees) {
  const World world = MakeWorld(RoomScene(10, 6));
  Simulator sim(world, 1);
  sim.Reset({2.0, 3.0, 0.0});
  StepOutcome out = sim.Step(Action::kMoveForward);
  EXPECT_FALSE(out.collided);
  EXPECT_NEAR(sim.pose().x, 2.25, 1e-12);
  EXPECT_NEAR(sim.pose().y, 3.0, 1e-12);
  sim.Step(Action::kTurnLeft);
  EXPECT_NEAR(sim.pose().yaw, 30 * kDeg, 1e-12);
  sim.Step(Action::kTurnRight);
  sim.Step(Action::kTurnRight);
  EXPECT_NEAR(sim.pose().yaw, -30 * kDeg, 1e-12);
  sim.Step(Action::kMoveForward);
  EXPECT_NEAR(sim.pose().x, 2.25 + 0.25 * std::cos(30 * kDeg), 1e-12);
  EXPECT_NEAR(sim.pose().y, 3.0 - 0.25 * std::sin(30 * kDeg), 1e-12);
  EXPECT_NEAR(sim.path_length_m(), 0.5, 1e-12);
  EXPECT_EQ(sim.steps(), 5);
  sim.Step(Action::kStop);
  EXPECT_TRUE(sim.done());
  EXPECT_TRUE(sim.stop_called());
  EXPECT_TRUE(sim.Step(Action::kMoveForward).done);
  EXPECT_EQ(sim.steps(), 6);
}

TEST(Simulator, BlockedForwardDoesNotMoveOrSlide) {
  // Wall face at x = 5.0; radius 0.18: a centre at 4.95 would be 0.05 m from it.
  const World world = MakeWorld(RoomScene(10, 6, 5.0));
  Simulator sim(world, 1);
  sim.Reset({4.7, 3.0, 0.0});
  StepOutcome out = sim.Step(Action::kMoveForward);
  EXPECT_TRUE(out.collided);
  EXPECT_EQ(sim.pose(), (Pose2{4.7, 3.0, 0.0}));
  EXPECT_EQ(sim.collisions(), 1);
  EXPECT_EQ(sim.path_length_m(), 0.0);
  // At 30 degrees to the wall the step is blocked too and the agent does not slide along it.
  sim.Step(Action::kTurnLeft);
  out = sim.Step(Action::kMoveForward);
  EXPECT_TRUE(out.collided);
  EXPECT_NEAR(sim.pose().x, 4.7, 1e-12);
  EXPECT_NEAR(sim.pose().y, 3.0, 1e-12);
  EXPECT_EQ(sim.collisions(), 2);
  EXPECT_TRUE(sim.Observe().last_action_collided);
}

TEST(Simulator, ObjectFootprintsBlockTheAgent) {
  const World world =
      MakeWorld(RoomScene(10, 6, -1, {Box("box_1", "chair", 3.0, 2.5, 3.5, 3.5, 0.5)}));
  Simulator sim(world, 1);
  sim.Reset({2.6, 3.0, 0.0});  // 0.4 m from the box: the next step would leave 0.15 m.
  EXPECT_TRUE(sim.Step(Action::kMoveForward).collided);
  EXPECT_FALSE(world.IsNavigable({2.9, 3.0}));
  EXPECT_TRUE(world.IsNavigable({2.6, 3.0}));
}

TEST(Simulator, EpisodeEndsAtTheStepBudget) {
  SimConfig config;
  config.agent.max_steps = 5;
  const World world = MakeWorld(RoomScene(10, 6), config);
  Simulator sim(world, 1);
  sim.Reset({2.0, 3.0, 0.0});
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(sim.Step(Action::kTurnLeft).done);
  EXPECT_TRUE(sim.Step(Action::kTurnLeft).done);
  EXPECT_FALSE(sim.stop_called());
}

TEST(DepthCamera, WallPerpendicularToTheAxisHasConstantZ) {
  const World world = MakeWorld(RoomScene(10, 6, 5.0));
  const RenderedFrame f = world.Render({2.0, 3.0, 0.0});
  ASSERT_EQ(f.depth.width, 640);
  ASSERT_EQ(f.depth.height, 480);
  int wall_pixels = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * 640 + static_cast<std::size_t>(u);
      if (f.instance.data[i] != kInstanceWall) continue;
      ++wall_pixels;
      ASSERT_NEAR(f.depth.depth_m[i], 3.0, 1e-4) << u << "," << v;
    }
  }
  EXPECT_GT(wall_pixels, 640 * 200);
  // Centre columns, the row at the horizon: exactly the wall distance.
  EXPECT_NEAR(f.depth.depth_m[240 * 640 + 319], 3.0, 1e-5);
  EXPECT_NEAR(f.depth.depth_m[240 * 640 + 320], 3.0, 1e-5);
}

TEST(DepthCamera, FloorPixelsFollowTheCameraHeight) {
  const World world = MakeWorld(RoomScene(10, 6, 5.0));
  const CameraIntrinsics k = MakeIntrinsics(CameraConfig{});
  EXPECT_NEAR(k.fx, 320.0 / std::tan(39.5 * kDeg), 1e-9);
  const RenderedFrame f = world.Render({2.0, 3.0, 0.0});
  // Row 300 looks past the floor's 3 m (the wall is hit first); lower rows see the floor.
  EXPECT_EQ(f.instance.data[300 * 640 + 320], kInstanceWall);
  for (int v : {360, 420, 479}) {
    const std::size_t i = static_cast<std::size_t>(v) * 640 + 320;
    EXPECT_EQ(f.instance.data[i], kInstanceFloor) << v;
    const double expected = 0.88 * k.fy / (v + 0.5 - k.cy);
    EXPECT_NEAR(f.depth.depth_m[i], std::clamp(expected, 0.5, 5.0), 1e-4) << v;
  }
}

TEST(DepthCamera, ClipsToMinAndMaxDepthLikeHabitat) {
  const World world = MakeWorld(RoomScene(10, 6, 5.0));
  // 0.3 m from the wall: everything nearer than 0.5 reads 0.5.
  const RenderedFrame near = world.Render({4.7, 3.0, 0.0});
  EXPECT_FLOAT_EQ(near.depth.depth_m[240 * 640 + 320], 0.5f);
  EXPECT_NEAR(near.range_m[240 * 640 + 320], 0.3, 1e-5);
  // Looking into the long part of a room without the inner wall: 7.8 m clips to 5.0.
  const World open = MakeWorld(RoomScene(10, 6));
  const RenderedFrame far = open.Render({2.0, 3.0, 0.0});
  EXPECT_FLOAT_EQ(far.depth.depth_m[240 * 640 + 320], 5.0f);
  for (float d : far.depth.depth_m) {
    ASSERT_GE(d, 0.5f);
    ASSERT_LE(d, 5.0f);
  }
}

TEST(DepthCamera, ObjectsHaveTheirOwnHeightAndFillTheInstanceBuffer) {
  const World world =
      MakeWorld(RoomScene(10, 6, 5.0, {Box("box_1", "chair", 3.5, 2.75, 4.0, 3.25, 0.5)}));
  const RenderedFrame f = world.Render({2.0, 3.0, 0.0});
  const CameraIntrinsics k = MakeIntrinsics(CameraConfig{});
  auto at = [&](int u, int v) {
    return static_cast<std::size_t>(v) * 640 + static_cast<std::size_t>(u);
  };
  // Side face at 1.5 m.
  EXPECT_EQ(f.instance.data[at(320, 400)], 0);
  EXPECT_NEAR(f.depth.depth_m[at(320, 400)], 1.5, 1e-4);
  // Top face (0.5 m high) seen from 0.88 m: z = 0.38 / (v + 0.5 - cy) * fy.
  const double yc = (325 + 0.5 - k.cy) / k.fy;
  const double cos_a = 1.0 / std::sqrt(1.0 + std::pow(0.5 / k.fx, 2));
  EXPECT_EQ(f.instance.data[at(320, 325)], 0);
  EXPECT_NEAR(f.depth.depth_m[at(320, 325)], 0.38 / yc, 2e-3);
  (void)cos_a;
  // Above the object the wall is visible behind it.
  EXPECT_EQ(f.instance.data[at(320, 250)], kInstanceWall);
  EXPECT_NEAR(f.depth.depth_m[at(320, 250)], 3.0, 1e-4);
  // Nearer floor below it.
  EXPECT_EQ(f.instance.data[at(320, 479)], kInstanceFloor);
}

TEST(DepthCamera, ResolutionIsConfigurable) {
  SimConfig config;
  config.camera.width = 160;
  config.camera.height = 120;
  const World world = MakeWorld(RoomScene(10, 6, 5.0), config);
  const RenderedFrame f = world.Render({2.0, 3.0, 0.0});
  EXPECT_EQ(f.depth.depth_m.size(), 160u * 120u);
  EXPECT_NEAR(f.depth.depth_m[60 * 160 + 80], 3.0, 1e-4);
  Simulator sim(world, 1);
  sim.Reset({2.0, 3.0, 0.0});
  const Observation obs = sim.Observe();
  EXPECT_EQ(obs.intrinsics.width, 160);
  EXPECT_EQ(obs.depth.height, 120);
}

TEST(Detector, ReportsVisibleObjectsWithMaskFromTheInstanceBuffer) {
  SimConfig config;
  config.detector.miss_rate = 0.0;
  config.detector.false_positive_rate = 0.0;
  config.detector.confusion_rate = 0.0;
  const World world =
      MakeWorld(RoomScene(10, 6, 5.0, {Box("box_1", "chair", 3.5, 2.75, 4.0, 3.25, 0.5)}), config);
  const RenderedFrame f = world.Render({2.0, 3.0, 0.0});
  const auto dets = world.Detect(f, 42);
  ASSERT_EQ(dets.size(), 1u);
  const Detection& d = dets[0];
  EXPECT_EQ(d.category, "chair");
  int mask_pixels = 0;
  for (auto m : d.mask) mask_pixels += m;
  const int buffer_pixels =
      static_cast<int>(std::count(f.instance.data.begin(), f.instance.data.end(), 0));
  EXPECT_EQ(mask_pixels, buffer_pixels);
  EXPECT_EQ(d.mask.size(), static_cast<std::size_t>((d.x1 - d.x0) * (d.y1 - d.y0)));
  EXPECT_GT(d.score, 0.5f);
  // Out of range: not reported.
  SimConfig short_range = config;
  short_range.detector.max_range_m = 1.0;
  const World w2 = MakeWorld(
      RoomScene(10, 6, 5.0, {Box("box_1", "chair", 3.5, 2.75, 4.0, 3.25, 0.5)}), short_range);
  EXPECT_TRUE(w2.Detect(f, 42).empty());
}

TEST(Detector, IsSeededAndHitsItsRates) {
  SimConfig config;
  config.detector.miss_rate = 0.3;
  config.detector.false_positive_rate = 0.5;
  config.detector.confusion_rate = 0.2;
  config.detector.categories = {"chair", "bed", "tv"};
  config.camera.width = 160;
  config.camera.height = 120;
  const World world =
      MakeWorld(RoomScene(10, 6, 5.0, {Box("box_1", "chair", 3.5, 2.75, 4.0, 3.25, 0.5)}), config);
  const RenderedFrame f = world.Render({2.0, 3.0, 0.0});
  EXPECT_EQ(world.Detect(f, 7), world.Detect(f, 7));
  const int n = 4000;
  int seen = 0, confused = 0, false_pos = 0;
  for (int s = 0; s < n; ++s) {
    const auto dets = world.Detect(f, MixSeed(99, static_cast<std::uint64_t>(s)));
    for (const auto& d : dets) {
      const bool is_true =
          d.mask.size() !=
              static_cast<std::size_t>(d.x1 - d.x0) * static_cast<std::size_t>(d.y1 - d.y0) ||
          std::count(d.mask.begin(), d.mask.end(), 1) != static_cast<long>(d.mask.size());
      if (is_true) {
        ++seen;
        if (d.category != "chair") ++confused;
      } else {
        ++false_pos;
      }
    }
  }
  EXPECT_NEAR(static_cast<double>(seen) / n, 0.7, 0.03);
  EXPECT_NEAR(static_cast<double>(confused) / seen, 0.2, 0.03);
  EXPECT_NEAR(static_cast<double>(false_pos) / n, 0.5, 0.05);
}

TEST(World, RejectsBadConfig) {
  SimConfig config;
  config.camera.hfov_deg = 0;
  const auto w = World::Build(RoomScene(10, 6), config);
  ASSERT_FALSE(w.has_value());
  EXPECT_EQ(w.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(w.error().message.find("hfov"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::sim
