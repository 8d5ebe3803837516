// Detector presets and rate overrides for eval and navigate (see detector_flags.hpp).
#include "detector_flags.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace reasonnavi::cli {
namespace {

// `text` as a rate in [0, max], or `fallback` if the flag was not given. Errors name `flag`
// and the text.
Result<double> ParseRate(const std::string& flag, const std::string& text, double max,
                         const char* range, double fallback) {
  if (text.empty()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) {
    return MakeError(ErrorCode::kInvalidArgument, flag, " '", text, "' is not a number");
  }
  if (!(v >= 0.0 && v <= max)) {
    return MakeError(ErrorCode::kInvalidArgument, flag, " ", text, " is outside ", range);
  }
  return v;
}

// --classes, --detector-input and --detector-score: the settings of --detector onnx:MODEL.onnx.
void AddOnnxOptions(CLI::App& app, DetectorFlags& flags) {
  app.add_option("--classes", flags.classes,
                 "--detector onnx: the class-names file (one per line, the model's order)");
  app.add_option("--detector-input", flags.input, "--detector onnx: square network input [px]")
      ->check(CLI::PositiveNumber)
      ->default_val(640);
  app.add_option("--detector-score", flags.score, "--detector onnx: score threshold [0, 1]")
      ->check(CLI::Range(0.0, 1.0))
      ->default_val(0.25);
}

}  // namespace

void AddRecordedDetectorFlags(CLI::App& app, DetectorFlags& flags) {
  flags.preset = "recorded";
  app.add_option("--detector", flags.preset,
                 "recorded (the detections in the recording) or onnx:MODEL.onnx (a YOLOv5/v8-"
                 "layout model re-run on the recorded colour images, with --classes)")
      ->default_val("recorded");
  AddOnnxOptions(app, flags);
}

void AddDetectorFlags(CLI::App& app, DetectorFlags& flags, const std::string& default_preset) {
  flags.preset = default_preset;
  auto preset = [](const char* name) {
    return DescribeDetector(*ResolveDetector(DetectorFlags{.preset = name}));
  };
  app.add_option("--detector", flags.preset,
                 "Simulated detector: perfect (" + preset("perfect") + "), noisy (" +
                     preset("noisy") + ") or default (the simulator's: " + preset("default") +
                     "); or onnx:MODEL.onnx (a YOLOv5/v8-layout model on the colour image, "
                     "with --classes)")
      ->default_val(default_preset);
  AddOnnxOptions(app, flags);
  app.add_flag("--box-masks", flags.box_masks,
               "Use a detection's whole box as its mask when it has none (ONNX boxes) and no "
               "segmenter is configured; default: such detections are ignored");
  app.add_option("--miss-rate", flags.miss_rate,
                 "Override the detector's miss probability per visible object [0, 1]")
      ->type_name("RATE");
  app.add_option("--false-positive-rate", flags.false_positive_rate,
                 "Override the detector's expected false detections per frame [0, 20]")
      ->type_name("RATE");
  app.add_option("--confusion-rate", flags.confusion_rate,
                 "Override the detector's probability of a wrong category [0, 1]")
      ->type_name("RATE");
}

Result<sim::DetectorConfig> ResolveDetector(const DetectorFlags& flags, sim::DetectorConfig base) {
  const sim::DetectorConfig defaults;
  if (flags.preset == "perfect") {
    base.miss_rate = 0.0;
    base.false_positive_rate = 0.0;
    base.confusion_rate = 0.0;
  } else if (flags.preset == "noisy") {
    base.miss_rate = 0.10;
    base.false_positive_rate = 0.02;
    base.confusion_rate = 0.0;
  } else if (flags.preset.rfind("onnx:", 0) == 0) {
    return base;  // The executor asks the ONNX detector; the simulator's model is unused.
  } else if (flags.preset == "default") {
    base.miss_rate = defaults.miss_rate;
    base.false_positive_rate = defaults.false_positive_rate;
    base.confusion_rate = defaults.confusion_rate;
  } else {
    return MakeError(ErrorCode::kInvalidArgument, "--detector '", flags.preset,
                     "' is not one of perfect, noisy, default, onnx:MODEL.onnx");
  }
  RN_ASSIGN_OR_RETURN(base.miss_rate,
                      ParseRate("--miss-rate", flags.miss_rate, 1.0, "[0, 1]", base.miss_rate));
  RN_ASSIGN_OR_RETURN(base.false_positive_rate,
                      ParseRate("--false-positive-rate", flags.false_positive_rate, 20.0, "[0, 20]",
                                base.false_positive_rate));
  RN_ASSIGN_OR_RETURN(base.confusion_rate, ParseRate("--confusion-rate", flags.confusion_rate, 1.0,
                                                     "[0, 1]", base.confusion_rate));
  return base;
}

std::string DescribeDetector(const sim::DetectorConfig& d) {
  std::ostringstream s;
  s << "miss " << d.miss_rate << ", false positives " << d.false_positive_rate
    << "/frame, confusion " << d.confusion_rate;
  return s.str();
}

std::string DescribeDetector(const DetectorFlags& flags, const sim::DetectorConfig& detector) {
  if (flags.preset.rfind("onnx:", 0) != 0) return DescribeDetector(detector);
  std::ostringstream s;
  s << flags.preset << " (classes " << flags.classes << ", input " << flags.input << ", score "
    << flags.score << (flags.box_masks ? ", box masks" : "") << ")";
  return s.str();
}

Result<std::optional<executor::OnnxDetectorConfig>> ResolveOnnxDetector(
    const DetectorFlags& flags) {
  if (flags.preset.rfind("onnx:", 0) != 0) {
    if (!flags.classes.empty()) {
      return MakeError(ErrorCode::kInvalidArgument, "--classes ", flags.classes,
                       " needs --detector onnx:MODEL.onnx (not '", flags.preset, "')");
    }
    return std::optional<executor::OnnxDetectorConfig>();
  }
  if (flags.classes.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "--detector ", flags.preset,
                     " needs --classes FILE (the model's class names)");
  }
  executor::OnnxDetectorConfig config{.model_path = flags.preset.substr(5),
                                      .classes_path = flags.classes,
                                      .input_width = flags.input,
                                      .input_height = flags.input,
                                      .score_threshold = flags.score};
  if (auto s = executor::Validate(config); !s) return WithContext(s.error(), "--detector");
  return std::optional<executor::OnnxDetectorConfig>(std::move(config));
}

Result<std::optional<executor::OnnxDetectorConfig>> ResolveRecordedDetector(
    const DetectorFlags& flags) {
  if (flags.preset != "recorded" && flags.preset.rfind("onnx:", 0) != 0) {
    return MakeError(ErrorCode::kInvalidArgument, "--detector '", flags.preset,
                     "' is not one of recorded, onnx:MODEL.onnx");
  }
  return ResolveOnnxDetector(flags);
}

Result<deploy::PerceptionFactory> ResolvePerception(const DetectorFlags& flags) {
  RN_ASSIGN_OR_RETURN(std::optional<executor::OnnxDetectorConfig> onnx, ResolveOnnxDetector(flags));
  if (!onnx) return deploy::PerceptionFactory();
  return deploy::MakeOnnxPerception(*onnx);
}

}  // namespace reasonnavi::cli
