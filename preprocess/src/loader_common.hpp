// loader_common.hpp (private): checks and conversions shared by the map loaders.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::preprocess::internal {

// Plausible ranges of a floor plan's numbers. A cell is 1 mm to 5 m; a world coordinate is within
// 10,000 km of zero (UTM northings fit; beyond it geometry loses the precision CGAL needs).
inline constexpr double kMinResolution_m = 1e-3;
inline constexpr double kMaxResolution_m = 5.0;
inline constexpr double kMaxCoordinate_m = 1e7;

// A number for a message: "%.6g" ("1e+300", "0.05", "nan").
std::string Short(double value);

// kInvalidArgument "<field> must be in [lo, hi] <unit>, got <value>" unless lo <= value <= hi
// (NaN and infinities fail).
Status CheckRange(std::string_view field, double value, double lo, double hi,
                  std::string_view unit);

// kInvalidArgument naming `where` unless the frame's resolution and origin are in the ranges
// above.
Status CheckPlausibleFrame(const GridFrame& frame, std::string_view where);

struct CellCounts {
  std::int64_t free = 0;
  std::int64_t occupied = 0;
  std::int64_t unknown = 0;
};

CellCounts CountCells(const OccupancyGrid& grid);

// kInvalidArgument naming `source` if the grid has no free or no occupied cell: such a map
// cannot be segmented into rooms or navigated.
Status CheckUsableGrid(const OccupancyGrid& grid, std::string_view source);

// "1234 free, 56 occupied, 7 unknown cells".
std::string DescribeCounts(const CellCounts& counts);

// An opaque RGB copy of `image` (grey replicated, alpha composited over white).
Image ToRgb(const Image& image);

// The floor plan of a raster map: `grid`, `shown` (what a person sees, grid-sized) as PNG, and
// pixel-to-world from the grid's frame. Errors: those of CheckUsableGrid and EncodePng, naming
// `where`.
Result<FloorPlan> RasterFloorPlan(MapSourceKind kind, std::string source_path, OccupancyGrid grid,
                                  const Image& shown, std::string_view where);

// RasterFloorPlan with `shown` already encoded, or the error of encoding it (a loader may encode
// it while it decodes the grid).
Result<FloorPlan> RasterFloorPlan(MapSourceKind kind, std::string source_path, OccupancyGrid grid,
                                  Result<EncodedImage> shown_png, std::string_view where);

}  // namespace reasonnavi::preprocess::internal
