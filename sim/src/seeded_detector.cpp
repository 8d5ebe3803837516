// The seeded detection model as a core Detector.
#include "reasonnavi/sim/seeded_detector.hpp"

#include <map>

namespace reasonnavi::sim {
namespace {

// The object seen by most of the detection's mask pixels, if it covers at least half of them;
// -1 otherwise (false positives, whose box mask covers several surfaces).
int DominantObject(const Detection& d, const Raster<std::int32_t>& instance) {
  const int w = d.x1 - d.x0;
  std::map<std::int32_t, int> counts;
  int total = 0;
  for (int v = d.y0; v < d.y1; ++v) {
    for (int u = d.x0; u < d.x1; ++u) {
      if (d.mask[static_cast<std::size_t>(v - d.y0) * static_cast<std::size_t>(w) +
                 static_cast<std::size_t>(u - d.x0)] == 0) {
        continue;
      }
      ++total;
      const std::int32_t id = instance.at(v, u);
      if (id >= 0) ++counts[id];
    }
  }
  for (const auto& [id, n] : counts) {
    if (2 * n >= total) return id;
  }
  return -1;
}

}  // namespace

SeededDetector::SeededDetector(const World& world, std::uint64_t seed)
    : world_(&world), seed_(seed) {}

Result<std::vector<Detection>> SeededDetector::Detect(const Observation& frame) {
  const CameraConfig& camera = world_->config().camera;
  if (frame.intrinsics != MakeIntrinsics(camera)) {
    return MakeError(ErrorCode::kInvalidArgument, "seeded detector: the frame's intrinsics (",
                     frame.intrinsics.width, "x", frame.intrinsics.height, ", fx ",
                     frame.intrinsics.fx, ") are not the world camera's (", camera.width, "x",
                     camera.height, ")");
  }
  const RenderedFrame rendered = world_->Render(frame.pose, camera);
  std::vector<Detection> found =
      world_->Detect(rendered, MixSeed(seed_, static_cast<std::uint64_t>(frame.step)));
  const auto& objects = world_->scene().objects;
  for (Detection& d : found) {
    const int k = DominantObject(d, rendered.instance);
    if (k >= 0) d.attributes = objects[static_cast<std::size_t>(k)].attributes;
  }
  return found;
}

}  // namespace reasonnavi::sim
