// Back-projection of a detection into the world frame, private to the executor: the one place a
// detection's position is computed (the navigator's verification, GoalMatcher's room and
// neighbour checks, SeenObjects). Frames as in camera_geometry.hpp.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"

namespace reasonnavi::executor {

struct BackProjectionParams {
  double min_depth_margin_m = 1e-4;  // Depth within this above min_depth is ignored [m].
  double max_depth_margin_m = 1e-3;  // Depth within this below max_depth is ignored [m].
  int min_pixels = 10;               // Fewer valid pixels: no sighting.
  // Pixels sampled on a regular grid, about this many per box; 0: every pixel.
  std::size_t max_samples = 0;
  int surface_points = 0;  // About this many valid pixels kept as the surface; 0: none.
};

// A detection back-projected to the world frame.
struct Sighting {
  Point2 centroid;              // Per-axis median of the valid masked depth pixels [m].
  std::vector<Point2> surface;  // Every n-th of those pixels, n = valid / surface_points [m].
  float score = 0.0f;           // The detection's.
};

// The detection's masked depth pixels (its box's without a mask of the box's size) with a
// depth inside the camera's range, back-projected with the observation's pose and intrinsics.
// nullopt with fewer than params.min_pixels of them, an empty box or unusable depth/intrinsics.
std::optional<Sighting> BackProjectDetection(const Detection& det, const Observation& obs,
                                             const BackProjectionParams& params);

}  // namespace reasonnavi::executor
