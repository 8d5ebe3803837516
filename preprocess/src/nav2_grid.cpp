// Free-space queries for the Nav2 exports; see nav2_grid.hpp.
#include "nav2_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <utility>

#include "reasonnavi/core/grid_traversal.hpp"

namespace reasonnavi::preprocess::internal {

FreeSpace::FreeSpace(const SiteMap& site, std::vector<int> labels) : site_(site) {
  const GridFrame& frame = site.plan.grid.frame;
  cv::Mat usable(frame.rows, frame.cols, CV_8U, cv::Scalar(0));
  const bool labelled = site.room_labels.rows == frame.rows && site.room_labels.cols == frame.cols;
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      const Cell cell{.row = r, .col = c};
      const bool ok =
          site.plan.grid.IsFree(cell) && labelled &&
          std::find(labels.begin(), labels.end(), site.room_labels.at(cell)) != labels.end();
      usable.at<std::uint8_t>(r, c) = ok ? 255 : 0;
    }
  }
  // Pad by one unusable cell so the map border counts as a wall.
  cv::Mat padded;
  cv::copyMakeBorder(usable, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat dist;
  cv::distanceTransform(padded, dist, cv::DIST_L2, cv::DIST_MASK_5);
  clearance_m_.assign(frame.size(), 0.0F);
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      // distanceTransform measures to the nearest zero pixel's centre; the wall's face is half a
      // cell nearer.
      const float d = dist.at<float>(r + 1, c + 1);
      clearance_m_[frame.Index({.row = r, .col = c})] =
          d > 0 ? static_cast<float>((d - 0.5) * frame.resolution_m) : 0.0F;
    }
  }
}

bool FreeSpace::Usable(Cell cell) const {
  return site_.plan.grid.frame.Contains(cell) &&
         clearance_m_[site_.plan.grid.frame.Index(cell)] > 0.0F;
}

double FreeSpace::Clearance(Cell cell) const {
  return Usable(cell) ? clearance_m_[site_.plan.grid.frame.Index(cell)] : 0.0;
}

bool FreeSpace::Clear(Point2 a, Point2 b, double min_clearance_m) const {
  return TraverseSegment(site_.plan.grid.frame, a, b, [&](const CellSpan& span) {
    return Usable(span.cell) && Clearance(span.cell) >= min_clearance_m;
  });
}

std::optional<Cell> FreeSpace::Nearest(Point2 p, double radius_m) const {
  const GridFrame& frame = site_.plan.grid.frame;
  const Cell centre = frame.WorldToCellUnchecked(p);
  if (Usable(centre)) return centre;
  const int reach = static_cast<int>(std::ceil(radius_m / frame.resolution_m));
  std::optional<Cell> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int dr = -reach; dr <= reach; ++dr) {
    for (int dc = -reach; dc <= reach; ++dc) {
      const Cell c{.row = centre.row + dr, .col = centre.col + dc};
      const double d = Distance(frame.CellCenter(c), p);
      if (d <= radius_m && d < best_d && Usable(c)) {
        best = c;
        best_d = d;
      }
    }
  }
  return best;
}

std::vector<Cell> FreeSpace::Path(Cell from, Cell to, double wanted_clearance_m) const {
  const GridFrame& frame = site_.plan.grid.frame;
  if (!Usable(from) || !Usable(to)) return {};
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<double> cost(frame.size(), std::numeric_limits<double>::infinity());
  std::vector<std::size_t> parent(frame.size(), kNone);
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[frame.Index(from)] = 0.0;
  open.emplace(0.0, frame.Index(from));
  const std::size_t goal = frame.Index(to);
  const auto cols = static_cast<std::size_t>(frame.cols);
  while (!open.empty()) {
    const auto [g, i] = open.top();
    open.pop();
    if (i == goal) break;
    if (g > cost[i]) continue;
    const Cell c{.row = static_cast<int>(i / cols), .col = static_cast<int>(i % cols)};
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const Cell n{.row = c.row + dr, .col = c.col + dc};
        if ((dr == 0 && dc == 0) || !Usable(n)) continue;
        // A diagonal step needs both side cells, so a path never squeezes between two walls.
        if (dr != 0 && dc != 0 &&
            (!Usable({.row = c.row + dr, .col = c.col}) ||
             !Usable({.row = c.row, .col = c.col + dc}))) {
          continue;
        }
        const double shortfall = std::max(0.0, wanted_clearance_m - Clearance(n));
        const double step = (dr != 0 && dc != 0 ? std::sqrt(2.0) : 1.0) *
                            (1.0 + 20.0 * shortfall / std::max(wanted_clearance_m, 1e-9));
        const std::size_t k = frame.Index(n);
        if (g + step < cost[k]) {
          cost[k] = g + step;
          parent[k] = i;
          open.emplace(cost[k], k);
        }
      }
    }
  }
  if (goal != frame.Index(from) && parent[goal] == kNone) return {};
  std::vector<Cell> path;
  for (std::size_t i = goal;; i = parent[i]) {
    path.push_back({.row = static_cast<int>(i / cols), .col = static_cast<int>(i % cols)});
    if (i == frame.Index(from)) break;
  }
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace reasonnavi::preprocess::internal
