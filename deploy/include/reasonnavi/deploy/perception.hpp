// reasonnavi/deploy/perception.hpp
//
// Which Detector and Segmenter the reasonnavi agent asks in an episode (executor::Perception):
// the simulator's seeded model (sim::SeededDetector with the episode's seed: the eval figures of
// the simulated detector) or an OpenCV DNN detector on an ONNX model (executor::OnnxDetector),
// whose boxes have no masks; WithMasks adds the depth-mode segmenter
// (executor/depth_segmenter.hpp) that masks them, or that replaces every mask (--segmenter
// depth) to evaluate it against the simulator's instance masks.
//
// Example:
//   RN_ASSIGN_OR_RETURN(PerceptionFactory onnx, MakeOnnxPerception({.model_path = "m.onnx",
//                                                                    .classes_path = "m.txt"}));
//   PerceptionFactory perceive = WithMasks(onnx, executor::MaskSource::kGroundTruth, {});
//   RN_ASSIGN_OR_RETURN(executor::Perception p, perceive(context));
#pragma once

#include <functional>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/depth_segmenter.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/executor/onnx_detector.hpp"
#include "reasonnavi/sim/evaluation.hpp"

namespace reasonnavi::deploy {

// Builds one episode's perception; called concurrently from the evaluation's threads, so it
// must be thread-safe (each call builds new detector/segmenter objects).
using PerceptionFactory =
    std::function<Result<executor::Perception>(const sim::EpisodeContext& context)>;

// The simulator's seeded detector (ground-truth masks). No errors.
PerceptionFactory MakeSeededPerception();

// The ONNX detector of `config` (boxes without masks): the model and class files are read and
// checked once here, each episode gets its own network from the bytes in memory.
// Errors: those of executor::OnnxDetector::Load.
Result<PerceptionFactory> MakeOnnxPerception(const executor::OnnxDetectorConfig& config);

// `base` with masks as `masks` says (executor::Perception::masks) and, where `base` gives no
// segmenter, a DepthModeSegmenter of `segmenter` per episode. Precondition: Validate(segmenter)
// is OK. The factory's errors are `base`'s.
PerceptionFactory WithMasks(PerceptionFactory base, executor::MaskSource masks,
                            executor::DepthSegmenterConfig segmenter);

}  // namespace reasonnavi::deploy
