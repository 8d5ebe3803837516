// The seeded detection model as a core Detector.
#include "reasonnavi/sim/seeded_detector.hpp"

namespace reasonnavi::sim {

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
  return world_->Detect(rendered, MixSeed(seed_, static_cast<std::uint64_t>(frame.step)));
}

}  // namespace reasonnavi::sim
