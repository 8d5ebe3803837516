// reasonnavi/executor/onnx_detector.hpp
//
// A Detector on a user's ONNX object detector, run with OpenCV's DNN module (CPU), for the two
// common YOLO output layouts:
//   v5: [1, N, 5 + C]  rows (cx, cy, w, h, objectness, C class scores); score = obj * class.
//   v8: [1, 4 + C, N]  columns (cx, cy, w, h, C class scores); score = class.
// Boxes are in network-input pixels. C must equal the number of names in the class file.
//
// Pre-processing: the frame's RGB image (Observation::rgb, RGB order as the YOLO exporters
// expect) is letterboxed into input_width x input_height: scaled by
// r = min(in_w / w, in_h / h) (aspect kept), centred, padded with `pad_value`, scaled to [0, 1].
// Post-processing: boxes below score_threshold are dropped, the rest mapped back through the
// letterbox into the frame, clipped, rounded outwards to whole pixels (half-open), then
// non-maximum suppression per class (cv::dnn::NMSBoxes, nms_iou); at most max_detections kept,
// best first. Detections carry no mask: a Segmenter gives them one (navigator.hpp).
//
// Example:
//   RN_ASSIGN_OR_RETURN(std::unique_ptr<OnnxDetector> det,
//                       OnnxDetector::Load({.model_path = "yolo.onnx", .classes_path =
//                       "names.txt"}));
//   RN_ASSIGN_OR_RETURN(std::vector<Detection> found, det->Detect(observation));
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/perception.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::executor {

enum class YoloLayout : std::uint8_t { kAuto, kV5, kV8 };
std::string_view ToString(YoloLayout layout);
// "auto", "v5", "v8". Errors: kInvalidArgument naming the text.
Result<YoloLayout> ParseYoloLayout(std::string_view text);

struct OnnxDetectorConfig {
  std::string model_path;    // The .onnx file.
  std::string classes_path;  // One class name per line, in the model's class order.
  int input_width = 640;     // Network input [px]; a model with a fixed input needs its size.
  int input_height = 640;
  YoloLayout layout = YoloLayout::kAuto;  // kAuto: from the output shape and the class count.
  double score_threshold = 0.25;          // In [0, 1].
  double nms_iou = 0.45;                  // Boxes overlapping more than this are suppressed.
  int max_detections = 100;
  int pad_value = 114;  // Letterbox padding grey level, [0, 255].
};
// Errors: kInvalidArgument naming the field (empty paths, sizes < 1, thresholds outside [0, 1],
// max_detections < 1, pad_value outside [0, 255]).
Status Validate(const OnnxDetectorConfig& config);

// Not thread-safe (one per episode); Load once per thread.
class OnnxDetector final : public Detector {
 public:
  // Reads the class file and the model, runs the model once on a blank input and checks its
  // output against the layouts. Errors: kInvalidArgument (config; an empty class file; a model
  // that does not load or run; an output shape that fits no layout for the class count — the
  // message names the file, the shape and the count), kNotFound (model or class file missing).
  static Result<std::unique_ptr<OnnxDetector>> Load(const OnnxDetectorConfig& config);
  // The same from a model and class names already in memory; config.model_path and
  // classes_path only name them in errors. Errors: as above, without kNotFound.
  static Result<std::unique_ptr<OnnxDetector>> Load(const OnnxDetectorConfig& config,
                                                    const std::vector<std::uint8_t>& model,
                                                    std::vector<std::string> classes);
  ~OnnxDetector() override;

  // Errors: kInvalidArgument (frame without an RGB image, or one whose channels are not 3),
  // kInternal (the forward pass failed; the message has OpenCV's).
  Result<std::vector<Detection>> Detect(const Observation& frame) override;

  const std::vector<std::string>& classes() const;
  YoloLayout layout() const;  // The resolved layout (never kAuto).

 private:
  struct Impl;
  explicit OnnxDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The class file's names: one per line, surrounding white space trimmed, blank lines skipped.
// Errors: kNotFound (missing file), kInvalidArgument (no names).
Result<std::vector<std::string>> LoadClassNames(const std::string& path);
// The whole file. Errors: kNotFound (missing or unreadable file).
Result<std::vector<std::uint8_t>> ReadModelFile(const std::string& path);

}  // namespace reasonnavi::executor
