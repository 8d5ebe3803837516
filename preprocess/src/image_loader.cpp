// image_loader.cpp: raster floor plans (PNG, JPG, PGM, BMP, ...) -> FloorPlan.
//
// Grey level v = mean of the colour channels (as map_server does), inverted when `negate`.
// Automatic thresholds: if the histogram has a flat mid-grey spike (a narrow band holding at
// least 2% of the pixels, with darker and lighter pixels on both sides, as map_saver's 205 or
// PAL's 127), that band is unknown; Otsu's threshold on the remaining pixels splits dark walls
// from light free space. Pixels with alpha < 255 are unknown.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "loader_common.hpp"
#include "raster_thresholds.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"

namespace reasonnavi::preprocess {

namespace internal {

int OtsuThreshold(const std::array<std::int64_t, 256>& hist) {
  std::int64_t total = 0;
  double sum_all = 0.0;
  for (int v = 0; v < 256; ++v) {
    total += hist[static_cast<std::size_t>(v)];
    sum_all += static_cast<double>(v) * static_cast<double>(hist[static_cast<std::size_t>(v)]);
  }
  if (total == 0) return 127;
  std::array<double, 256> variance{};
  double w0 = 0.0, sum0 = 0.0, best = -1.0;
  for (int t = 0; t < 255; ++t) {
    const auto h = static_cast<double>(hist[static_cast<std::size_t>(t)]);
    w0 += h;
    sum0 += t * h;
    const double w1 = static_cast<double>(total) - w0;
    if (w0 <= 0.0 || w1 <= 0.0) {
      variance[static_cast<std::size_t>(t)] = -1.0;
      continue;
    }
    const double m0 = sum0 / w0, m1 = (sum_all - sum0) / w1;
    variance[static_cast<std::size_t>(t)] = w0 * w1 * (m0 - m1) * (m0 - m1);
    best = std::max(best, variance[static_cast<std::size_t>(t)]);
  }
  if (best < 0.0) return 127;  // One grey level only.
  // Ties (e.g. only pure black and pure white): the middle of the plateau of maxima.
  int first = -1, last = -1;
  for (int t = 0; t < 255; ++t) {
    if (variance[static_cast<std::size_t>(t)] >= best * (1.0 - 1e-9)) {
      if (first < 0) first = t;
      last = t;
    } else if (first >= 0) {
      break;
    }
  }
  return (first + last) / 2;
}

RasterThresholds ChooseThresholds(const std::array<std::int64_t, 256>& hist,
                                  std::optional<int> occupied, std::optional<int> free) {
  RasterThresholds out;
  std::int64_t total = 0;
  for (auto h : hist) total += h;
  auto sum = [&](int lo, int hi) {
    std::int64_t s = 0;
    for (int v = std::max(lo, 0); v <= std::min(hi, 255); ++v)
      s += hist[static_cast<std::size_t>(v)];
    return s;
  };
  // Flat mid-grey band: the strongest 5-level spike in [16, 239] that holds >= 2% of the
  // pixels, is isolated (neighbouring levels hold < 1/8 of it), and has darker and lighter
  // pixels on either side.
  std::int64_t best_mass = 0, best_peak = 0;
  for (int g = 16; g <= 239; ++g) {
    const std::int64_t mass = sum(g - 2, g + 2);
    const std::int64_t peak = hist[static_cast<std::size_t>(g)];
    if (mass * 50 < total || mass < best_mass || (mass == best_mass && peak <= best_peak)) {
      continue;
    }
    const std::int64_t around = sum(g - 6, g - 3) + sum(g + 3, g + 6);
    const std::int64_t darker = sum(0, g - 8);
    const std::int64_t lighter = sum(g + 8, 255);
    if (around * 8 > mass || darker * 2000 < total || darker == 0 || lighter * 200 < total) {
      continue;
    }
    best_mass = mass;
    best_peak = peak;
    out.band_lo = g - 2;
    out.band_hi = g + 2;
  }
  std::array<std::int64_t, 256> rest = hist;
  if (out.band_lo) {
    for (int v = *out.band_lo; v <= *out.band_hi; ++v) rest[static_cast<std::size_t>(v)] = 0;
  }
  out.otsu = OtsuThreshold(rest);
  int occ = out.otsu;
  int fre = out.otsu + 1;
  if (out.band_lo) {
    occ = std::min(occ, *out.band_lo - 1);
    fre = std::max(fre, *out.band_hi + 1);
  }
  if (occupied && free) {
    occ = *occupied;
    fre = *free;
  } else if (occupied) {
    occ = *occupied;
    fre = std::max(fre, occ + 1);
  } else if (free) {
    fre = *free;
    occ = std::min(occ, fre - 1);
  }
  out.occupied = occ;
  out.free = fre;
  return out;
}

}  // namespace internal

Status Validate(const ImageLoadConfig& config) {
  RN_RETURN_IF_ERROR(internal::CheckRange("ImageLoadConfig.resolution_m", config.resolution_m,
                                          internal::kMinResolution_m, internal::kMaxResolution_m,
                                          "m/px"));
  RN_RETURN_IF_ERROR(internal::CheckRange("ImageLoadConfig.origin.x", config.origin.x,
                                          -internal::kMaxCoordinate_m, internal::kMaxCoordinate_m,
                                          "m"));
  RN_RETURN_IF_ERROR(internal::CheckRange("ImageLoadConfig.origin.y", config.origin.y,
                                          -internal::kMaxCoordinate_m, internal::kMaxCoordinate_m,
                                          "m"));
  for (const auto& [name, value] : {std::pair{"free_threshold", config.free_threshold},
                                    std::pair{"occupied_threshold", config.occupied_threshold}}) {
    if (value && (*value < 0 || *value > 255)) {
      return MakeError(ErrorCode::kInvalidArgument, "ImageLoadConfig.", name,
                       " must be a grey level in 0..255, got ", *value);
    }
  }
  if (config.free_threshold && config.occupied_threshold &&
      *config.occupied_threshold >= *config.free_threshold) {
    return MakeError(ErrorCode::kInvalidArgument, "ImageLoadConfig.occupied_threshold (",
                     *config.occupied_threshold, ") must be below free_threshold (",
                     *config.free_threshold, ")");
  }
  if (config.free_threshold && *config.free_threshold == 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "ImageLoadConfig.free_threshold must be >= 1 (walls need a darker level)");
  }
  if (config.occupied_threshold && *config.occupied_threshold == 255) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "ImageLoadConfig.occupied_threshold must be <= 254 (free needs a lighter "
                     "level)");
  }
  if (config.max_pixels <= 0) {
    return MakeError(ErrorCode::kInvalidArgument, "ImageLoadConfig.max_pixels must be > 0, got ",
                     config.max_pixels);
  }
  return OkStatus();
}

namespace {

// The image as grey levels (colour channels averaged, rounded; alpha ignored), which pixels
// are opaque, and the histogram of the opaque ones.
struct GreyPixels {
  std::vector<std::uint8_t> grey;
  std::vector<bool> opaque;
  std::array<std::int64_t, 256> hist{};
};

GreyPixels ToGrey(const Image& image, bool negate) {
  const std::size_t n =
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  const auto channels = static_cast<std::size_t>(image.channels);
  const std::size_t colour = channels == 4 ? 3 : channels;
  GreyPixels out;
  out.grey.resize(n);
  out.opaque.assign(n, true);
  for (std::size_t i = 0; i < n; ++i) {
    unsigned s = 0;
    for (std::size_t c = 0; c < colour; ++c) s += image.pixels[i * channels + c];
    auto v = static_cast<std::uint8_t>((s + colour / 2) / colour);
    if (negate) v = static_cast<std::uint8_t>(255 - v);
    out.grey[i] = v;
    if (channels == 4 && image.pixels[i * 4 + 3] < 255) {
      out.opaque[i] = false;
      continue;
    }
    ++out.hist[v];
  }
  return out;
}

}  // namespace

Result<FloorPlan> LoadImageMap(const std::filesystem::path& path, const ImageLoadConfig& config) {
  const std::string where = "image map " + path.string();
  if (Status s = Validate(config); !s) return WithContext(std::move(s).error(), where);
  RN_ASSIGN_OR_RETURN(const Image image, ReadImageFile(path, config.max_pixels));

  const std::size_t n =
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  const GreyPixels pixels = ToGrey(image, config.negate);
  const internal::RasterThresholds th =
      internal::ChooseThresholds(pixels.hist, config.occupied_threshold, config.free_threshold);

  OccupancyGrid grid{.frame = GridFrame{.rows = image.height,
                                        .cols = image.width,
                                        .resolution_m = config.resolution_m,
                                        .origin = config.origin},
                     .cells = std::vector<CellState>(n, CellState::kUnknown)};
  for (std::size_t i = 0; i < n; ++i) {
    if (!pixels.opaque[i]) continue;
    if (pixels.grey[i] <= th.occupied)
      grid.cells[i] = CellState::kOccupied;
    else if (pixels.grey[i] >= th.free)
      grid.cells[i] = CellState::kFree;
  }
  RN_ASSIGN_OR_RETURN(FloorPlan plan,
                      internal::RasterFloorPlan(MapSourceKind::kImage, path.string(),
                                                std::move(grid), internal::ToRgb(image), where));

  std::string notes = "raster " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                      " px at " + std::to_string(config.resolution_m) +
                      " m/px; grey <= " + std::to_string(th.occupied) +
                      " is a wall, >= " + std::to_string(th.free) + " is free";
  if (config.occupied_threshold || config.free_threshold) {
    notes += " (thresholds partly or fully given)";
  } else {
    notes += " (Otsu threshold " + std::to_string(th.otsu);
    if (th.band_lo) {
      notes += "; flat mid-grey band " + std::to_string(*th.band_lo) + ".." +
               std::to_string(*th.band_hi) + " read as unknown";
    }
    notes += ")";
  }
  if (config.negate) notes += "; negated";
  notes += "; " + internal::DescribeCounts(internal::CountCells(plan.grid));
  plan.notes = std::move(notes);
  return plan;
}

}  // namespace reasonnavi::preprocess
