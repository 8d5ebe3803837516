// loader_common.cpp: see loader_common.hpp.
#include "loader_common.hpp"

#include <array>
#include <cstdio>
#include <utility>

#include "reasonnavi/preprocess/image_io.hpp"

namespace reasonnavi::preprocess::internal {

std::string Short(double value) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.6g", value);
  return text.data();
}

Status CheckRange(std::string_view field, double value, double lo, double hi,
                  std::string_view unit) {
  if (value >= lo && value <= hi) return OkStatus();  // False for NaN.
  return MakeError(ErrorCode::kInvalidArgument, std::string(field), " must be in [", Short(lo),
                   ", ", Short(hi), "] ", std::string(unit), ", got ", Short(value));
}

Status CheckPlausibleFrame(const GridFrame& frame, std::string_view where) {
  const std::string prefix = std::string(where) + ": ";
  RN_RETURN_IF_ERROR(CheckRange(prefix + "resolution", frame.resolution_m, kMinResolution_m,
                                kMaxResolution_m, "m/cell"));
  RN_RETURN_IF_ERROR(
      CheckRange(prefix + "origin x", frame.origin.x, -kMaxCoordinate_m, kMaxCoordinate_m, "m"));
  return CheckRange(prefix + "origin y", frame.origin.y, -kMaxCoordinate_m, kMaxCoordinate_m, "m");
}

CellCounts CountCells(const OccupancyGrid& grid) {
  CellCounts counts;
  for (const CellState s : grid.cells) {
    if (s == CellState::kFree) ++counts.free;
    if (s == CellState::kOccupied) ++counts.occupied;
    if (s == CellState::kUnknown) ++counts.unknown;
  }
  return counts;
}

std::string DescribeCounts(const CellCounts& counts) {
  return std::to_string(counts.free) + " free, " + std::to_string(counts.occupied) + " occupied, " +
         std::to_string(counts.unknown) + " unknown cells";
}

Status CheckUsableGrid(const OccupancyGrid& grid, std::string_view source) {
  const CellCounts counts = CountCells(grid);
  if (counts.free == 0) {
    return MakeError(ErrorCode::kInvalidArgument, std::string(source),
                     ": the map has no free cells (", DescribeCounts(counts),
                     "): nothing to navigate; check the thresholds, negate or the wall layers");
  }
  if (counts.occupied == 0) {
    return MakeError(ErrorCode::kInvalidArgument, std::string(source),
                     ": the map has no occupied cells (", DescribeCounts(counts),
                     "): no walls, so no rooms; check the thresholds or negate");
  }
  return OkStatus();
}

Image ToRgb(const Image& image) {
  if (image.channels == 3) return image;
  Image rgb{.width = image.width, .height = image.height, .channels = 3};
  rgb.pixels.resize(rgb.size_bytes());
  const std::size_t n =
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  for (std::size_t i = 0; i < n; ++i) {
    if (image.channels == 1) {
      rgb.pixels[3 * i] = rgb.pixels[3 * i + 1] = rgb.pixels[3 * i + 2] = image.pixels[i];
    } else {  // RGBA over white.
      const unsigned a = image.pixels[4 * i + 3];
      for (int c = 0; c < 3; ++c) {
        const unsigned v = image.pixels[4 * i + static_cast<std::size_t>(c)];
        rgb.pixels[3 * i + static_cast<std::size_t>(c)] =
            static_cast<std::uint8_t>((v * a + 255u * (255u - a) + 127u) / 255u);
      }
    }
  }
  return rgb;
}

namespace {

FloorPlan PlanOf(MapSourceKind kind, std::string source_path, OccupancyGrid grid,
                 EncodedImage shown_png) {
  FloorPlan plan;
  plan.source_kind = kind;
  plan.source_path = std::move(source_path);
  plan.grid = std::move(grid);
  plan.plan_pixel_to_world = plan.grid.frame.ImageToWorldTransform();
  plan.plan_png = std::move(shown_png);
  return plan;
}

}  // namespace

Result<FloorPlan> RasterFloorPlan(MapSourceKind kind, std::string source_path, OccupancyGrid grid,
                                  const Image& shown, std::string_view where) {
  RN_RETURN_IF_ERROR(CheckUsableGrid(grid, where));
  Result<EncodedImage> png = EncodePng(shown);
  if (!png) return WithContext(std::move(png).error(), where);
  return PlanOf(kind, std::move(source_path), std::move(grid), std::move(*png));
}

Result<FloorPlan> RasterFloorPlan(MapSourceKind kind, std::string source_path, OccupancyGrid grid,
                                  Result<EncodedImage> shown_png, std::string_view where) {
  RN_RETURN_IF_ERROR(CheckUsableGrid(grid, where));
  if (!shown_png) return WithContext(std::move(shown_png).error(), where);
  return PlanOf(kind, std::move(source_path), std::move(grid), std::move(*shown_png));
}

}  // namespace reasonnavi::preprocess::internal
