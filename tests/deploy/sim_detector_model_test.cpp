// The shipped detector (samples/models/sim_detector, trained by scripts/train_detector.py) run
// through executor::OnnxDetector on views the simulator renders here: a broken model file,
// letterbox or v8 decode loses the large objects these views face.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "reasonnavi/executor/onnx_detector.hpp"
#include "reasonnavi/sim/scene_generation.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi {
namespace {

const std::string kModelDir =
    std::string(REASONNAVI_TEST_DATA_DIR) + "/../../samples/models/sim_detector/";

double BoxIou(const Detection& a, const Detection& b) {
  const double iw = std::max(0, std::min(a.x1, b.x1) - std::max(a.x0, b.x0));
  const double ih = std::max(0, std::min(a.y1, b.y1) - std::max(a.y0, b.y0));
  const double inter = iw * ih;
  const double area_a = static_cast<double>(a.x1 - a.x0) * (a.y1 - a.y0);
  const double area_b = static_cast<double>(b.x1 - b.x0) * (b.y1 - b.y0);
  return inter / (area_a + area_b - inter);
}

// A view from the navigable cell 1.5-3 m from object `index` nearest to 2.2 m, facing the
// footprint's centroid; nullopt if there is none.
std::optional<Pose2> Facing(const sim::World& world, int index) {
  const auto& poly = world.scene().objects[static_cast<std::size_t>(index)].polygon;
  double cx = 0, cy = 0;
  for (const auto& p : poly.vertices) {
    cx += p.x / static_cast<double>(poly.vertices.size());
    cy += p.y / static_cast<double>(poly.vertices.size());
  }
  std::optional<Point2> best;
  for (const Cell& c : world.CellsNearObject(index, 3.0, true)) {
    const Point2 p = world.frame().CellCenter(c);
    const double d = world.DistanceToObject(p, index);
    if (d < 1.5) continue;
    if (!best || std::abs(d - 2.2) < std::abs(world.DistanceToObject(*best, index) - 2.2)) best = p;
  }
  if (!best) return std::nullopt;
  return Pose2{.x = best->x, .y = best->y, .yaw = std::atan2(cy - best->y, cx - best->x)};
}

// House seed 1 (an eval-bench house; training used seeds 1001-1008 and 3001-3006): of the views
// facing an object whose ground-truth box (perfect sim detector) has both sides >= 100 px, the
// object must be found with its class at box IoU >= 0.5 (score >= 0.25) in at least a third of
// the first 9 views (the shipped model finds 3, a model overfit on 20 frames found 1). The
// held-out figures are in report.json and the model's README.
TEST(SimDetectorModel, FindsLargeObjectsInRenderedViews) {
  auto det = executor::OnnxDetector::Load({.model_path = kModelDir + "model.onnx",
                                           .classes_path = kModelDir + "classes.txt",
                                           .input_width = 160,
                                           .input_height = 160});
  ASSERT_TRUE(det.has_value()) << ToString(det.error());
  auto house = sim::GenerateHouse({.random_seed = 1, .rooms = 5});
  ASSERT_TRUE(house.has_value()) << ToString(house.error());
  sim::SimConfig config;
  config.detector = {.miss_rate = 0, .false_positive_rate = 0, .confusion_rate = 0};
  auto world = sim::World::Build(house->scene, config);
  ASSERT_TRUE(world.has_value()) << ToString(world.error());
  int views = 0, found = 0;
  std::string missed;
  for (int i = 0; i < static_cast<int>(house->scene.objects.size()) && views < 9; ++i) {
    const std::string& category = house->scene.objects[static_cast<std::size_t>(i)].category;
    const std::optional<Pose2> pose = Facing(*world, i);
    if (!pose) continue;
    const sim::RenderedFrame f = world->Render(*pose, world->config().camera, true);
    const std::vector<Detection> truth = world->Detect(f, 0);
    auto gt = std::find_if(truth.begin(), truth.end(), [&](const Detection& d) {
      return d.category == category && d.x1 - d.x0 >= 100 && d.y1 - d.y0 >= 100;
    });
    if (gt == truth.end()) continue;
    Observation obs;
    obs.rgb = f.rgb;
    auto got = (*det)->Detect(obs);
    ASSERT_TRUE(got.has_value()) << ToString(got.error());
    ++views;
    const bool hit = std::any_of(got->begin(), got->end(), [&](const Detection& d) {
      return d.category == category && BoxIou(d, *gt) >= 0.5;
    });
    found += hit ? 1 : 0;
    if (!hit) missed += " " + category;
  }
  ASSERT_GE(views, 4) << "the house should face at least 4 large objects";
  std::printf("%d of %d large objects found\n", found, views);
  EXPECT_GE(3 * found, views) << found << " of " << views << " found; missed:" << missed;
}

}  // namespace
}  // namespace reasonnavi
