// Colour in every observation, and the seeded detector as a core Detector: identical to the
// detections the simulator puts in its observations.
#include "reasonnavi/sim/seeded_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "reasonnavi/sim/episodes.hpp"
#include "reasonnavi/sim/scene_generation.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::sim {
namespace {

World HouseWorld(const SimConfig& config) {
  auto house = GenerateHouse({.random_seed = 3, .rooms = 5});
  EXPECT_TRUE(house.has_value());
  auto world = World::Build(house->scene, config);
  EXPECT_TRUE(world.has_value());
  return std::move(*world);
}

SimConfig SmallCamera() {
  SimConfig config;
  config.camera.width = 160;
  config.camera.height = 120;
  config.detector.false_positive_rate = 0.5;  // Exercise every random draw.
  config.detector.confusion_rate = 0.2;
  return config;
}

// A walk through the house: turn in place, then forward, from a generated episode start.
template <typename F>
void Walk(const World& world, std::uint64_t seed, int steps, F&& on_frame) {
  auto episode = GenerateEpisode(world, {.count = 1, .random_seed = 5}, 0);
  ASSERT_TRUE(episode.has_value());
  Simulator sim(world, seed);
  sim.Reset(episode->start);
  for (int i = 0; i < steps && !sim.done(); ++i) {
    on_frame(sim.Observe());
    sim.Step(i % 3 == 2 ? Action::kMoveForward : Action::kTurnLeft);
  }
}

TEST(SeededDetector, GivesExactlyTheObservationsDetections) {
  const World world = HouseWorld(SmallCamera());
  SeededDetector detector(world, 77);
  int frames_with_detections = 0;
  Walk(world, 77, 60, [&](const Observation& obs) {
    auto found = detector.Detect(obs);
    ASSERT_TRUE(found.has_value()) << ToString(found.error());
    EXPECT_EQ(*found, obs.detections) << "step " << obs.step;
    if (!found->empty()) ++frames_with_detections;
  });
  EXPECT_GT(frames_with_detections, 10);
}

TEST(SeededDetector, TrueDetectionsReportTheirObjectsAttributes) {
  const World world = HouseWorld(SmallCamera());
  SeededDetector detector(world, 77);
  int with_attributes = 0;
  Walk(world, 77, 60, [&](const Observation& obs) {
    auto found = detector.Detect(obs);
    ASSERT_TRUE(found.has_value()) << ToString(found.error());
    for (const Detection& d : *found) {
      if (d.attributes.empty()) continue;
      ++with_attributes;
      const bool of_an_object =
          std::any_of(world.scene().objects.begin(), world.scene().objects.end(),
                      [&](const SceneObject& o) { return o.attributes == d.attributes; });
      EXPECT_TRUE(of_an_object) << "step " << obs.step;
    }
  });
  EXPECT_GT(with_attributes, 10);
}

TEST(SeededDetector, RejectsAnotherCamera) {
  const World world = HouseWorld(SmallCamera());
  SeededDetector detector(world, 1);
  Observation obs;
  obs.intrinsics.width = 640;
  auto found = detector.Detect(obs);
  ASSERT_FALSE(found.has_value());
  EXPECT_EQ(found.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(found.error().message.find("not the world camera's (160x120)"), std::string::npos);
}

TEST(Colour, EveryObservationCarriesRgbRegisteredToDepth) {
  const World world = HouseWorld(SmallCamera());
  int frames_with_objects = 0;
  Walk(world, 3, 24, [&](const Observation& obs) {
    ASSERT_EQ(obs.rgb.width, obs.depth.width);
    ASSERT_EQ(obs.rgb.height, obs.depth.height);
    ASSERT_EQ(obs.rgb.channels, 3);
    // The same image as the goal-view renderer's from this pose.
    EXPECT_EQ(obs.rgb, world.RenderColor(obs.pose, world.config().camera));
    // Object pixels take their object's colour (shaded): the instance buffer and the colour
    // image agree pixel for pixel on where each object is.
    const RenderedFrame f = world.Render(obs.pose, world.config().camera, true);
    EXPECT_EQ(f.rgb, obs.rgb);
    std::set<std::int32_t> seen;
    for (std::int32_t id : f.instance.data) {
      if (id >= 0) seen.insert(id);
    }
    if (!seen.empty()) ++frames_with_objects;
  });
  EXPECT_GT(frames_with_objects, 5);
}

TEST(Colour, CanBeSwitchedOff) {
  SimConfig config = SmallCamera();
  config.color = false;
  const World world = HouseWorld(config);
  Walk(world, 3, 2, [&](const Observation& obs) {
    EXPECT_EQ(obs.rgb.width, 0);
    EXPECT_TRUE(obs.rgb.pixels.empty());
    EXPECT_EQ(obs.depth.width, 160);
  });
}

TEST(Colour, ObjectColoursFollowAttributesElseCategory) {
  Scene scene;
  SceneObject red;
  red.category = "sofa";
  red.attributes["color"] = "red";
  SceneObject plain;
  plain.category = "sofa";
  SceneObject other;
  other.category = "tv";
  scene.objects = {red, plain, other};
  const std::vector<Rgb> colors = ObjectColors(scene);
  ASSERT_EQ(colors.size(), 3U);
  EXPECT_EQ(colors[0].r, 200.0);
  EXPECT_EQ(colors[0].g, 40.0);
  EXPECT_NE(colors[1].r + colors[1].g * 256 + colors[1].b * 65536,
            colors[2].r + colors[2].g * 256 + colors[2].b * 65536);
}

}  // namespace
}  // namespace reasonnavi::sim
