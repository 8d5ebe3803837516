// Caller-owned frame buffers: a recycled observation or frame is the same as a fresh one, a step
// that recycles its observation allocates nothing (counted by this binary's operator new), and
// the detector's reuse of the step's instance buffer never serves another world or pose.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "reasonnavi/sim/episodes.hpp"
#include "reasonnavi/sim/scene_generation.hpp"
#include "reasonnavi/sim/seeded_detector.hpp"
#include "reasonnavi/sim/world.hpp"

namespace {
// Allocations made by this thread (every operator new of the test binary and of the libraries
// it loads goes through the replacement below).
thread_local long thread_allocations = 0;
}  // namespace

void* operator new(std::size_t n) {
  ++thread_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace reasonnavi::sim {
namespace {

World HouseWorld(const SimConfig& config, std::uint64_t seed = 3) {
  auto house = GenerateHouse({.random_seed = seed, .rooms = 5});
  EXPECT_TRUE(house.has_value());
  auto world = World::Build(house->scene, config);
  EXPECT_TRUE(world.has_value());
  return std::move(*world);
}

SimConfig Camera(int width, int height, bool color, bool detections) {
  SimConfig config;
  config.camera.width = width;
  config.camera.height = height;
  config.color = color;
  config.detections = detections;
  config.detector.false_positive_rate = 0.5;
  config.detector.confusion_rate = 0.2;
  return config;
}

Pose2 Start(const World& world) {
  auto episode = GenerateEpisode(world, {.count = 1, .random_seed = 5}, 0);
  EXPECT_TRUE(episode.has_value());
  return episode->start;
}

Action WalkAction(int i) { return i % 3 == 2 ? Action::kMoveForward : Action::kTurnLeft; }

void ExpectSame(const Observation& a, const Observation& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.pose, b.pose);
  EXPECT_EQ(a.depth.width, b.depth.width);
  EXPECT_EQ(a.depth.height, b.depth.height);
  EXPECT_EQ(a.depth.depth_m, b.depth.depth_m);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.detections, b.detections);
  EXPECT_EQ(a.intrinsics, b.intrinsics);
}

TEST(FrameBuffers, RecycledObservationEqualsAFreshOne) {
  // The recycled observation first held a larger colour frame with other detections.
  const World big = HouseWorld(Camera(200, 150, true, true));
  Simulator big_sim(big, 9);
  big_sim.Reset(Start(big));
  Observation recycled = big_sim.Observe();
  for (bool color : {false, true}) {
    const World world = HouseWorld(Camera(96, 72, color, true));
    Simulator sim(world, 11);
    sim.Reset(Start(world));
    for (int i = 0; i < 12; ++i) {
      const Observation fresh = sim.Observe();
      recycled = sim.Observe(std::move(recycled));
      ExpectSame(recycled, fresh);
      EXPECT_EQ(recycled.rgb.width, color ? 96 : 0);
      sim.Step(WalkAction(i));
    }
  }
}

TEST(FrameBuffers, RecycledFrameEqualsAFreshOne) {
  const World world = HouseWorld(Camera(80, 60, true, true));
  const Pose2 start = Start(world);
  RenderedFrame recycled = world.Render(start, Camera(120, 90, true, true).camera, true);
  for (int i = 0; i < 6; ++i) {
    const Pose2 pose{start.x, start.y, start.yaw + 0.5 * i};
    const bool color = i % 2 == 0;
    const RenderedFrame fresh = world.Render(pose, world.config().camera, color);
    recycled = world.Render(pose, world.config().camera, color, std::move(recycled));
    EXPECT_EQ(recycled.depth.depth_m, fresh.depth.depth_m);
    EXPECT_EQ(recycled.instance.data, fresh.instance.data);
    EXPECT_EQ(recycled.instance.rows, 60);
    EXPECT_EQ(recycled.range_m, fresh.range_m);
    EXPECT_EQ(recycled.rgb, fresh.rgb);
  }
}

// Allocations of one recycled Observe.
long ObserveAllocations(const Simulator& sim, Observation& obs) {
  const long before = thread_allocations;
  obs = sim.Observe(std::move(obs));
  return thread_allocations - before;
}

TEST(FrameBuffers, ARecycledStepAllocatesNothing) {
  for (bool color : {false, true}) {
    // Without detections: every step of a walk after the first.
    const World world = HouseWorld(Camera(160, 120, color, false));
    Simulator sim(world, 5);
    sim.Reset(Start(world));
    Observation obs = sim.Observe();
    for (int i = 0; i < 20; ++i) {
      sim.Step(WalkAction(i));
      EXPECT_EQ(ObserveAllocations(sim, obs), 0) << "colour " << color << " step " << i;
    }
    ASSERT_EQ(obs.depth.depth_m.size(), 160u * 120u);
    // Detections included: a step whose detections fit the recycled ones (the same view again).
    const World seen = HouseWorld(Camera(160, 120, color, true));
    Simulator seen_sim(seen, 5);
    seen_sim.Reset(Start(seen));
    Observation seen_obs = seen_sim.Observe();
    int with_detections = 0;
    for (int i = 0; i < 12; ++i) {
      EXPECT_EQ(ObserveAllocations(seen_sim, seen_obs), 0) << "colour " << color << " step " << i;
      if (!seen_obs.detections.empty()) ++with_detections;
      seen_sim.Step(Action::kTurnLeft);
      seen_obs = seen_sim.Observe(std::move(seen_obs));  // May grow: not counted.
    }
    EXPECT_GT(with_detections, 2);
  }
  // A recycled frame of the same size allocates nothing either.
  const World world = HouseWorld(Camera(160, 120, true, false));
  const Pose2 start = Start(world);
  RenderedFrame frame = world.Render(start, world.config().camera, true);
  const long before = thread_allocations;
  frame = world.Render(start, world.config().camera, true, std::move(frame));
  EXPECT_EQ(thread_allocations - before, 0);
}

TEST(FrameBuffers, DetectorReusesTheStepsRenderOnlyForTheSameWorldAndPose) {
  const SimConfig config = Camera(160, 120, true, true);
  const World a = HouseWorld(config, 3);
  const World b = HouseWorld(config, 4);
  Simulator sim(a, 21);
  const Pose2 start = Start(a);
  sim.Reset(start);
  const Observation obs = sim.Observe();
  const std::uint64_t seed = MixSeed(21, 0);
  // The same world and pose: the observation's detections, with no new render.
  std::vector<Detection> slots = obs.detections;
  const long before = thread_allocations;
  const std::vector<Detection> reused = a.DetectAt(start, seed, std::move(slots));
  EXPECT_EQ(thread_allocations - before, 0);
  EXPECT_EQ(reused, obs.detections);
  // Another pose, another world at the same pose, another world after it: rendered afresh.
  const Pose2 turned{start.x, start.y, start.yaw + 1.0};
  EXPECT_EQ(a.DetectAt(turned, seed), a.Detect(a.Render(turned), seed));
  sim.Observe();
  EXPECT_EQ(b.DetectAt(start, seed), b.Detect(b.Render(start), seed));
  EXPECT_EQ(a.DetectAt(start, seed), obs.detections);
  // The Detector interface gives the same.
  SeededDetector detector(a, 21);
  sim.Observe();
  auto found = detector.Detect(obs);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(*found, obs.detections);
}

}  // namespace
}  // namespace reasonnavi::sim
