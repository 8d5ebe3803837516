#include "reasonnavi/executor/depth_segmenter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "reasonnavi/executor/navigator.hpp"

namespace reasonnavi::executor {
namespace {

constexpr int kW = 64;
constexpr int kH = 48;

// A 64x48 frame: a wall at `wall_m`, the floor below the horizon where it is nearer, and
// `rects` painted over it at their depth and colour. Grey wall, brown floor.
struct Rect {
  int u0, v0, u1, v1;
  float z;
  std::uint8_t r, g, b;
};

Observation Frame(const std::vector<Rect>& rects, float wall_m = 4.0f, bool colour = true) {
  Observation o;
  o.intrinsics = {.width = kW, .height = kH, .fx = 40, .fy = 40, .cx = 32, .cy = 24};
  o.depth = {.width = kW, .height = kH};
  o.depth.depth_m.assign(static_cast<std::size_t>(kW) * kH, wall_m);
  if (colour) o.rgb = {.width = kW, .height = kH, .channels = 3, .pixels = {}};
  o.rgb.pixels.assign(colour ? kW * kH * 3 : 0, 200);
  auto paint = [&](int u, int v, float z, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    const std::size_t p = static_cast<std::size_t>(v) * kW + u;
    o.depth.depth_m[p] = z;
    if (colour) {
      o.rgb.pixels[3 * p] = r;
      o.rgb.pixels[3 * p + 1] = g;
      o.rgb.pixels[3 * p + 2] = b;
    }
  };
  for (int v = 25; v < kH; ++v) {
    const auto z = static_cast<float>(0.88 * 40.0 / (v - 24));
    if (z >= wall_m) continue;
    for (int u = 0; u < kW; ++u) paint(u, v, z, 150, 110, 70);
  }
  for (const Rect& r : rects) {
    for (int v = r.v0; v < r.v1; ++v) {
      for (int u = r.u0; u < r.u1; ++u) paint(u, v, r.z, r.r, r.g, r.b);
    }
  }
  return o;
}

// The truth mask of `rect` inside `d`'s box.
std::vector<std::uint8_t> Truth(const Detection& d, const Rect& r) {
  std::vector<std::uint8_t> m;
  for (int v = d.y0; v < d.y1; ++v) {
    for (int u = d.x0; u < d.x1; ++u) {
      m.push_back(u >= r.u0 && u < r.u1 && v >= r.v0 && v < r.v1 ? 1 : 0);
    }
  }
  return m;
}

double Iou(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  int inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    inter += a[i] && b[i];
    uni += a[i] || b[i];
  }
  return uni == 0 ? 0.0 : static_cast<double>(inter) / uni;
}

const Detection kBox{.category = "chair", .x0 = 16, .y0 = 8, .x1 = 44, .y1 = 40, .score = 0.9f};

TEST(DepthModeSegmenter, CutsTheObjectFromWallAndFloor) {
  const Rect chair{20, 12, 40, 36, 2.0f, 40, 40, 200};
  for (const bool colour : {false, true}) {
    const Observation o = Frame({chair}, 4.0f, colour);
    DepthModeSegmenter seg;
    Result<std::vector<std::uint8_t>> mask = seg.Segment(o, kBox);
    ASSERT_TRUE(mask) << ToString(mask.error());
    ASSERT_EQ(mask->size(), static_cast<std::size_t>(28 * 32));
    EXPECT_DOUBLE_EQ(Iou(*mask, Truth(kBox, chair)), 1.0) << "colour " << colour;
  }
}

TEST(DepthModeSegmenter, TakesTheNearestStrongModeNotASmallOccluder) {
  const Rect chair{20, 12, 40, 36, 2.5f, 40, 40, 200};
  const Rect pole{18, 10, 21, 14, 1.0f, 90, 90, 90};  // 12 px in front: a weak mode.
  const Observation o = Frame({chair, pole}, 4.0f, false);
  DepthModeSegmenter seg;
  Result<std::vector<std::uint8_t>> mask = seg.Segment(o, kBox);
  ASSERT_TRUE(mask) << ToString(mask.error());
  Rect visible = chair;
  EXPECT_GT(Iou(*mask, Truth(kBox, visible)), 0.97);
  // The occluder itself is not in the mask.
  EXPECT_EQ((*mask)[static_cast<std::size_t>(11 - kBox.y0) * 28 + (19 - kBox.x0)], 0);
}

TEST(DepthModeSegmenter, ColourBreaksTheTieWithAWallAtTheSameDepth) {
  // A chair against the wall: its face at 2.0 m, the wall behind it at 2.05 m, in one band and
  // depth-continuous. Depth alone takes the wall too; colour separates them.
  const Rect chair{20, 12, 40, 36, 2.0f, 40, 40, 200};
  const Observation with = Frame({chair}, 2.05f, true);
  const Observation without = Frame({chair}, 2.05f, false);
  DepthModeSegmenter seg;
  Result<std::vector<std::uint8_t>> a = seg.Segment(without, kBox);
  Result<std::vector<std::uint8_t>> b = seg.Segment(with, kBox);
  ASSERT_TRUE(a && b);
  EXPECT_LT(Iou(*a, Truth(kBox, chair)), 0.8);
  EXPECT_DOUBLE_EQ(Iou(*b, Truth(kBox, chair)), 1.0);
}

TEST(DepthModeSegmenter, BadInputsAreErrorsNamingWhatIsWrong) {
  const Observation o = Frame({{20, 12, 40, 36, 2.0f, 40, 40, 200}});
  DepthModeSegmenter seg;
  Detection outside = kBox;
  outside.x1 = kW + 5;
  Result<std::vector<std::uint8_t>> r = seg.Segment(o, outside);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("box [16, 8, 69, 40)"), std::string::npos) << r.error().message;

  Observation blank = o;
  for (float& z : blank.depth.depth_m) z = std::nanf("");
  r = seg.Segment(blank, kBox);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
  EXPECT_NE(r.error().message.find("no valid depth"), std::string::npos) << r.error().message;

  Observation small_rgb = o;
  small_rgb.rgb.width = 32;
  r = seg.Segment(small_rgb, kBox);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("RGB image 32x48x3"), std::string::npos) << r.error().message;

  Observation no_depth = o;
  no_depth.depth.depth_m.clear();
  r = seg.Segment(no_depth, kBox);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
}

TEST(DepthModeSegmenter, ValidateNamesTheField) {
  EXPECT_TRUE(Validate(DepthSegmenterConfig{}));
  const Status bad = Validate(DepthSegmenterConfig{.bin_m = 0.0});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bin_m"), std::string::npos);
  const Status share = Validate(DepthSegmenterConfig{.band_share = 1.5});
  ASSERT_FALSE(share);
  EXPECT_NE(share.error().message.find("band_share"), std::string::npos);
  EXPECT_FALSE(DepthModeSegmenter::Create({.colour_tolerance = -1.0}));
}

TEST(MaskSource, ParsesGtAndDepthOnly) {
  EXPECT_EQ(*ParseMaskSource("gt"), MaskSource::kGroundTruth);
  EXPECT_EQ(*ParseMaskSource("DEPTH"), MaskSource::kDepth);
  const Result<MaskSource> bad = ParseMaskSource("sam");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("'sam'"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::executor
