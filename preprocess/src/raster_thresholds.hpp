// raster_thresholds.hpp (private): automatic grey-level thresholds for raster floor plans.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

namespace reasonnavi::preprocess::internal {

// Otsu (IEEE Trans. SMC 9(1), 1979) on a 256-bin histogram: the t maximising the
// between-class variance of {<= t} and {> t}; ties resolve to the middle of the plateau.
int OtsuThreshold(const std::array<std::int64_t, 256>& hist);

struct RasterThresholds {
  int occupied = 127;  // v <= occupied: wall.
  int free = 128;      // v >= free: free; in between: unknown.
  int otsu = 127;
  std::optional<int> band_lo;  // The flat mid-grey band read as unknown, if one was found.
  std::optional<int> band_hi;
};

// Given thresholds win; missing ones come from the histogram (see image_loader.cpp).
RasterThresholds ChooseThresholds(const std::array<std::int64_t, 256>& hist,
                                  std::optional<int> occupied, std::optional<int> free);

}  // namespace reasonnavi::preprocess::internal
