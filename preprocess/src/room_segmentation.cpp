// Room segmentation (docs/design.md §3.2) with two methods.
//
// kPaper follows the paper's description step by step (see the header). kAdaptive keeps the
// distance-transform + watershed skeleton but replaces the single global Otsu threshold by
// seeds that adapt to the map: a priority flood of the Euclidean distance transform (EDT) from
// its maxima downwards (a watershed of -EDT computed with union-find over the component tree of
// its superlevel sets). When two flooded basins meet at a saddle of clearance t, they stay
// separate only if the neck is door-like (2t at most max_door_width_m) and both basins are
// significant rooms (their peak clearance rises clearly above t and reaches a room-like
// clearance); otherwise they merge. This is the persistence (topological prominence) of the
// EDT maxima used as a seed criterion, the hierarchical-seed idea of the reference doc §6; see
// also Bormann et al., ICRA 2016 (distance segmentation sweeps one threshold per map instead).
// Small isolated obstacles (furniture, pillars) are ignored for the seed decision, so a gap
// between a table and a wall is not taken for a door. A final pass merges rooms below
// min_room_area_m2 into the neighbour with the best shared-boundary / centroid score.

#include "reasonnavi/preprocess/room_segmentation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "obstacle_pieces.hpp"

namespace reasonnavi::preprocess {
namespace {

using Index = std::int32_t;
static_assert(std::is_same_v<std::vector<Index>, decltype(LabelImage::data)>);

// ---------------------------------------------------------------------------------------------
// Small helpers on row-major label buffers.

struct Neighbours4 {
  int rows;
  int cols;
  // Calls f(neighbour index) for the 4-neighbours of (r, c) inside the grid.
  template <typename F>
  void ForEach(int r, int c, F&& f) const {
    const Index i = r * cols + c;
    if (r > 0) f(i - cols);
    if (r + 1 < rows) f(i + cols);
    if (c > 0) f(i - 1);
    if (c + 1 < cols) f(i + 1);
  }
};

// Row-major index of cell (r, c) in a grid `cols` wide.
std::size_t CellAt(int r, int c, int cols) {
  return static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c);
}

int CellsFor(double metres, double resolution_m) {
  return static_cast<int>(std::lround(metres / resolution_m));
}

cv::Mat Disk(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

// Free cells of the grid as a CV_8U mask (255 free, 0 otherwise).
cv::Mat FreeMask(const OccupancyGrid& grid) {
  const cv::Mat cells(grid.frame.rows, grid.frame.cols, CV_8U,
                      const_cast<CellState*>(grid.cells.data()));
  cv::Mat free;
  cv::compare(cells, static_cast<double>(CellState::kFree), free, cv::CMP_EQ);
  return free;
}

// Removes 8-connected free components smaller than min_cells (they stay unlabelled).
cv::Mat DropSpecks(const cv::Mat& free, int min_cells) {
  if (min_cells <= 1) return free.clone();
  cv::Mat cc;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(free, cc, stats, centroids, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
  for (int k = 1; k < n; ++k)
    keep[static_cast<std::size_t>(k)] = stats.at<int>(k, cv::CC_STAT_AREA) >= min_cells;
  cv::Mat out(free.size(), CV_8U, cv::Scalar(0));
  for (int r = 0; r < free.rows; ++r) {
    const int* cr = cc.ptr<int>(r);
    auto* o = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < free.cols; ++c) {
      if (keep[static_cast<std::size_t>(cr[c])]) o[c] = 255;
    }
  }
  return out;
}

// Free space after a morphological close of the wall mask: one-cell gaps in walls are shut.
// (A close of the walls is an opening of the free space; outside the map counts as wall.)
cv::Mat CloseWalls(const cv::Mat& free, int radius) {
  if (radius <= 0) return free.clone();
  cv::Mat out;
  cv::morphologyEx(free, out, cv::MORPH_OPEN, Disk(radius), cv::Point(-1, -1), 1,
                   cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

// Assigns every cell of `free` that has no label (0) to the label that reaches it first in a
// breadth-first flood (4-connected) from the labelled cells, in deterministic order.
void FillUnlabelled(const cv::Mat& free, std::vector<Index>& labels, int rows, int cols) {
  std::vector<Index> frontier;
  const Neighbours4 nb{rows, cols};
  const std::uint8_t* f = free.ptr<std::uint8_t>(0);
  for (Index i = 0; i < rows * cols; ++i) {
    if (labels[static_cast<std::size_t>(i)] <= 0) continue;
    bool border = false;
    nb.ForEach(i / cols, i % cols, [&](Index j) {
      border = border || (f[j] != 0 && labels[static_cast<std::size_t>(j)] == 0);
    });
    if (border) frontier.push_back(i);
  }
  std::vector<Index> next;
  while (!frontier.empty()) {
    next.clear();
    for (Index i : frontier) {
      const Index lab = labels[static_cast<std::size_t>(i)];
      nb.ForEach(i / cols, i % cols, [&](Index j) {
        if (f[j] != 0 && labels[static_cast<std::size_t>(j)] == 0) {
          labels[static_cast<std::size_t>(j)] = lab;
          next.push_back(j);
        }
      });
    }
    std::swap(frontier, next);
  }
  // Free components that no label reached become rooms of their own.
  Index next_label = 0;
  for (Index v : labels) next_label = std::max(next_label, v);
  for (Index s = 0; s < rows * cols; ++s) {
    if (f[s] == 0 || labels[static_cast<std::size_t>(s)] != 0) continue;
    ++next_label;
    labels[static_cast<std::size_t>(s)] = next_label;
    std::vector<Index> stack{s};
    while (!stack.empty()) {
      const Index i = stack.back();
      stack.pop_back();
      nb.ForEach(i / cols, i % cols, [&](Index j) {
        if (f[j] != 0 && labels[static_cast<std::size_t>(j)] == 0) {
          labels[static_cast<std::size_t>(j)] = next_label;
          stack.push_back(j);
        }
      });
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Region statistics and the small-room merge shared by both methods.

struct RegionStats {
  std::int64_t area = 0;
  double sum_r = 0.0;
  double sum_c = 0.0;
};

// Calls visit(pair, u, v) for every cell edge between 4-adjacent cells with different non-zero
// labels, in row-major order (right neighbour before lower one): pair = (min, max) label, (u, v)
// the edge midpoint in image coordinates (u = col, v = row, cell corners at integers).
template <typename Visit>
void ForEachLabelBoundary(const std::vector<Index>& labels, int rows, int cols, Visit&& visit) {
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Index a = labels[CellAt(r, c, cols)];
      if (a == 0) continue;
      if (c + 1 < cols) {
        const Index b = labels[CellAt(r, c + 1, cols)];
        if (b != 0 && b != a) visit(std::pair{std::min(a, b), std::max(a, b)}, c + 1.0, r + 0.5);
      }
      if (r + 1 < rows) {
        const Index b = labels[CellAt(r + 1, c, cols)];
        if (b != 0 && b != a) visit(std::pair{std::min(a, b), std::max(a, b)}, c + 0.5, r + 1.0);
      }
    }
  }
}

// Shared boundary (4-adjacent cell pairs with different non-zero labels), per ordered pair.
std::map<std::pair<Index, Index>, std::int64_t> SharedBoundaries(const std::vector<Index>& labels,
                                                                 int rows, int cols) {
  std::map<std::pair<Index, Index>, std::int64_t> shared;
  ForEachLabelBoundary(labels, rows, cols,
                       [&](std::pair<Index, Index> pair, double, double) { ++shared[pair]; });
  return shared;
}

std::vector<RegionStats> ComputeRegionStats(const std::vector<Index>& labels, int rows, int cols,
                                            Index max_label) {
  std::vector<RegionStats> stats(static_cast<std::size_t>(max_label) + 1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Index a = labels[CellAt(r, c, cols)];
      if (a == 0) continue;
      auto& s = stats[static_cast<std::size_t>(a)];
      ++s.area;
      s.sum_r += r;
      s.sum_c += c;
    }
  }
  return stats;
}

// Per label: neighbour label -> shared boundary [cell edges].
using RegionAdjacency = std::vector<std::map<Index, std::int64_t>>;

RegionAdjacency BuildRegionAdjacency(const std::vector<Index>& labels, int rows, int cols,
                                     Index max_label) {
  RegionAdjacency adj(static_cast<std::size_t>(max_label) + 1);
  for (const auto& [pair, len] : SharedBoundaries(labels, rows, cols)) {
    adj[static_cast<std::size_t>(pair.first)][pair.second] += len;
    adj[static_cast<std::size_t>(pair.second)][pair.first] += len;
  }
  return adj;
}

// Smallest region below min_cells that has a neighbour (ties: lower label), or 0.
Index SmallestMergeable(const std::vector<RegionStats>& stats, const RegionAdjacency& adj,
                        std::int64_t min_cells) {
  Index victim = 0;
  for (Index a = 1; a < static_cast<Index>(stats.size()); ++a) {
    const auto& s = stats[static_cast<std::size_t>(a)];
    if (s.area == 0 || s.area >= min_cells || adj[static_cast<std::size_t>(a)].empty()) continue;
    if (victim == 0 || s.area < stats[static_cast<std::size_t>(victim)].area) victim = a;
  }
  return victim;
}

// The neighbour with the largest shared_boundary / (1 + centroid distance in cells).
Index BestMergeTarget(const std::vector<RegionStats>& stats, const RegionAdjacency& adj,
                      Index victim) {
  const auto& vs = stats[static_cast<std::size_t>(victim)];
  const double vr = vs.sum_r / static_cast<double>(vs.area);
  const double vc = vs.sum_c / static_cast<double>(vs.area);
  Index best = 0;
  double best_score = -1.0;
  for (const auto& [b, len] : adj[static_cast<std::size_t>(victim)]) {
    const auto& bs = stats[static_cast<std::size_t>(b)];
    const double dr = bs.sum_r / static_cast<double>(bs.area) - vr;
    const double dc = bs.sum_c / static_cast<double>(bs.area) - vc;
    const double score = static_cast<double>(len) / (1.0 + std::sqrt(dr * dr + dc * dc));
    if (score > best_score) {
      best_score = score;
      best = b;
    }
  }
  return best;
}

struct RegionMerges {
  std::vector<Index> parent;       // Per label: the region it was merged into (itself if none).
  std::vector<RegionStats> stats;  // After the merges: zero for merged regions.
};

// Merges small regions, smallest first, until none below min_cells has a neighbour.
RegionMerges MergeRegionsBySize(std::vector<RegionStats> stats, RegionAdjacency adj,
                                std::int64_t min_cells) {
  std::vector<Index> parent(stats.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (Index victim = SmallestMergeable(stats, adj, min_cells); victim != 0;
       victim = SmallestMergeable(stats, adj, min_cells)) {
    const Index best = BestMergeTarget(stats, adj, victim);
    const auto& vs = stats[static_cast<std::size_t>(victim)];
    auto& bs = stats[static_cast<std::size_t>(best)];
    bs.area += vs.area;
    bs.sum_r += vs.sum_r;
    bs.sum_c += vs.sum_c;
    stats[static_cast<std::size_t>(victim)] = RegionStats{};
    parent[static_cast<std::size_t>(victim)] = best;
    for (const auto& [b, len] : adj[static_cast<std::size_t>(victim)]) {
      adj[static_cast<std::size_t>(b)].erase(victim);
      if (b == best) continue;
      adj[static_cast<std::size_t>(b)][best] += len;
      adj[static_cast<std::size_t>(best)][b] += len;
    }
    adj[static_cast<std::size_t>(victim)].clear();
  }
  return {.parent = std::move(parent), .stats = std::move(stats)};
}

// Regions still below the limit have no neighbour: isolated free islands. Those with more
// unknown than wall cells on their border (SLAM speckle, free specks seen through windows, scan
// noise outside the building) become 0; small rooms enclosed by walls (a closet behind a closed
// door) stay rooms. The largest region is always kept (a small map still gets a room).
std::vector<Index> DropOpenIslands(std::vector<Index> labels, const std::vector<CellState>& cells,
                                   int rows, int cols, const std::vector<RegionStats>& stats,
                                   std::int64_t min_cells) {
  const auto max_label = static_cast<Index>(stats.size()) - 1;
  Index largest = 0;
  for (Index a = 1; a <= max_label; ++a) {
    if (stats[static_cast<std::size_t>(a)].area > stats[static_cast<std::size_t>(largest)].area) {
      largest = a;
    }
  }
  std::vector<std::int64_t> unknown_border(stats.size(), 0);
  std::vector<std::int64_t> wall_border(stats.size(), 0);
  const Neighbours4 nb{rows, cols};
  for (Index i = 0; i < rows * cols; ++i) {
    const Index a = labels[static_cast<std::size_t>(i)];
    if (a == 0) continue;
    if (stats[static_cast<std::size_t>(a)].area >= min_cells || a == largest) continue;
    nb.ForEach(i / cols, i % cols, [&](Index j) {
      const CellState s = cells[static_cast<std::size_t>(j)];
      if (s == CellState::kUnknown) ++unknown_border[static_cast<std::size_t>(a)];
      if (s == CellState::kOccupied) ++wall_border[static_cast<std::size_t>(a)];
    });
  }
  std::vector<std::uint8_t> drop(stats.size(), 0);
  for (Index a = 1; a <= max_label; ++a) {
    drop[static_cast<std::size_t>(a)] =
        unknown_border[static_cast<std::size_t>(a)] > wall_border[static_cast<std::size_t>(a)];
  }
  for (Index& v : labels) {
    if (v != 0 && drop[static_cast<std::size_t>(v)]) v = 0;
  }
  return labels;
}

// Merges regions with fewer than min_cells cells into the neighbour with the largest
// shared_boundary / (1 + centroid distance in cells), smallest region first. A region that is
// still below min_cells with no neighbour left becomes 0 when more of its border cells are
// unknown than walls, i.e. it is not a walled room (unless it is the largest region). `cells` is
// the grid, row-major. Labels stay in 1..max; some become unused.
std::vector<Index> MergeSmallRegions(std::vector<Index> labels, const std::vector<CellState>& cells,
                                     int rows, int cols, std::int64_t min_cells) {
  Index max_label = 0;
  for (Index v : labels) max_label = std::max(max_label, v);
  if (max_label < 1) return labels;
  const RegionMerges merges =
      MergeRegionsBySize(ComputeRegionStats(labels, rows, cols, max_label),
                         BuildRegionAdjacency(labels, rows, cols, max_label), min_cells);
  auto root = [&merges](Index a) {
    while (merges.parent[static_cast<std::size_t>(a)] != a) {
      a = merges.parent[static_cast<std::size_t>(a)];
    }
    return a;
  };
  for (Index& v : labels) {
    if (v != 0) v = root(v);
  }
  return DropOpenIslands(std::move(labels), cells, rows, cols, merges.stats, min_cells);
}

// Renumbers labels 1..K in order of their first cell in row-major order.
int Renumber(std::vector<Index>& labels) {
  Index max_label = 0;
  for (Index v : labels) max_label = std::max(max_label, v);
  std::vector<Index> remap(static_cast<std::size_t>(max_label) + 1, 0);
  Index next = 0;
  for (Index& v : labels) {
    if (v == 0) continue;
    Index& m = remap[static_cast<std::size_t>(v)];
    if (m == 0) m = ++next;
    v = m;
  }
  return next;
}

// Door segments: each 4-connected cluster of boundary cell edges between two rooms whose extent
// is at most max_len_cells becomes one segment (principal axis of the edge midpoints).
std::vector<Segment2> FindDoors(const std::vector<Index>& labels, const GridFrame& frame,
                                double max_len_cells) {
  const int rows = frame.rows;
  const int cols = frame.cols;
  // Boundary points in image coordinates (u = col, v = row, corners at integers), per pair.
  struct Edge {
    double u;
    double v;
  };
  std::map<std::pair<Index, Index>, std::vector<Edge>> edges;
  ForEachLabelBoundary(labels, rows, cols, [&](std::pair<Index, Index> pair, double u, double v) {
    edges[pair].push_back({u, v});
  });
  std::vector<Segment2> doors;
  for (const auto& [pair, pts] : edges) {
    // Cluster edge midpoints that lie within 1.5 cells of each other.
    const std::size_t n = pts.size();
    std::vector<int> cluster(n, -1);
    int clusters = 0;
    for (std::size_t s = 0; s < n; ++s) {
      if (cluster[s] >= 0) continue;
      cluster[s] = clusters;
      std::vector<std::size_t> stack{s};
      while (!stack.empty()) {
        const std::size_t i = stack.back();
        stack.pop_back();
        for (std::size_t j = 0; j < n; ++j) {
          if (cluster[j] >= 0) continue;
          if (std::abs(pts[i].u - pts[j].u) <= 1.01 && std::abs(pts[i].v - pts[j].v) <= 1.01) {
            cluster[j] = clusters;
            stack.push_back(j);
          }
        }
      }
      ++clusters;
    }
    for (int k = 0; k < clusters; ++k) {
      double mu = 0.0;
      double mv = 0.0;
      int count = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (cluster[i] != k) continue;
        mu += pts[i].u;
        mv += pts[i].v;
        ++count;
      }
      mu /= count;
      mv /= count;
      double suu = 0.0;
      double svv = 0.0;
      double suv = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        if (cluster[i] != k) continue;
        suu += (pts[i].u - mu) * (pts[i].u - mu);
        svv += (pts[i].v - mv) * (pts[i].v - mv);
        suv += (pts[i].u - mu) * (pts[i].v - mv);
      }
      const double angle = 0.5 * std::atan2(2.0 * suv, suu - svv);
      const double du = std::cos(angle);
      const double dv = std::sin(angle);
      double lo = std::numeric_limits<double>::max();
      double hi = std::numeric_limits<double>::lowest();
      for (std::size_t i = 0; i < n; ++i) {
        if (cluster[i] != k) continue;
        const double t = (pts[i].u - mu) * du + (pts[i].v - mv) * dv;
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
      lo -= 0.5;
      hi += 0.5;
      if (hi - lo > max_len_cells) continue;
      const Point2 a = frame.ImageToWorld({mu + lo * du, mv + lo * dv});
      const Point2 b = frame.ImageToWorld({mu + hi * du, mv + hi * dv});
      doors.push_back({.a = a, .b = b});
    }
  }
  return doors;
}

// ---------------------------------------------------------------------------------------------
// kPaper.

std::vector<Index> SegmentPaper(const cv::Mat& free, const RoomSegmentationConfig& config,
                                double res) {
  const int rows = free.rows;
  const int cols = free.cols;
  cv::Mat open = CloseWalls(free, CellsFor(config.wall_closing_radius_m, res));
  cv::Mat dist;
  cv::distanceTransform(open, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::Mat norm;
  cv::normalize(dist, norm, 0.0, 255.0, cv::NORM_MINMAX, CV_8U);
  const double sigma = config.paper_blur_sigma_m / res;
  if (sigma > 0.0) cv::GaussianBlur(norm, norm, cv::Size(0, 0), sigma);
  cv::Mat fg;
  cv::threshold(norm, fg, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  cv::bitwise_and(fg, open, fg);
  // Sure background: walls dilated.
  cv::Mat walls;
  cv::bitwise_not(open, walls);
  const int dil = CellsFor(config.paper_wall_dilation_m, res);
  if (dil > 0) cv::dilate(walls, walls, Disk(dil));
  cv::Mat seeds_cc;
  const int n = cv::connectedComponents(fg, seeds_cc, 8, CV_32S);
  cv::Mat markers(rows, cols, CV_32S, cv::Scalar(0));
  for (int r = 0; r < rows; ++r) {
    const int* s = seeds_cc.ptr<int>(r);
    const auto* w = walls.ptr<std::uint8_t>(r);
    int* m = markers.ptr<int>(r);
    for (int c = 0; c < cols; ++c) {
      if (s[c] > 0) {
        m[c] = s[c] + 1;
      } else if (w[c] != 0) {
        m[c] = 1;  // Sure background.
      }            // Else: unknown band, 0.
    }
  }
  cv::Mat image;
  cv::Mat inv = 255 - norm;
  cv::cvtColor(inv, image, cv::COLOR_GRAY2BGR);
  if (n > 1) cv::watershed(image, markers);
  std::vector<Index> labels(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), 0);
  const auto* f = free.ptr<std::uint8_t>(0);
  for (int r = 0; r < rows; ++r) {
    const int* m = markers.ptr<int>(r);
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = CellAt(r, c, cols);
      if (f[i] != 0 && m[c] >= 2) labels[i] = m[c] - 1;
    }
  }
  FillUnlabelled(free, labels, rows, cols);
  return labels;
}

// ---------------------------------------------------------------------------------------------
// kAdaptive.

// Free space for the seed decision: obstacle components that are small, enclosed by free
// space and compact (furniture, pillars) become free, so that their gaps are not taken for
// doors. Elongated pieces (free-standing wall segments: area / half-thickness^2 above
// max_elongation, i.e. length / thickness above max_elongation / 4) are kept.
cv::Mat FillSmallObstacles(const cv::Mat& free, int max_cells, double max_elongation) {
  cv::Mat obstacles;
  cv::bitwise_not(free, obstacles);
  const CompactObstacles pieces = FindCompactObstacles(obstacles, max_cells, max_elongation);
  cv::Mat out;
  cv::bitwise_or(free, pieces.mask, out);
  return out;
}

struct UnionFind {
  std::vector<Index> parent;
  Index Find(Index a) {
    Index root = a;
    while (parent[static_cast<std::size_t>(root)] != root)
      root = parent[static_cast<std::size_t>(root)];
    while (parent[static_cast<std::size_t>(a)] != root) {
      const Index next = parent[static_cast<std::size_t>(a)];
      parent[static_cast<std::size_t>(a)] = root;
      a = next;
    }
    return root;
  }
};

// What the corridor merge needs to know of a region: its size, clearance and principal axes.
struct RegionShape {
  std::int64_t area = 0;
  float peak = 0.0F;    // Highest clearance [cells].
  double width = 0.0;   // Twice the median ridge clearance [cells]; 0 without a ridge.
  double mean_u = 0.0;  // Centroid (u = col, v = row).
  double mean_v = 0.0;
  double cov_uu = 0.0;  // Second central moments [cells^2].
  double cov_vv = 0.0;
  double cov_uv = 0.0;
};

// Shapes of regions 1..max_label. A corridor's typical width is twice the median clearance on
// its ridge (cells whose clearance `dist` is a local maximum among their 8 neighbours: mostly
// its centre line).
std::vector<RegionShape> MeasureRegions(const std::vector<Index>& labels, const cv::Mat& dist,
                                        Index max_label) {
  const int rows = dist.rows;
  const int cols = dist.cols;
  const float* d = dist.ptr<float>(0);
  std::vector<RegionShape> shapes(static_cast<std::size_t>(max_label) + 1);
  std::vector<std::vector<float>> ridge(shapes.size());
  for (int r = 1; r + 1 < rows; ++r) {
    for (int c = 1; c + 1 < cols; ++c) {
      const Index i = r * cols + c;
      const Index a = labels[static_cast<std::size_t>(i)];
      if (a == 0) continue;
      RegionShape& s = shapes[static_cast<std::size_t>(a)];
      ++s.area;
      s.peak = std::max(s.peak, d[i]);
      s.mean_u += c;
      s.mean_v += r;
      s.cov_uu += static_cast<double>(c) * c;
      s.cov_vv += static_cast<double>(r) * r;
      s.cov_uv += static_cast<double>(c) * r;
      if (d[i] < 1.0F) continue;
      bool is_ridge = true;
      for (int dr = -1; dr <= 1 && is_ridge; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          if (d[i + dr * cols + dc] > d[i]) is_ridge = false;
        }
      }
      if (is_ridge) ridge[static_cast<std::size_t>(a)].push_back(d[i]);
    }
  }
  for (std::size_t a = 1; a < shapes.size(); ++a) {
    RegionShape& s = shapes[a];
    if (s.area == 0) continue;
    const auto n = static_cast<double>(s.area);
    s.mean_u /= n;
    s.mean_v /= n;
    s.cov_uu = s.cov_uu / n - s.mean_u * s.mean_u;
    s.cov_vv = s.cov_vv / n - s.mean_v * s.mean_v;
    s.cov_uv = s.cov_uv / n - s.mean_u * s.mean_v;
    auto& values = ridge[a];
    if (values.empty()) continue;
    const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), middle, values.end());
    s.width = 2.0 * *middle;
  }
  return shapes;
}

// Where two regions meet: the mean of the boundary edge midpoints between them and how many
// there are.
struct Meeting {
  double u = 0.0;  // Image coordinates: u = col, v = row.
  double v = 0.0;
  std::int64_t edges = 0;
};

std::map<std::pair<Index, Index>, Meeting> Meetings(
    const std::vector<Index>& labels, int rows, int cols,
    const std::map<std::pair<Index, Index>, float>& necks) {
  std::map<std::pair<Index, Index>, Meeting> meetings;
  for (const auto& entry : necks) meetings[entry.first] = {};
  ForEachLabelBoundary(labels, rows, cols, [&](std::pair<Index, Index> pair, double u, double v) {
    const auto it = meetings.find(pair);
    if (it == meetings.end()) return;
    it->second.u += u;
    it->second.v += v;
    ++it->second.edges;
  });
  for (auto& [pair, m] : meetings) {
    if (m.edges == 0) continue;
    m.u /= static_cast<double>(m.edges);
    m.v /= static_cast<double>(m.edges);
  }
  return meetings;
}

// True when `m` is an opening in the long side of an elongated region `s` through which a much
// shorter region `other` hangs off it: an office off a corridor. `s` is elongated when its
// principal standard deviations are at least kMinAxisRatio apart; `m` is on its long side when
// its offset across the long axis, in half-widths (sqrt(3) standard deviations: exact for a
// rectangle), exceeds its offset along it in half-lengths or the latter is below kEndFraction;
// and `other` is much shorter when its half-extent along s's long axis is at most kShorter of
// s's half-length. A corridor continued by another corridor meets it at an end, and the two
// halves of a room split by clutter are about as long as each other, so neither is a side
// opening.
bool SideOpening(const RegionShape& s, const RegionShape& other, const Meeting& m) {
  constexpr double kMinAxisRatio = 1.5;
  constexpr double kEndFraction = 0.6;
  constexpr double kShorter = 0.5;
  const double half_sum = 0.5 * (s.cov_uu + s.cov_vv);
  const double root =
      std::sqrt(0.25 * (s.cov_uu - s.cov_vv) * (s.cov_uu - s.cov_vv) + s.cov_uv * s.cov_uv);
  const double major = half_sum + root;
  const double minor = std::max(half_sum - root, 1e-9);
  if (major < kMinAxisRatio * kMinAxisRatio * minor) return false;
  const double half_length = std::sqrt(3.0 * major);
  const double angle = 0.5 * std::atan2(2.0 * s.cov_uv, s.cov_uu - s.cov_vv);
  const double cu = std::cos(angle);
  const double cv = std::sin(angle);
  const double other_along =
      other.cov_uu * cu * cu + 2.0 * other.cov_uv * cu * cv + other.cov_vv * cv * cv;
  if (std::sqrt(3.0 * std::max(other_along, 0.0)) > kShorter * half_length) return false;
  const double du = m.u - s.mean_u;
  const double dv = m.v - s.mean_v;
  const double along = std::abs(du * cu + dv * cv) / half_length;
  const double across = std::abs(-du * cv + dv * cu) / std::sqrt(3.0 * minor);
  return along < kEndFraction || across > along;
}

// True when a neck of clearance t [cells] between regions a and b is too wide to be a door
// between them:
//  - corridor rule: both are corridor-like (area / peak clearance^2 at least
//    kCorridorElongation: a square room gives 4, a corridor of length L and width w 4 L / w) and
//    the neck (twice t) is at least `min_ratio` times the typical width of the wider one: a
//    corridor narrowed by furniture or turning a corner. Rooms are left out: their ridge (the
//    diagonals of a square) says little of their width.
//  - alcove rule: the part with the lower peak clearance is compact (not corridor-like) and its
//    peak is below kMinDoorPeakRatio times t, so the neck is nearly as wide as that part's
//    inscribed diameter: an alcove, or the two parts of a room that clutter pinches, not a room
//    behind a door. (A hallway barely wider than its doors is elongated and keeps them.) A door is
//    clearly narrower than the rooms on both sides (a 0.9 m door and a 2.4 m square room give 2.7).
//    The flood keeps basins apart down to a ratio of min_peak_ratio (1.3 by default), which lets
//    seeds compete at necks that are not doors; this rule settles them once the regions are whole.
//  - front rule: the regions share more than kMinFrontRatio times the neck's width of boundary
//    (`edges`, cell edges). A door's watershed line crosses the opening, so it is about as long
//    as the door is wide (up to about 1.5 times on a diagonal; two doors between the same two
//    rooms give about 2); two parts of one room pinched by clutter, or split by a row of
//    furniture with gaps, meet along a front several times longer than their widest gap.
bool WideOpening(const RegionShape& a, const RegionShape& b, double t, std::int64_t edges,
                 double min_ratio) {
  constexpr double kCorridorElongation = 7.0;
  constexpr double kMinDoorPeakRatio = 1.7;
  constexpr double kMinFrontRatio = 3.0;
  auto corridor_like = [](const RegionShape& s) {
    const double p = s.peak;
    return p > 0.0 && static_cast<double>(s.area) >= kCorridorElongation * p * p;
  };
  const double wider = std::max(a.width, b.width);
  const bool corridor =
      corridor_like(a) && corridor_like(b) && wider > 0.0 && 2.0 * t >= min_ratio * wider;
  const RegionShape& narrower = a.peak <= b.peak ? a : b;
  const bool alcove = !corridor_like(narrower) && narrower.peak < kMinDoorPeakRatio * t;
  const bool front = static_cast<double>(edges) > kMinFrontRatio * 2.0 * std::max(t, 1.0);
  return corridor || alcove || front;
}

// Merges two regions kept apart at a neck too wide to be a door between them (WideOpening),
// unless it is an opening in the long side of either (SideOpening): an office off a corridor
// stays an office however wide its door. A neck's width is twice its saddle clearance.
// min_ratio <= 0 disables the merge. Labels stay in 1..max.
void MergeWideOpenings(std::vector<Index>& labels, const cv::Mat& dist,
                       const std::map<std::pair<Index, Index>, float>& necks, double min_ratio) {
  Index max_label = 0;
  for (Index v : labels) max_label = std::max(max_label, v);
  if (max_label < 2 || min_ratio <= 0.0 || necks.empty()) return;
  const std::vector<RegionShape> shapes = MeasureRegions(labels, dist, max_label);
  const auto meetings = Meetings(labels, dist.rows, dist.cols, necks);
  std::vector<Index> parent(static_cast<std::size_t>(max_label) + 1);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&parent](Index a) {
    while (parent[static_cast<std::size_t>(a)] != a) a = parent[static_cast<std::size_t>(a)];
    return a;
  };
  for (const auto& [pair, t] : necks) {
    const RegionShape& a = shapes[static_cast<std::size_t>(pair.first)];
    const RegionShape& b = shapes[static_cast<std::size_t>(pair.second)];
    const Meeting& meeting = meetings.at(pair);
    if (meeting.edges == 0 || !WideOpening(a, b, t, meeting.edges, min_ratio)) continue;
    if (SideOpening(a, b, meeting) || SideOpening(b, a, meeting)) continue;
    const Index ra = root(pair.first);
    const Index rb = root(pair.second);
    if (ra != rb) parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
  }
  for (Index& v : labels) {
    if (v != 0) v = root(v);
  }
}

// The cells of seed_space in flood order: bucketed by clearance (quarter cells), index order
// within a bucket. The flood visits them in reverse (highest clearance first).
std::vector<Index> FloodOrder(const cv::Mat& dist, const cv::Mat& seed_space) {
  const Index n = dist.rows * dist.cols;
  constexpr float kBucketsPerCell = 4.0F;
  const float* d = dist.ptr<float>(0);
  const auto* space = seed_space.ptr<std::uint8_t>(0);
  int max_bucket = 0;
  for (Index i = 0; i < n; ++i) {
    if (space[i] != 0) max_bucket = std::max(max_bucket, static_cast<int>(d[i] * kBucketsPerCell));
  }
  std::vector<Index> start(static_cast<std::size_t>(max_bucket) + 2, 0);
  for (Index i = 0; i < n; ++i) {
    if (space[i] != 0) ++start[static_cast<std::size_t>(d[i] * kBucketsPerCell) + 1];
  }
  for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  std::vector<Index> order(static_cast<std::size_t>(start.back()));
  std::vector<Index> fill(start.begin(), start.end() - 1);
  for (Index i = 0; i < n; ++i) {
    if (space[i] != 0)
      order[static_cast<std::size_t>(fill[static_cast<std::size_t>(d[i] * kBucketsPerCell)]++)] = i;
  }
  return order;
}

// The basins of the clearance flood and the necks where significant basins met.
struct BasinFlood {
  UnionFind uf;                                    // Parent -1: never flooded.
  std::map<std::pair<Index, Index>, float> necks;  // Basin roots kept apart -> neck clearance.
};

// Roots of the processed 4-neighbours of p, highest peak first (ties by index, for
// determinism); `upstream` is the processed neighbour with the highest clearance.
struct FloodNeighbours {
  std::array<Index, 4> roots{};
  int count = 0;
  Index upstream = -1;
};

FloodNeighbours ProcessedNeighbours(Index p, const Neighbours4& nb, int cols, const float* d,
                                    UnionFind& uf, const std::vector<float>& peak) {
  FloodNeighbours out;
  nb.ForEach(p / cols, p % cols, [&](Index q) {
    if (uf.parent[static_cast<std::size_t>(q)] < 0) return;
    if (out.upstream < 0 || d[q] > d[out.upstream]) out.upstream = q;
    const Index r = uf.Find(q);
    for (int k = 0; k < out.count; ++k) {
      if (out.roots[static_cast<std::size_t>(k)] == r) return;
    }
    out.roots[static_cast<std::size_t>(out.count++)] = r;
  });
  // Insertion sort of <= 4 roots.
  auto before = [&](Index a, Index b) {
    const float pa = peak[static_cast<std::size_t>(a)];
    const float pb = peak[static_cast<std::size_t>(b)];
    return pa != pb ? pa > pb : a < b;
  };
  auto& roots = out.roots;
  for (int k = 1; k < out.count; ++k) {
    for (int j = k; j > 0 && before(roots[static_cast<std::size_t>(j)],
                                    roots[static_cast<std::size_t>(j - 1)]);
         --j) {
      std::swap(roots[static_cast<std::size_t>(j)], roots[static_cast<std::size_t>(j - 1)]);
    }
  }
  return out;
}

// Floods the cells from the highest clearance down; two basins meeting at a door-wide neck stay
// apart when both are significant (peak clearance, persistence, peak ratio and core area).
BasinFlood FloodBasins(const std::vector<Index>& order, const cv::Mat& dist,
                       const RoomSegmentationConfig& config, double res) {
  const int cols = dist.cols;
  const std::size_t n = CellAt(dist.rows, 0, dist.cols);
  const float* d = dist.ptr<float>(0);
  const double door_cells = config.max_door_width_m / res;
  const double core_cells = config.min_core_clearance_m / res;
  const double persistence_cells = config.min_persistence_m / res;
  const double ratio = config.min_peak_ratio;
  const std::int64_t min_core_area =
      static_cast<std::int64_t>(std::lround(config.min_core_area_m2 / (res * res)));

  BasinFlood flood{.uf = UnionFind{std::vector<Index>(n, -1)}};
  UnionFind& uf = flood.uf;
  std::vector<float> peak(n, 0.0F);
  std::vector<Index> area(n, 0);
  const Neighbours4 nb{dist.rows, cols};
  auto significant = [&](Index root, double t) {
    const double p = peak[static_cast<std::size_t>(root)];
    return p >= core_cells && p - t >= persistence_cells && p >= ratio * t &&
           area[static_cast<std::size_t>(root)] >= min_core_area;
  };
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const Index p = *it;
    const double t = d[p];
    const FloodNeighbours nbs = ProcessedNeighbours(p, nb, cols, d, uf, peak);
    if (nbs.count == 0) {
      uf.parent[static_cast<std::size_t>(p)] = p;
      peak[static_cast<std::size_t>(p)] = static_cast<float>(t);
      area[static_cast<std::size_t>(p)] = 1;
      continue;
    }
    const Index primary = nbs.roots[0];
    const bool door_neck = 2.0 * t <= door_cells;
    for (int k = 1; k < nbs.count; ++k) {
      const Index other = nbs.roots[static_cast<std::size_t>(k)];
      if (door_neck && significant(primary, t) && significant(other, t)) {
        // Kept apart at this neck; the first meeting of two basins is their highest saddle.
        flood.necks.emplace(std::minmax(primary, other), static_cast<float>(t));
        continue;
      }
      uf.parent[static_cast<std::size_t>(other)] = primary;
      area[static_cast<std::size_t>(primary)] += area[static_cast<std::size_t>(other)];
    }
    // The cell joins the basin it was flooded from (steepest ascent), as in a watershed.
    const Index basin = uf.Find(nbs.upstream);
    uf.parent[static_cast<std::size_t>(p)] = basin;
    ++area[static_cast<std::size_t>(basin)];
  }
  return flood;
}

struct BasinRegions {
  std::vector<Index> labels;  // Per cell: region 1..K, 0 outside `open` or never flooded.
  std::map<std::pair<Index, Index>, float> necks;  // Region pair -> widest neck clearance.
};

// Regions on the real free space (obstacle cells filled for the seed decision stay 0), numbered
// in index order of their first cell; necks between the final regions: the widest over the
// basins each region is made of.
BasinRegions LabelBasins(BasinFlood flood, const cv::Mat& open) {
  UnionFind& uf = flood.uf;
  const Index n = open.rows * open.cols;
  BasinRegions out{.labels = std::vector<Index>(static_cast<std::size_t>(n), 0)};
  std::vector<Index> region_of_root(static_cast<std::size_t>(n), 0);
  Index regions = 0;
  const auto* o = open.ptr<std::uint8_t>(0);
  for (Index i = 0; i < n; ++i) {
    if (o[i] == 0 || uf.parent[static_cast<std::size_t>(i)] < 0) continue;
    const Index r = uf.Find(i);
    Index& reg = region_of_root[static_cast<std::size_t>(r)];
    if (reg == 0) reg = ++regions;
    out.labels[static_cast<std::size_t>(i)] = reg;
  }
  for (const auto& [pair, t] : flood.necks) {
    const Index a = region_of_root[static_cast<std::size_t>(uf.Find(pair.first))];
    const Index b = region_of_root[static_cast<std::size_t>(uf.Find(pair.second))];
    if (a == 0 || b == 0 || a == b) continue;
    float& neck = out.necks[std::minmax(a, b)];
    neck = std::max(neck, t);
  }
  return out;
}

std::vector<Index> SegmentAdaptive(const cv::Mat& free, const RoomSegmentationConfig& config,
                                   double res) {
  cv::Mat open = CloseWalls(free, CellsFor(config.wall_closing_radius_m, res));
  const int furniture_cells =
      static_cast<int>(std::lround(config.max_furniture_area_m2 / (res * res)));
  cv::Mat seed_space = FillSmallObstacles(open, furniture_cells, config.max_furniture_elongation);
  cv::Mat dist;
  cv::distanceTransform(seed_space, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  BasinRegions regions =
      LabelBasins(FloodBasins(FloodOrder(dist, seed_space), dist, config, res), open);
  MergeWideOpenings(regions.labels, dist, regions.necks, config.min_opening_ratio);
  FillUnlabelled(free, regions.labels, free.rows, free.cols);
  return std::move(regions.labels);
}

}  // namespace

Status Validate(const RoomSegmentationConfig& config) {
  auto bad = [](const char* field, double value, const char* rule) {
    return MakeError(ErrorCode::kInvalidArgument, "RoomSegmentationConfig.", field, " = ",
                     std::to_string(value), ": ", rule);
  };
  if (config.method != SegmentationMethod::kPaper &&
      config.method != SegmentationMethod::kAdaptive) {
    return MakeError(ErrorCode::kInvalidArgument, "RoomSegmentationConfig.method: unknown value ",
                     static_cast<int>(config.method));
  }
  const std::pair<const char*, double> non_negative[] = {
      {"min_room_area_m2", config.min_room_area_m2},
      {"min_component_area_m2", config.min_component_area_m2},
      {"wall_closing_radius_m", config.wall_closing_radius_m},
      {"paper_blur_sigma_m", config.paper_blur_sigma_m},
      {"paper_wall_dilation_m", config.paper_wall_dilation_m},
      {"max_furniture_area_m2", config.max_furniture_area_m2},
      {"min_core_clearance_m", config.min_core_clearance_m},
      {"min_persistence_m", config.min_persistence_m},
      {"min_core_area_m2", config.min_core_area_m2},
      {"min_opening_ratio", config.min_opening_ratio},
  };
  for (const auto& [field, value] : non_negative) {
    if (!std::isfinite(value) || value < 0.0) return bad(field, value, "must be finite and >= 0");
  }
  if (!std::isfinite(config.max_door_width_m) || config.max_door_width_m <= 0.0) {
    return bad("max_door_width_m", config.max_door_width_m, "must be finite and > 0");
  }
  if (!std::isfinite(config.max_furniture_elongation) || config.max_furniture_elongation <= 0.0) {
    return bad("max_furniture_elongation", config.max_furniture_elongation,
               "must be finite and > 0");
  }
  if (!std::isfinite(config.min_peak_ratio) || config.min_peak_ratio < 1.0) {
    return bad("min_peak_ratio", config.min_peak_ratio, "must be finite and >= 1");
  }
  if (config.wall_closing_radius_m > 1.0) {
    return bad("wall_closing_radius_m", config.wall_closing_radius_m, "must be <= 1 m");
  }
  return OkStatus();
}

Result<RoomSegmentation> SegmentRooms(const OccupancyGrid& grid,
                                      const RoomSegmentationConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (auto status = Validate(grid); !status) {
    return WithContext(status.error(), "SegmentRooms: grid");
  }
  const GridFrame& frame = grid.frame;
  const double res = frame.resolution_m;
  if (static_cast<double>(frame.rows) * frame.cols >= std::numeric_limits<Index>::max()) {
    return MakeError(ErrorCode::kInvalidArgument, "SegmentRooms: grid of ", frame.rows, "x",
                     frame.cols, " cells is too large");
  }
  try {
    const cv::Mat all_free = FreeMask(grid);
    if (cv::countNonZero(all_free) == 0) {
      return MakeError(ErrorCode::kFailedPrecondition, "SegmentRooms: the map has no free cells (",
                       frame.rows, "x", frame.cols, " cells, all wall or unknown)");
    }
    const int min_cells =
        static_cast<int>(std::ceil(config.min_component_area_m2 / (res * res) - 1e-9));
    const cv::Mat free = DropSpecks(all_free, min_cells);
    if (cv::countNonZero(free) == 0) {
      return MakeError(
          ErrorCode::kFailedPrecondition,
          "SegmentRooms: every free component is smaller than min_component_area_m2 = ",
          config.min_component_area_m2, " m^2");
    }
    // Work on the bounding box of the free cells plus a one-cell margin: maps often have wide
    // unknown surroundings. Row-major order inside the box is the grid's order restricted to it.
    const cv::Rect box = cv::boundingRect(free) & cv::Rect(0, 0, frame.cols, frame.rows);
    const cv::Rect padded = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) &
                            cv::Rect(0, 0, frame.cols, frame.rows);
    const cv::Mat crop = free(padded).clone();
    const std::vector<Index> crop_labels = config.method == SegmentationMethod::kPaper
                                               ? SegmentPaper(crop, config, res)
                                               : SegmentAdaptive(crop, config, res);
    std::vector<Index> labels(frame.size(), 0);
    for (int r = 0; r < padded.height; ++r) {
      std::copy_n(
          crop_labels.begin() + static_cast<std::ptrdiff_t>(r) * padded.width, padded.width,
          labels.begin() + static_cast<std::ptrdiff_t>(r + padded.y) * frame.cols + padded.x);
    }
    const auto min_room_cells =
        static_cast<std::int64_t>(std::ceil(config.min_room_area_m2 / (res * res) - 1e-9));
    labels =
        MergeSmallRegions(std::move(labels), grid.cells, frame.rows, frame.cols, min_room_cells);
    RoomSegmentation out;
    out.room_count = Renumber(labels);
    out.doors = FindDoors(labels, frame, config.max_door_width_m / res);
    out.labels.rows = frame.rows;
    out.labels.cols = frame.cols;
    out.labels.data = std::move(labels);  // Index is the label image's type: no copy.
    return out;
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "SegmentRooms: OpenCV: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "SegmentRooms: out of memory for a ",
                     frame.rows, "x", frame.cols, " grid");
  }
}

Result<RoomSegmentation> AbsorbRooms(const RoomSegmentation& segmentation,
                                     const std::vector<bool>& absorb, const GridFrame& frame,
                                     const RoomSegmentationConfig& config) {
  if (absorb.size() != static_cast<std::size_t>(segmentation.room_count)) {
    return MakeError(ErrorCode::kInvalidArgument, "AbsorbRooms: ", absorb.size(), " flags for ",
                     segmentation.room_count, " rooms");
  }
  if (segmentation.labels.rows != frame.rows || segmentation.labels.cols != frame.cols) {
    return MakeError(ErrorCode::kInvalidArgument, "AbsorbRooms: labels are ",
                     segmentation.labels.rows, "x", segmentation.labels.cols, ", the grid is ",
                     frame.rows, "x", frame.cols);
  }
  std::vector<Index> labels(segmentation.labels.data.begin(), segmentation.labels.data.end());
  const auto shared = SharedBoundaries(labels, frame.rows, frame.cols);
  auto absorbed = [&absorb](Index label) { return absorb[static_cast<std::size_t>(label - 1)]; };
  // Target of each absorbed room: the kept neighbour with the longest boundary (ties: lower label).
  std::vector<Index> target(static_cast<std::size_t>(segmentation.room_count) + 1, 0);
  std::vector<std::int64_t> best(target.size(), 0);
  for (const auto& [pair, length] : shared) {
    const auto [a, b] = pair;
    if (absorbed(a) && !absorbed(b) && length > best[static_cast<std::size_t>(a)]) {
      best[static_cast<std::size_t>(a)] = length;
      target[static_cast<std::size_t>(a)] = b;
    }
    if (absorbed(b) && !absorbed(a) && length > best[static_cast<std::size_t>(b)]) {
      best[static_cast<std::size_t>(b)] = length;
      target[static_cast<std::size_t>(b)] = a;
    }
  }
  for (Index& v : labels) {
    if (v > 0 && absorbed(v)) v = target[static_cast<std::size_t>(v)];
  }
  RoomSegmentation out;
  out.room_count = Renumber(labels);
  out.doors = FindDoors(labels, frame, config.max_door_width_m / frame.resolution_m);
  out.labels.rows = frame.rows;
  out.labels.cols = frame.cols;
  out.labels.data = std::move(labels);  // Index is the label image's type: no copy.
  return out;
}

}  // namespace reasonnavi::preprocess
