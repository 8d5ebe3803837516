// reasonnavi/core/perception.hpp
//
// The perception contract of the online stage (issue 15): a Detector finds objects in a frame,
// a Segmenter gives a detection its mask, and the executor back-projects the mask with the
// frame's depth (docs/design.md §3). Both sides depend on core only, so the simulator's seeded
// detector, an OpenCV DNN detector on a user's ONNX model and a depth-mode segmenter are
// interchangeable, and a robot stack can supply its own.
//
// Frames: boxes and masks are in the frame's pixel coordinates (Detection's convention: box
// half-open, mask (y1 - y0) x (x1 - x0), row-major, 1 = object pixel). `frame.rgb`, when
// present, is registered to `frame.depth`.
//
// Example:
//   RN_ASSIGN_OR_RETURN(std::vector<Detection> found, detector.Detect(observation));
//   for (Detection& d : found) { RN_ASSIGN_OR_RETURN(d.mask, segmenter.Segment(observation, d)); }
#pragma once

#include <cstdint>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi {

// Not thread-safe unless an implementation says so; one instance per episode at a time.
class Detector {
 public:
  virtual ~Detector() = default;
  // The objects seen in `frame` (its `detections` field is ignored). A detection's mask may be
  // empty: a Segmenter fills it. Errors: implementation-specific, each naming its input (e.g.
  // kInvalidArgument for a frame without the colour image a colour model needs).
  virtual Result<std::vector<Detection>> Detect(const Observation& frame) = 0;
};

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  // The mask of `detection` inside its box, from the frame's depth (and colour where present):
  // (y1 - y0) x (x1 - x0) bytes, 1 = object pixel. Errors: kInvalidArgument (box outside the
  // frame, frame without depth); kNotFound (no pixel in the box holds valid depth).
  virtual Result<std::vector<std::uint8_t>> Segment(const Observation& frame,
                                                    const Detection& detection) = 0;
};

}  // namespace reasonnavi
