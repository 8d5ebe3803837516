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

}  // namespace reasonnavi::preprocess::internal
