// The depth-mode segmenter (see depth_segmenter.hpp): histogram mode, band, connected
// component, colour tiebreak.
#include "reasonnavi/executor/depth_segmenter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>

#include "reasonnavi/core/text.hpp"

namespace reasonnavi::executor {
namespace {

constexpr float kNoDepth = std::numeric_limits<float>::quiet_NaN();

Error BadField(const char* field, double value) {
  return MakeError(ErrorCode::kInvalidArgument, "depth segmenter config: ", field, " = ", value,
                   " is out of range");
}

// The box's pixels: valid depth (NaN elsewhere) and, with colour, RGB.
struct BoxPixels {
  int width = 0;
  int height = 0;
  std::vector<float> z;                   // [m], NaN = not valid.
  std::vector<std::array<float, 3>> rgb;  // Empty without colour.
  std::size_t size() const { return z.size(); }
};

Status CheckFrame(const Observation& frame, const Detection& d) {
  const DepthImage& depth = frame.depth;
  if (depth.width <= 0 || depth.height <= 0 ||
      depth.depth_m.size() != static_cast<std::size_t>(depth.width) * depth.height) {
    return MakeError(ErrorCode::kInvalidArgument, "segmenting '", d.category, "': depth image ",
                     depth.width, "x", depth.height, " holds ", depth.depth_m.size(), " values");
  }
  if (!(frame.intrinsics.fy > 0.0) || frame.intrinsics.width != depth.width ||
      frame.intrinsics.height != depth.height) {
    return MakeError(ErrorCode::kInvalidArgument, "segmenting '", d.category, "': intrinsics ",
                     frame.intrinsics.width, "x", frame.intrinsics.height,
                     " (fy=", frame.intrinsics.fy, ") do not fit the depth image");
  }
  if (d.x0 < 0 || d.y0 < 0 || d.x1 > depth.width || d.y1 > depth.height || d.x1 <= d.x0 ||
      d.y1 <= d.y0) {
    return MakeError(ErrorCode::kInvalidArgument, "segmenting '", d.category, "': box [", d.x0,
                     ", ", d.y0, ", ", d.x1, ", ", d.y1, ") is empty or outside the ", depth.width,
                     "x", depth.height, " frame");
  }
  const Image& rgb = frame.rgb;
  if (rgb.width != 0 && (rgb.width != depth.width || rgb.height != depth.height ||
                         rgb.channels != 3 || rgb.pixels.size() != rgb.size_bytes())) {
    return MakeError(ErrorCode::kInvalidArgument, "segmenting '", d.category, "': RGB image ",
                     rgb.width, "x", rgb.height, "x", rgb.channels,
                     " is not registered to the depth image ", depth.width, "x", depth.height);
  }
  return OkStatus();
}

BoxPixels GatherBox(const Observation& frame, const Detection& d, const DepthSegmenterConfig& c) {
  const CameraIntrinsics& k = frame.intrinsics;
  BoxPixels box{.width = d.x1 - d.x0, .height = d.y1 - d.y0};
  const bool colour = frame.rgb.width != 0;
  box.z.reserve(static_cast<std::size_t>(box.width) * box.height);
  for (int v = d.y0; v < d.y1; ++v) {
    for (int u = d.x0; u < d.x1; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * frame.depth.width + u;
      const float z = frame.depth.depth_m[p];
      const bool in_range = std::isfinite(z) && z > k.min_depth_m + c.min_depth_margin_m &&
                            z < k.max_depth_m - c.max_depth_margin_m;
      const double height = k.mount_height_m - (v - k.cy) * z / k.fy;
      const bool floor = c.floor_clearance_m >= 0.0 && height < c.floor_clearance_m;
      box.z.push_back(in_range && !floor ? z : kNoDepth);
      if (colour) {
        const std::uint8_t* px = &frame.rgb.pixels[3 * p];
        box.rgb.push_back(
            {static_cast<float>(px[0]), static_cast<float>(px[1]), static_cast<float>(px[2])});
      }
    }
  }
  return box;
}

// The chosen mode: its own bin and its band [lo, hi) in depth [m].
struct Mode {
  double core_lo_m = 0.0, core_hi_m = 0.0;
  double band_lo_m = 0.0, band_hi_m = 0.0;
};

std::vector<double> SmoothedHistogram(const BoxPixels& box, double z0,
                                      const DepthSegmenterConfig& c, std::size_t bins) {
  std::vector<double> hist(bins, 0.0);
  for (const float z : box.z) {
    if (std::isnan(z)) continue;
    const auto b = static_cast<std::size_t>((z - z0) / c.bin_m);
    hist[std::min(b, bins - 1)] += 1.0;
  }
  std::vector<double> smooth(bins, 0.0);
  const auto r = static_cast<std::ptrdiff_t>(c.smoothing_bins);
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(bins); ++i) {
    for (std::ptrdiff_t j = std::max<std::ptrdiff_t>(0, i - r);
         j <= std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(bins) - 1, i + r); ++j) {
      smooth[static_cast<std::size_t>(i)] += hist[static_cast<std::size_t>(j)];
    }
  }
  return smooth;
}

Result<Mode> FindMode(const BoxPixels& box, const DepthSegmenterConfig& c) {
  double z_min = std::numeric_limits<double>::infinity(), z_max = -z_min;
  for (const float z : box.z) {
    if (std::isnan(z)) continue;
    z_min = std::min(z_min, static_cast<double>(z));
    z_max = std::max(z_max, static_cast<double>(z));
  }
  if (!(z_min <= z_max)) return MakeError(ErrorCode::kNotFound, "no valid depth in the box");
  const auto bins = static_cast<std::size_t>((z_max - z_min) / c.bin_m) + 1;
  const std::vector<double> h = SmoothedHistogram(box, z_min, c, bins);
  const double highest = *std::max_element(h.begin(), h.end());
  std::size_t peak = 0;
  for (std::size_t i = 0; i < bins; ++i) {
    const bool local_max = (i == 0 || h[i] >= h[i - 1]) && (i + 1 == bins || h[i] >= h[i + 1]);
    if (local_max && h[i] >= c.strong_mode_share * highest) {
      peak = i;
      break;
    }
  }
  std::size_t lo = peak, hi = peak + 1;
  while (lo > 0 && h[lo - 1] >= c.band_share * h[peak]) --lo;
  while (hi < bins && h[hi] >= c.band_share * h[peak]) ++hi;
  auto at = [&](std::size_t b) { return z_min + static_cast<double>(b) * c.bin_m; };
  return Mode{.core_lo_m = at(peak),
              .core_hi_m = at(peak + 1),
              .band_lo_m = at(lo),
              .band_hi_m = hi == bins ? z_max + c.bin_m : at(hi)};
}

float ColourDistance(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  const float dr = a[0] - b[0], dg = a[1] - b[1], db = a[2] - b[2];
  return std::sqrt(dr * dr + dg * dg + db * db);
}

// The per-channel median colour of the mode's own bin: the object's colour even when some of
// the wall behind falls into the same bin (the mean would mix them).
std::array<float, 3> ReferenceColour(const BoxPixels& box, const Mode& m) {
  std::array<float, 3> ref{};
  std::vector<float> channel;
  for (int ch = 0; ch < 3 && !box.rgb.empty(); ++ch) {
    channel.clear();
    for (std::size_t p = 0; p < box.size(); ++p) {
      if (box.z[p] >= m.core_lo_m && box.z[p] < m.core_hi_m) channel.push_back(box.rgb[p][ch]);
    }
    if (channel.empty()) continue;
    const auto mid = channel.begin() + static_cast<std::ptrdiff_t>(channel.size() / 2);
    std::nth_element(channel.begin(), mid, channel.end());
    ref[static_cast<std::size_t>(ch)] = *mid;
  }
  return ref;
}

// Which pixels may join the mask: in band (colour: also matching), or, with colour, matching
// and within the margin around the band.
std::vector<std::uint8_t> Candidates(const BoxPixels& box, const Mode& m,
                                     const DepthSegmenterConfig& c) {
  std::vector<std::uint8_t> in(box.size(), 0);
  const std::array<float, 3> ref = ReferenceColour(box, m);
  for (std::size_t p = 0; p < box.size(); ++p) {
    const float z = box.z[p];
    if (std::isnan(z)) continue;
    const bool in_band = z >= m.band_lo_m && z < m.band_hi_m;
    if (box.rgb.empty()) {
      in[p] = in_band ? 1 : 0;
      continue;
    }
    const bool near_band =
        z >= m.band_lo_m - c.colour_band_margin_m && z < m.band_hi_m + c.colour_band_margin_m;
    in[p] = near_band && ColourDistance(box.rgb[p], ref) <= c.colour_tolerance ? 1 : 0;
  }
  return in;
}

// The 4-connected, depth-continuous component of `in` holding most core pixels (ties: the
// larger one), as a 0/1 mask.
std::vector<std::uint8_t> BestComponent(const BoxPixels& box, const std::vector<std::uint8_t>& in,
                                        const Mode& m, const DepthSegmenterConfig& c) {
  const int w = box.width, h = box.height;
  std::vector<int> label(box.size(), -1);
  std::vector<std::pair<int, int>> score;  // (core pixels, pixels) per label.
  std::vector<std::size_t> stack;
  for (std::size_t seed = 0; seed < box.size(); ++seed) {
    if (in[seed] == 0 || label[seed] >= 0) continue;
    const int id = static_cast<int>(score.size());
    score.emplace_back(0, 0);
    label[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::size_t p = stack.back();
      stack.pop_back();
      const float z = box.z[p];
      score.back().first += (z >= m.core_lo_m && z < m.core_hi_m) ? 1 : 0;
      score.back().second += 1;
      const int u = static_cast<int>(p % static_cast<std::size_t>(w));
      const int v = static_cast<int>(p / static_cast<std::size_t>(w));
      const std::array<std::pair<int, int>, 4> nbrs{
          {{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}}};
      for (const auto& [nu, nv] : nbrs) {
        if (nu < 0 || nv < 0 || nu >= w || nv >= h) continue;
        const std::size_t q = static_cast<std::size_t>(nv) * w + nu;
        if (in[q] == 0 || label[q] >= 0) continue;
        if (std::abs(box.z[q] - z) > c.continuity_m + c.continuity_share * z) continue;
        label[q] = id;
        stack.push_back(q);
      }
    }
  }
  const auto best = std::max_element(score.begin(), score.end()) - score.begin();
  std::vector<std::uint8_t> mask(box.size(), 0);
  for (std::size_t p = 0; p < box.size(); ++p) mask[p] = label[p] == best ? 1 : 0;
  return mask;
}

}  // namespace

Status Validate(const DepthSegmenterConfig& c) {
  if (!(c.bin_m > 0.0) || !std::isfinite(c.bin_m)) return BadField("bin_m", c.bin_m);
  if (c.smoothing_bins < 0 || c.smoothing_bins > 20)
    return BadField("smoothing_bins", c.smoothing_bins);
  if (!(c.strong_mode_share > 0.0 && c.strong_mode_share <= 1.0))
    return BadField("strong_mode_share", c.strong_mode_share);
  if (!(c.band_share > 0.0 && c.band_share <= 1.0)) return BadField("band_share", c.band_share);
  if (!(c.continuity_m >= 0.0) || !std::isfinite(c.continuity_m))
    return BadField("continuity_m", c.continuity_m);
  if (!(c.continuity_share >= 0.0 && c.continuity_share < 1.0))
    return BadField("continuity_share", c.continuity_share);
  if (!std::isfinite(c.floor_clearance_m))
    return BadField("floor_clearance_m", c.floor_clearance_m);
  if (!(c.colour_tolerance >= 0.0) || !std::isfinite(c.colour_tolerance))
    return BadField("colour_tolerance", c.colour_tolerance);
  if (!(c.colour_band_margin_m >= 0.0) || !std::isfinite(c.colour_band_margin_m))
    return BadField("colour_band_margin_m", c.colour_band_margin_m);
  if (!(c.min_depth_margin_m >= 0.0)) return BadField("min_depth_margin_m", c.min_depth_margin_m);
  if (!(c.max_depth_margin_m >= 0.0)) return BadField("max_depth_margin_m", c.max_depth_margin_m);
  return OkStatus();
}

Result<std::unique_ptr<DepthModeSegmenter>> DepthModeSegmenter::Create(
    const DepthSegmenterConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  return std::make_unique<DepthModeSegmenter>(config);
}

Result<std::vector<std::uint8_t>> DepthModeSegmenter::Segment(const Observation& frame,
                                                              const Detection& detection) {
  RN_RETURN_IF_ERROR(CheckFrame(frame, detection));
  const BoxPixels box = GatherBox(frame, detection, config_);
  Result<Mode> mode = FindMode(box, config_);
  if (!mode) return WithContext(mode.error(), "segmenting '" + detection.category + "'");
  std::vector<std::uint8_t> mask =
      BestComponent(box, Candidates(box, *mode, config_), *mode, config_);
  if (std::find(mask.begin(), mask.end(), 1) == mask.end()) {
    return MakeError(ErrorCode::kNotFound, "segmenting '", detection.category,
                     "': no pixel of the depth mode matches its colour");
  }
  return mask;
}

Result<MaskSource> ParseMaskSource(std::string_view text) {
  const std::string t = ToLower(text);
  if (t == "gt") return MaskSource::kGroundTruth;
  if (t == "depth") return MaskSource::kDepth;
  return MakeError(ErrorCode::kInvalidArgument, "segmenter '", text, "' is not gt or depth");
}

std::string_view ToString(MaskSource source) {
  return source == MaskSource::kDepth ? "depth" : "gt";
}

}  // namespace reasonnavi::executor
