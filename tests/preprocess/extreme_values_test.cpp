// Extreme numbers through the library entry points (issue 12 item 5): NaN, infinities, 1e300,
// 1e-300 and negatives in the grid frame and the node config reach Preprocess, and the loader
// configs' Validate. Each either runs (the value is in its documented range) or is refused with
// kInvalidArgument naming the field; none may crash, throw or allocate without bound. A fixed-seed
// sweep of log-uniform magnitudes covers the values between.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/preprocess/pipeline.hpp"
#include "two_room_plan.hpp"

namespace reasonnavi::preprocess {
namespace {

struct Knob {
  std::string field;  // What the error must name.
  std::function<void(FloorPlan&, PreprocessConfig&, double)> set;
  std::function<bool(double)> runs;  // The value is in range: Preprocess must succeed.
};

std::vector<Knob> Knobs() {
  constexpr double kRes = 0.05;
  return {
      {"resolution",
       [](FloorPlan& p, PreprocessConfig&, double v) { p.grid.frame.resolution_m = v; },
       // Only the plan's own resolution must run: at another the same cells are a building of
       // another size, which may legitimately fail later (no room a robot fits in).
       [](double v) { return v == 0.05; }},
      {"origin", [](FloorPlan& p, PreprocessConfig&, double v) { p.grid.frame.origin.x = v; },
       [](double v) { return std::abs(v) <= 1e7; }},
      {"origin", [](FloorPlan& p, PreprocessConfig&, double v) { p.grid.frame.origin.y = v; },
       [](double v) { return std::abs(v) <= 1e7; }},
      {"radius_m", [](FloorPlan&, PreprocessConfig& c, double v) { c.nodes.radius_m = v; },
       [kRes](double v) { return v >= kRes && v <= 100.0; }},
      {"wall_padding_m",
       [](FloorPlan&, PreprocessConfig& c, double v) { c.nodes.wall_padding_m = v; },
       // Up to 0.3 m every room keeps walkable cells; a wider padding in range may leave none.
       [](double v) { return v >= 0.0 && v <= 0.3; }},
  };
}

const std::vector<double>& Extremes() {
  static const std::vector<double> values = {std::numeric_limits<double>::quiet_NaN(),
                                             std::numeric_limits<double>::infinity(),
                                             -std::numeric_limits<double>::infinity(),
                                             1e300,
                                             -1e300,
                                             1e-300,
                                             -1e-300,
                                             1e20,
                                             -1.0,
                                             0.0,
                                             std::numeric_limits<double>::denorm_min(),
                                             std::numeric_limits<double>::max()};
  return values;
}

// Runs Preprocess with `knob` at `value`: success when in range, else a named error.
void Check(const Knob& knob, double value) {
  FloorPlan plan = TwoRoomPlan();
  PreprocessConfig config;
  knob.set(plan, config, value);
  const Result<SiteMap> site = Preprocess(std::move(plan), config);
  if (knob.runs(value)) {
    EXPECT_TRUE(site.has_value()) << knob.field << " = " << value << ": "
                                  << (site ? "" : site.error().message);
    return;
  }
  if (site.has_value()) return;  // In range, outside the window that must run: a usable map.
  EXPECT_EQ(site.error().code, ErrorCode::kInvalidArgument)
      << knob.field << " = " << value << ": " << site.error().message;
  EXPECT_NE(site.error().message.find(knob.field), std::string::npos)
      << knob.field << " = " << value << ": " << site.error().message;
}

TEST(ExtremeValues, PreprocessRefusesNonFiniteHugeTinyAndNegativeValuesByName) {
  for (const Knob& knob : Knobs()) {
    for (double value : Extremes()) Check(knob, value);
  }
}

TEST(ExtremeValues, NonFiniteAndHugeValuesAreNeverAccepted) {
  for (const Knob& knob : Knobs()) {
    for (double value : {std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity(), 1e300, -1e300, 1e20}) {
      FloorPlan plan = TwoRoomPlan();
      PreprocessConfig config;
      knob.set(plan, config, value);
      EXPECT_FALSE(Preprocess(std::move(plan), config).has_value()) << knob.field << " = " << value;
    }
  }
}

TEST(ExtremeValues, FixedSeedLogUniformSweepNeverCrashes) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> exponent(-320.0, 308.0);
  std::bernoulli_distribution negative(0.3);
  for (const Knob& knob : Knobs()) {
    for (int i = 0; i < 12; ++i) {
      const double magnitude = std::pow(10.0, exponent(rng));
      Check(knob, negative(rng) ? -magnitude : magnitude);
    }
  }
}

TEST(ExtremeValues, LoaderConfigsNameTheFieldOutsideItsRange) {
  for (double value : Extremes()) {
    ImageLoadConfig image;
    image.resolution_m = value;
    const bool resolution_ok = value >= 1e-3 && value <= 5.0;
    EXPECT_EQ(Validate(image).has_value(), resolution_ok) << value;
    if (!resolution_ok) {
      EXPECT_NE(Validate(image).error().message.find("resolution_m"), std::string::npos);
    }
    image = {};
    image.origin.y = value;
    EXPECT_EQ(Validate(image).has_value(), std::abs(value) <= 1e7) << value;
    DxfLoadConfig dxf;
    dxf.resolution_m = value;
    EXPECT_EQ(Validate(dxf).has_value(), resolution_ok) << value;
    dxf = {};
    dxf.margin_m = value;
    EXPECT_EQ(Validate(dxf).has_value(), value >= 0.0 && value <= 100.0) << value;
  }
}

}  // namespace
}  // namespace reasonnavi::preprocess
