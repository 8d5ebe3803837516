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

}  // namespace

void AddDetectorFlags(CLI::App& app, DetectorFlags& flags, const std::string& default_preset) {
  flags.preset = default_preset;
  auto preset = [](const char* name) {
    return DescribeDetector(*ResolveDetector(DetectorFlags{.preset = name}));
  };
  app.add_option("--detector", flags.preset,
                 "Simulated detector: perfect (" + preset("perfect") + "), noisy (" +
                     preset("noisy") + ") or default (the simulator's: " + preset("default") + ")")
      ->default_val(default_preset);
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
  } else if (flags.preset == "default") {
    base.miss_rate = defaults.miss_rate;
    base.false_positive_rate = defaults.false_positive_rate;
    base.confusion_rate = defaults.confusion_rate;
  } else {
    return MakeError(ErrorCode::kInvalidArgument, "--detector '", flags.preset,
                     "' is not one of perfect, noisy, default");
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

}  // namespace reasonnavi::cli
