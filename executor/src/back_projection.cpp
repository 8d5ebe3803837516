// A detection's masked depth pixels in the world frame (back_projection.hpp).
#include "back_projection.hpp"

#include <algorithm>
#include <cmath>

#include "camera_geometry.hpp"

namespace reasonnavi::executor {
namespace {

// The median of `x` (reorders it).
double Median(std::vector<double>& x) {
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
  return x[x.size() / 2];
}

}  // namespace

std::optional<Sighting> BackProjectDetection(const Detection& det, const Observation& obs,
                                             const BackProjectionParams& params) {
  const CameraIntrinsics& k = obs.intrinsics;
  const DepthImage& d = obs.depth;
  const int w = det.x1 - det.x0;
  const int h = det.y1 - det.y0;
  if (w <= 0 || h <= 0 || d.width <= 0 || !(k.fx > 0.0) || !(k.fy > 0.0) ||
      d.depth_m.size() != static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height)) {
    return std::nullopt;
  }
  const auto area = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const bool has_mask = det.mask.size() == area;
  int stride = 1;
  if (params.max_samples > 0) {
    const double ratio = static_cast<double>(area) / static_cast<double>(params.max_samples);
    stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(ratio))));
  }
  const Eigen::Isometry2d base_to_world = BaseToWorld(obs.pose);
  const Eigen::Isometry3d camera_to_base = CameraToBase(k);
  std::vector<double> xs, ys;
  for (int v = std::max(0, det.y0); v < std::min(d.height, det.y1); v += stride) {
    for (int u = std::max(0, det.x0); u < std::min(d.width, det.x1); u += stride) {
      if (has_mask && det.mask[static_cast<std::size_t>(v - det.y0) * w + (u - det.x0)] == 0)
        continue;
      const double z = d.depth_m[static_cast<std::size_t>(v) * d.width + u];
      if (!std::isfinite(z) || z <= k.min_depth_m + params.min_depth_margin_m ||
          z >= k.max_depth_m - params.max_depth_margin_m)
        continue;
      const Eigen::Vector2d world =
          base_to_world * (camera_to_base * BackProjectPixel(k, u, v, z)).head<2>();
      xs.push_back(world.x());
      ys.push_back(world.y());
    }
  }
  if (static_cast<int>(xs.size()) < params.min_pixels) return std::nullopt;
  Sighting out;
  out.score = det.score;
  if (params.surface_points > 0) {
    const std::size_t n =
        std::max<std::size_t>(1, xs.size() / static_cast<std::size_t>(params.surface_points));
    for (std::size_t i = 0; i < xs.size(); i += n) out.surface.push_back({xs[i], ys[i]});
  }
  // Per-axis median: robust to background pixels leaking into the mask.
  out.centroid = {Median(xs), Median(ys)};
  return out;
}

}  // namespace reasonnavi::executor
