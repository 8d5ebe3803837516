// reasonnavi/deploy/perception.hpp
//
// Which Detector (and Segmenter) the reasonnavi agent asks in an episode (executor::Perception):
// the simulator's seeded model (sim::SeededDetector with the episode's seed: the eval figures of
// the simulated detector) or an OpenCV DNN detector on an ONNX model (executor::OnnxDetector),
// whose boxes have no masks. A segmenter factory, when given, masks them; without one the
// navigator ignores mask-less detections unless verification.box_mask_fallback is on.
//
// Example:
//   RN_ASSIGN_OR_RETURN(PerceptionFactory onnx, MakeOnnxPerception({.model_path = "m.onnx",
//                                                                    .classes_path = "m.txt"}));
//   RN_ASSIGN_OR_RETURN(executor::Perception p, onnx(context));
#pragma once

#include <functional>
#include <memory>

#include "reasonnavi/core/perception.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/executor/onnx_detector.hpp"
#include "reasonnavi/sim/evaluation.hpp"

namespace reasonnavi::deploy {

// Builds one episode's perception; called concurrently from the evaluation's threads, so it
// must be thread-safe (each call builds new detector/segmenter objects).
using PerceptionFactory =
    std::function<Result<executor::Perception>(const sim::EpisodeContext& context)>;
// Builds one episode's Segmenter (the same thread-safety rule).
using SegmenterFactory =
    std::function<Result<std::shared_ptr<Segmenter>>(const sim::EpisodeContext& context)>;

// The simulator's seeded detector (ground-truth masks). No errors.
PerceptionFactory MakeSeededPerception();

// The ONNX detector of `config`: the model and class files are read and checked once here,
// each episode gets its own network from the bytes in memory. `segmenter` (may be empty) masks
// the boxes. Errors: those of executor::OnnxDetector::Load.
Result<PerceptionFactory> MakeOnnxPerception(const executor::OnnxDetectorConfig& config,
                                             SegmenterFactory segmenter = {});

}  // namespace reasonnavi::deploy
