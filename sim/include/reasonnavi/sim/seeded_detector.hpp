// reasonnavi/sim/seeded_detector.hpp
//
// The simulator's seeded detection model (World::Detect: instance buffer, misses, confusions,
// false positives, scores) behind core's Detector interface, so that the executor asks a
// Detector in the simulator as it would on a robot. It runs World::DetectAt at the frame's pose:
// the instance buffer that Simulator::Observe just rendered on this thread is reused, another
// pose is rendered again. With the simulator's seed a frame from Simulator::Observe gets exactly
// the detections Observe puts in Observation::detections (deterministic in seed and frame.step).
// Masks are the ground-truth instance masks. A true detection reports its object's scene
// attributes (Detection::attributes: color, size, style), as an attribute head would, also when
// its category is confused; false positives report none.
//
// Example:
//   sim::SeededDetector detector(world, episode.seed);
//   RN_ASSIGN_OR_RETURN(std::vector<Detection> found, detector.Detect(simulator.Observe()));
#pragma once

#include <cstdint>
#include <vector>

#include "reasonnavi/core/perception.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::sim {

class SeededDetector final : public Detector {
 public:
  // `world` must outlive the detector; `seed` is the episode's (the Simulator's) seed.
  SeededDetector(const World& world, std::uint64_t seed);

  // Errors: kInvalidArgument (frame.intrinsics differ from the world camera's: the model
  // renders with the world's camera, so another camera's boxes would not match its image).
  Result<std::vector<Detection>> Detect(const Observation& frame) override;

 private:
  const World* world_;
  std::uint64_t seed_;
};

}  // namespace reasonnavi::sim
