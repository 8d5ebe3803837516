// The detector as command-line flags, shared by `reasonnavi eval` and `reasonnavi navigate`: a
// simulated preset (--detector perfect|noisy|default) with per-rate overrides (--miss-rate,
// --false-positive-rate, --confusion-rate), or an ONNX model (--detector onnx:MODEL.onnx
// --classes FILE [--detector-input PX] [--detector-score S] [--box-masks]), which the executor
// asks instead of the simulator's seeded model.
//
//   perfect  miss 0, false positives 0, confusion 0
//   noisy    miss 0.10, false positives 0.02 per frame, confusion 0 (the noisy detector)
//   default  sim::DetectorConfig's defaults (miss 0.1, false positives 0.05, confusion 0.05)
//
// Example:
//   auto flags = std::make_shared<DetectorFlags>();
//   AddDetectorFlags(*sub, *flags, "default");
//   ... after parsing:
//   RN_ASSIGN_OR_RETURN(sim::DetectorConfig detector, ResolveDetector(*flags, config.detector));
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/deploy/perception.hpp"
#include "reasonnavi/executor/onnx_detector.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::cli {

// Flag values as typed (kept as text so an error can quote them). Empty rate = not given.
struct DetectorFlags {
  std::string preset = "default";
  std::string miss_rate;
  std::string false_positive_rate;
  std::string confusion_rate;
  std::string classes;     // --classes: the ONNX model's class names.
  int input = 640;         // --detector-input: the ONNX model's square input [px].
  double score = 0.25;     // --detector-score: the ONNX detector's score threshold.
  bool box_masks = false;  // --box-masks: a detection without a mask uses its whole box.
};

// Adds --detector (default `default_preset`) and the three rate overrides to `app`; `flags`
// must outlive parsing.
void AddDetectorFlags(CLI::App& app, DetectorFlags& flags, const std::string& default_preset);

// For replay: --detector recorded|onnx:MODEL.onnx (default recorded) with the ONNX settings
// (--classes, --detector-input, --detector-score) as AddDetectorFlags adds them.
void AddRecordedDetectorFlags(CLI::App& app, DetectorFlags& flags);

// `base` with the preset's rates, then the overrides; other fields of `base` (range, pixels,
// categories) are kept. Errors: kInvalidArgument naming the flag and the value (unknown preset;
// a rate that is not a number, miss/confusion outside [0, 1], false positives outside [0, 20]).
Result<sim::DetectorConfig> ResolveDetector(const DetectorFlags& flags,
                                            sim::DetectorConfig base = {});

// "miss 0.1, false positives 0.02/frame, confusion 0" for reports.
std::string DescribeDetector(const sim::DetectorConfig& detector);
// The same for the flags: the ONNX model and its settings, else DescribeDetector(detector).
std::string DescribeDetector(const DetectorFlags& flags, const sim::DetectorConfig& detector);

// The ONNX detector of `--detector onnx:MODEL.onnx`, nullopt for a simulated preset. Errors:
// kInvalidArgument (onnx without --classes, --classes without onnx, bad input or score).
Result<std::optional<executor::OnnxDetectorConfig>> ResolveOnnxDetector(const DetectorFlags& flags);
// ResolveOnnxDetector for AddRecordedDetectorFlags: nullopt for `recorded`. Errors: those of
// ResolveOnnxDetector, and kInvalidArgument for a preset other than recorded or onnx:.
Result<std::optional<executor::OnnxDetectorConfig>> ResolveRecordedDetector(
    const DetectorFlags& flags);
// What the executor asks for detections: empty (the simulator's seeded model) for a preset, the
// ONNX detector (model and class file read and checked now) otherwise. Errors: those of
// ResolveOnnxDetector and deploy::MakeOnnxPerception.
Result<deploy::PerceptionFactory> ResolvePerception(const DetectorFlags& flags);

}  // namespace reasonnavi::cli
