// Room polygon graph (docs/design.md §3.2).
//
// Polygons: each room's largest 4-connected piece is traced on cell corners (every boundary
// cell edge once, chained into loops; diagonal "saddle" contacts are first removed by adding
// the cell that joins them, so every loop is simple), converted to world metres through
// GridFrame, and simplified together with its holes by CGAL's Polyline_simplification_2
// (squared-distance cost, stop above tolerance^2), which keeps outer boundary and holes from
// crossing one another. CGAL takes tied costs (frequent on cell boundaries) in the order of its
// constraint set, which follows memory addresses, so ties are broken by vertex position here
// (RankedSquaredDistanceCost) to keep the result the same on every run. The result is checked
// (simple, outer CCW, holes CW, label point inside) and replaced by the exact traced polygon if the
// check fails. Label point: the room cell farthest from any other label, wall or unknown (the
// maximum of the distance transform within the room's largest piece). Threads: the polygons (one
// room at a time, largest first) and the adjacency partition run concurrently; each room's result
// has its own slot. Adjacency: a discrete Voronoi partition of the whole grid by nearest room cell
// (cv::distanceTransform with pixel labels); two rooms are adjacent where their Voronoi cells
// meet within adjacency_max_gap_m / 2 of both rooms, and the shared boundary length is the
// number of such cell edges times the resolution.

#include "reasonnavi/preprocess/room_graph.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/Polyline_simplification_2/Squared_distance_cost.h>
#include <CGAL/Polyline_simplification_2/simplify.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/optional.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <future>
#include <latch>
#include <limits>
#include <map>
#include <new>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "reasonnavi/core/text.hpp"

namespace reasonnavi::preprocess {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = Kernel::Point_2;
using CgalPolygon = CGAL::Polygon_2<Kernel>;
using CgalPolygonWithHoles = CGAL::Polygon_with_holes_2<Kernel>;
namespace PS = CGAL::Polyline_simplification_2;

// A loop of lattice corners in crop image coordinates (u = col, v = row).
using Loop = std::vector<std::array<int, 2>>;

// CGAL's Squared_distance_cost made a strict order, so that the simplification does not depend
// on the order in which CGAL visits tied vertices (its constraint set is ordered by address).
// The squared distance is rounded up to a quantum of 1e-6 tolerance^2 and each vertex adds its
// position's rank among all vertices (lexicographic (x, y)) as a fraction of one quantum: equal
// costs are taken in position order, different costs keep their order, and a cost never
// decreases, so every removal stays within the tolerance. Vertex positions are distinct (traced
// loops share no corner), so no two costs are equal.
class RankedSquaredDistanceCost {
 public:
  RankedSquaredDistanceCost(const std::vector<CgalPoint>* sorted_points, double tolerance2)
      : sorted_(sorted_points), quantum_(1e-6 * tolerance2) {}

  template <class CDT>
  boost::optional<typename CDT::Geom_traits::FT> operator()(
      const CGAL::Constrained_triangulation_plus_2<CDT>& pct,
      typename CGAL::Constrained_triangulation_plus_2<CDT>::Vertices_in_constraint_iterator vicq)
      const {
    const boost::optional<typename CDT::Geom_traits::FT> d = PS::Squared_distance_cost()(pct, vicq);
    if (!d) return d;
    const CgalPoint& p = (*vicq)->point();
    const auto it = std::lower_bound(sorted_->begin(), sorted_->end(), p, LessXy);
    const auto rank = static_cast<double>(it - sorted_->begin());
    const double n = static_cast<double>(sorted_->size());
    return std::ceil(*d / quantum_) * quantum_ + quantum_ * (rank + 1.0) / (n + 2.0);
  }

  static bool LessXy(const CgalPoint& a, const CgalPoint& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  }

 private:
  const std::vector<CgalPoint>* sorted_;
  double quantum_;
};

// Adds cells to `mask` (h x w, 0/1, with a 1-cell empty border) until no 2x2 block has a
// diagonal-only pattern, so that every corner has at most one outgoing boundary edge.
// Row-major index of (r, c) in a grid `w` wide.
std::size_t At(int r, int c, int w) {
  return static_cast<std::size_t>(r) * static_cast<std::size_t>(w) + static_cast<std::size_t>(c);
}

void RemoveSaddles(std::vector<std::uint8_t>& mask, int h, int w) {
  bool changed = true;
  while (changed) {
    changed = false;
    for (int r = 0; r + 1 < h; ++r) {
      for (int c = 0; c + 1 < w; ++c) {
        std::uint8_t& a = mask[At(r, c, w)];
        std::uint8_t& b = mask[At(r, c + 1, w)];
        std::uint8_t& cc = mask[At(r + 1, c, w)];
        std::uint8_t& d = mask[At(r + 1, c + 1, w)];
        if (a && d && !b && !cc) {
          b = 1;
          changed = true;
        } else if (b && cc && !a && !d) {
          a = 1;
          changed = true;
        }
      }
    }
  }
}

// Traces all boundary loops of `mask` (saddle-free, empty border). Each loop keeps the inside
// on its right in image coordinates (clockwise on screen) and has only its turning corners.
std::vector<Loop> TraceLoops(const std::vector<std::uint8_t>& mask, int h, int w) {
  // Outgoing edge per corner: corner index = v * (w + 1) + u; value = direction 0..3 or -1.
  // Directions: 0 = +u (east), 1 = +v (south), 2 = -u (west), 3 = -v (north).
  const int cw = w + 1;
  std::vector<std::int8_t> out(static_cast<std::size_t>(h + 1) * static_cast<std::size_t>(cw), -1);
  auto inside = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < h && c < w && mask[At(r, c, w)] != 0;
  };
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      if (!inside(r, c)) continue;
      if (!inside(r - 1, c)) out[At(r, c, cw)] = 0;          // top: TL -> TR
      if (!inside(r, c + 1)) out[At(r, c + 1, cw)] = 1;      // right: TR -> BR
      if (!inside(r + 1, c)) out[At(r + 1, c + 1, cw)] = 2;  // bottom: BR -> BL
      if (!inside(r, c - 1)) out[At(r + 1, c, cw)] = 3;      // left: BL -> TL
    }
  }
  constexpr int kDu[4] = {1, 0, -1, 0};
  constexpr int kDv[4] = {0, 1, 0, -1};
  std::vector<Loop> loops;
  for (std::size_t start = 0; start < out.size(); ++start) {
    if (out[start] < 0) continue;
    Loop loop;
    int u = static_cast<int>(start % static_cast<std::size_t>(cw));
    int v = static_cast<int>(start / static_cast<std::size_t>(cw));
    int prev_dir = -1;
    while (true) {
      const std::size_t idx = At(v, u, cw);
      const int dir = out[idx] < 0 ? -1 : static_cast<int>(static_cast<std::uint8_t>(out[idx]));
      if (dir < 0) break;  // Back at the start (its edge already consumed).
      out[idx] = -1;
      if (dir != prev_dir) loop.push_back({u, v});
      prev_dir = dir;
      u += kDu[dir];
      v += kDv[dir];
    }
    // The start corner is a turning corner only if the last and first directions differ.
    if (loop.size() >= 2) {
      const auto& first = loop.front();
      const auto& second = loop[1];
      const int first_dir = second[0] > first[0]   ? 0
                            : second[1] > first[1] ? 1
                            : second[0] < first[0] ? 2
                                                   : 3;
      if (first_dir == prev_dir) loop.erase(loop.begin());
    }
    if (loop.size() >= 4) loops.push_back(std::move(loop));
  }
  return loops;
}

double LoopArea(const Loop& loop) {
  double a = 0.0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const auto& p = loop[i];
    const auto& q = loop[(i + 1) % loop.size()];
    a += static_cast<double>(p[0]) * q[1] - static_cast<double>(q[0]) * p[1];
  }
  return 0.5 * a;
}

Polygon2 ToPolygon(const CgalPolygon& p) {
  Polygon2 out;
  out.vertices.reserve(p.size());
  for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it) {
    out.vertices.push_back({.x = CGAL::to_double(it->x()), .y = CGAL::to_double(it->y())});
  }
  return out;
}

// True if outer is simple and CCW, each hole simple and CW, and `inside` lies in the polygon.
bool ValidRoomPolygon(const CgalPolygonWithHoles& pwh, Point2 inside) {
  const auto& outer = pwh.outer_boundary();
  if (outer.size() < 3 || !outer.is_simple() || outer.orientation() != CGAL::COUNTERCLOCKWISE) {
    return false;
  }
  for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) {
    if (h->size() < 3 || !h->is_simple() || h->orientation() != CGAL::CLOCKWISE) return false;
  }
  PolygonWithHoles2 p{.outer = ToPolygon(outer)};
  for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) p.holes.push_back(ToPolygon(*h));
  return Contains(p, inside);
}

PolygonWithHoles2 ToPolygonWithHoles(const CgalPolygonWithHoles& pwh) {
  PolygonWithHoles2 p{.outer = ToPolygon(pwh.outer_boundary())};
  for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) p.holes.push_back(ToPolygon(*h));
  return p;
}

struct RoomCells {
  std::int64_t count = 0;
  double sum_x = 0.0;
  double sum_y = 0.0;
  int min_r = std::numeric_limits<int>::max();
  int min_c = std::numeric_limits<int>::max();
  int max_r = -1;
  int max_c = -1;
};

std::string Trim(std::string_view s) {
  std::size_t a = 0;
  std::size_t b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

// 0 where the clearance transform measures from (no room, or a room cell with a 4-neighbour of
// another label or on the map border), 255 inside a room.
std::uint8_t InteriorValue(const LabelImage& image, int r, int c) {
  const std::int32_t l = image.at(r, c);
  if (l == 0) return 0;
  const bool edge = r == 0 || c == 0 || r + 1 == image.rows || c + 1 == image.cols ||
                    image.at(r - 1, c) != l || image.at(r + 1, c) != l || image.at(r, c - 1) != l ||
                    image.at(r, c + 1) != l;
  return edge ? 0 : 255;
}

// The polygon, area, centroid and label point of room k (label k + 1). `clearance`: the
// distance transform of InteriorValue over the grid, or empty: then it is computed on the
// room's crop (the bounding box and a one-cell ring), which gives the same values for the
// room's cells: the nearest zero of a room cell lies in the room's bounding box (walking from
// the cell towards any farther zero, the last cell of the room before leaving it is an edge
// cell of the room, and closer). Thread-safe (reads only).
// Room k's cells cropped with a 1-cell empty border, and the largest 4-connected piece of them.
struct RoomCrop {
  int h = 0;
  int w = 0;
  cv::Mat components;              // CV_32S component ids over the crop.
  int largest = 1;                 // Id of the largest piece.
  std::vector<std::uint8_t> mask;  // h * w, row-major: 1 in the largest piece.
};

RoomCrop CropLargestPiece(std::int32_t label, const RoomCells& rc, const LabelImage& image) {
  RoomCrop crop{.h = rc.max_r - rc.min_r + 3, .w = rc.max_c - rc.min_c + 3};
  const int h = crop.h;
  const int w = crop.w;
  cv::Mat cells(h, w, CV_8U, cv::Scalar(0));
  for (int r = rc.min_r; r <= rc.max_r; ++r) {
    for (int c = rc.min_c; c <= rc.max_c; ++c) {
      if (image.at(r, c) == label) cells.at<std::uint8_t>(r - rc.min_r + 1, c - rc.min_c + 1) = 1;
    }
  }
  cv::Mat stats;
  cv::Mat centroids;
  const int n =
      cv::connectedComponentsWithStats(cells, crop.components, stats, centroids, 4, CV_32S);
  for (int i = 2; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(crop.largest, cv::CC_STAT_AREA)) {
      crop.largest = i;
    }
  }
  crop.mask.assign(static_cast<std::size_t>(h) * static_cast<std::size_t>(w), 0);
  for (int r = 0; r < h; ++r) {
    const int* cr = crop.components.ptr<int>(r);
    for (int c = 0; c < w; ++c) {
      if (cr[c] == crop.largest) crop.mask[At(r, c, w)] = 1;
    }
  }
  return crop;
}

// Label point: clearance maximum in the largest piece (first in row-major order on ties).
// `clearance` as for BuildRoom. Thread-safe (reads only).
Cell FindLabelCell(const RoomCrop& crop, const RoomCells& rc, const LabelImage& image,
                   const GridFrame& frame, const cv::Mat& clearance) {
  const int h = crop.h;
  const int w = crop.w;
  cv::Mat local_clearance;
  if (clearance.empty()) {
    cv::Mat interior(h, w, CV_8U);
    for (int r = 0; r < h; ++r) {
      auto* p = interior.ptr<std::uint8_t>(r);
      const int gr = r - 1 + rc.min_r;
      for (int c = 0; c < w; ++c) {
        const int gc = c - 1 + rc.min_c;
        // Beyond the map: not a cell, so nothing to measure from (as in the whole grid).
        p[c] = gr < 0 || gc < 0 || gr >= frame.rows || gc >= frame.cols
                   ? 255
                   : InteriorValue(image, gr, gc);
      }
    }
    cv::distanceTransform(interior, local_clearance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  }
  float best_clear = -1.0F;
  Cell cell{};
  for (int r = 0; r < h; ++r) {
    const int* cr = crop.components.ptr<int>(r);
    for (int c = 0; c < w; ++c) {
      if (cr[c] != crop.largest) continue;
      const Cell g{r - 1 + rc.min_r, c - 1 + rc.min_c};  // A room cell: inside the grid.
      const float d =
          clearance.empty() ? local_clearance.at<float>(r, c) : clearance.at<float>(g.row, g.col);
      if (d > best_clear) {
        best_clear = d;
        cell = g;
      }
    }
  }
  return cell;
}

// The traced outline in world coordinates: outer loop CCW, holes CW in a deterministic order.
struct RoomOutline {
  CgalPolygon outer;
  std::vector<CgalPolygon> holes;
};

// Outer loop: largest absolute area. In image coordinates (v down) the traced loops keep
// the inside on the right; in world coordinates (y up) that is CCW for the outer loop.
RoomOutline WorldOutline(const std::vector<Loop>& loops, const RoomCells& rc,
                         const GridFrame& frame) {
  std::size_t outer = 0;
  double outer_area = std::abs(LoopArea(loops[0]));
  for (std::size_t i = 1; i < loops.size(); ++i) {
    const double area = std::abs(LoopArea(loops[i]));
    if (area > outer_area) {
      outer = i;
      outer_area = area;
    }
  }
  auto to_world = [&](const Loop& loop) {
    CgalPolygon p;
    for (const auto& q : loop) {
      const Point2 wpt = frame.ImageToWorld(
          {static_cast<double>(q[0] + rc.min_c - 1), static_cast<double>(q[1] + rc.min_r - 1)});
      p.push_back(CgalPoint(wpt.x, wpt.y));
    }
    return p;
  };
  RoomOutline outline{.outer = to_world(loops[outer])};
  if (outline.outer.orientation() == CGAL::CLOCKWISE) outline.outer.reverse_orientation();
  for (std::size_t i = 0; i < loops.size(); ++i) {
    if (i == outer) continue;
    CgalPolygon hole = to_world(loops[i]);
    if (hole.orientation() == CGAL::COUNTERCLOCKWISE) hole.reverse_orientation();
    outline.holes.push_back(std::move(hole));
  }
  // Holes in a deterministic order: by their first vertex (top-left-most).
  const auto top_left = [](const CgalPolygon& poly) {
    return *std::min_element(poly.vertices_begin(), poly.vertices_end(), [](auto& p, auto& q) {
      return p.y() != q.y() ? p.y() > q.y() : p.x() < q.x();
    });
  };
  std::sort(outline.holes.begin(), outline.holes.end(),
            [&](const CgalPolygon& a, const CgalPolygon& b) {
              const auto la = top_left(a);
              const auto lb = top_left(b);
              return la.y() != lb.y() ? la.y() > lb.y() : la.x() < lb.x();
            });
  return outline;
}

// An axis-aligned box in world metres.
struct Box {
  double x0 = 0.0;
  double y0 = 0.0;
  double x1 = 0.0;
  double y1 = 0.0;

  [[nodiscard]] bool Overlaps(const Box& o) const {
    return x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1;
  }
};

Box BoxAround(const CgalPoint& a, const CgalPoint& b, double margin) {
  return {.x0 = std::min(a.x(), b.x()) - margin,
          .y0 = std::min(a.y(), b.y()) - margin,
          .x1 = std::max(a.x(), b.x()) + margin,
          .y1 = std::max(a.y(), b.y()) + margin};
}

Box BoxAround(const CgalPolygon& ring, double margin) {
  const CGAL::Bbox_2 b = ring.bbox();
  return {.x0 = b.xmin() - margin,
          .y0 = b.ymin() - margin,
          .x1 = b.xmax() + margin,
          .y1 = b.ymax() + margin};
}

// The edges of a ring in a uniform grid of buckets over its box (compressed rows), for finding
// the edges near a small box quickly.
class EdgeBuckets {
 public:
  EdgeBuckets(const CgalPolygon& ring, double margin)
      : ring_(ring.vertices_begin(), ring.vertices_end()), margin_(margin) {
    box_ = BoxAround(ring, margin);
    constexpr double kMaxBucketsPerSide = 256.0;
    size_ = std::max({(box_.x1 - box_.x0) / kMaxBucketsPerSide,
                      (box_.y1 - box_.y0) / kMaxBucketsPerSide, margin, 1e-9});
    nx_ = static_cast<int>((box_.x1 - box_.x0) / size_) + 1;
    ny_ = static_cast<int>((box_.y1 - box_.y0) / size_) + 1;
    start_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) + 1, 0);
    ForEachEdgeBucket([&](std::size_t bucket, std::size_t) { ++start_[bucket + 1]; });
    for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
    edges_.resize(start_.back());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    ForEachEdgeBucket([&](std::size_t bucket, std::size_t edge) { edges_[fill[bucket]++] = edge; });
  }

  // True if some edge's box (grown by the margin) overlaps `box`.
  [[nodiscard]] bool AnyEdgeNear(const Box& box) const {
    if (!box.Overlaps(box_)) return false;
    const auto [cx0, cx1] = Cells(box.x0, box.x1, box_.x0, nx_);
    const auto [cy0, cy1] = Cells(box.y0, box.y1, box_.y0, ny_);
    for (int cy = cy0; cy <= cy1; ++cy) {
      for (int cx = cx0; cx <= cx1; ++cx) {
        const std::size_t bucket = Bucket(cx, cy);
        for (std::size_t k = start_[bucket]; k < start_[bucket + 1]; ++k) {
          if (EdgeBox(edges_[k]).Overlaps(box)) return true;
        }
      }
    }
    return false;
  }

 private:
  [[nodiscard]] Box EdgeBox(std::size_t k) const {
    return BoxAround(ring_[k], ring_[(k + 1) % ring_.size()], margin_);
  }
  [[nodiscard]] std::size_t Bucket(int cx, int cy) const {
    return static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(cx);
  }
  // The bucket range [first, last] that [lo, hi] covers, clamped to the grid.
  [[nodiscard]] std::pair<int, int> Cells(double lo, double hi, double origin, int n) const {
    const auto cell = [&](double v) {
      return std::clamp(static_cast<int>(std::floor((v - origin) / size_)), 0, n - 1);
    };
    return {cell(lo), cell(hi)};
  }
  template <class Visit>
  void ForEachEdgeBucket(Visit&& visit) const {
    for (std::size_t k = 0; k < ring_.size(); ++k) {
      const Box e = EdgeBox(k);
      const auto [cx0, cx1] = Cells(e.x0, e.x1, box_.x0, nx_);
      const auto [cy0, cy1] = Cells(e.y0, e.y1, box_.y0, ny_);
      for (int cy = cy0; cy <= cy1; ++cy) {
        for (int cx = cx0; cx <= cx1; ++cx) visit(Bucket(cx, cy), k);
      }
    }
  }

  std::vector<CgalPoint> ring_;
  double margin_;
  Box box_;
  double size_ = 1.0;
  int nx_ = 1;
  int ny_ = 1;
  std::vector<std::size_t> start_;
  std::vector<std::size_t> edges_;
};

// Groups of rings that may interact while the outline is simplified within `tolerance` (see
// ChooseRoomPolygon): ring 0 is the outer boundary, ring i + 1 hole i. Two rings are linked when
// their boxes grown by the tolerance (and a small margin) overlap, for the outer boundary the
// grown boxes of its edges; a group is a connected set of links. Returns each ring's group, the
// outer boundary's group is 0, the others are numbered in ring order.
std::vector<std::size_t> InteractingRingGroups(const RoomOutline& outline, double tolerance) {
  const double margin = tolerance + 1e-6;
  const std::size_t n = outline.holes.size() + 1;
  std::vector<Box> boxes{BoxAround(outline.outer, margin)};
  boxes.reserve(n);
  for (const CgalPolygon& hole : outline.holes) boxes.push_back(BoxAround(hole, margin));
  std::vector<std::size_t> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = i;
  const auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const auto link = [&](std::size_t a, std::size_t b) {
    const std::size_t ra = root(a);
    const std::size_t rb = root(b);
    parent[std::max(ra, rb)] = std::min(ra, rb);
  };
  // Holes against holes: a sweep in the order of the boxes' left sides.
  std::vector<std::size_t> order(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) order[i] = i + 1;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return boxes[a].x0 < boxes[b].x0; });
  for (std::size_t a = 0; a < order.size(); ++a) {
    const Box& box_a = boxes[order[a]];
    for (std::size_t b = a + 1; b < order.size() && boxes[order[b]].x0 <= box_a.x1; ++b) {
      if (box_a.Overlaps(boxes[order[b]])) link(order[a], order[b]);
    }
  }
  const EdgeBuckets outer_edges(outline.outer, margin);
  for (std::size_t i = 1; i < n; ++i) {
    if (outer_edges.AnyEdgeNear(boxes[i])) link(0, i);
  }
  std::vector<std::size_t> group(n);
  std::vector<std::size_t> group_of_root(n, n);
  std::size_t groups = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t& g = group_of_root[root(i)];
    if (g == n) g = groups++;
    group[i] = g;
  }
  return group;
}

// `rings` simplified together, as CGAL's simplify of a polygon with holes does it (one
// constrained triangulation, one priority queue), for any number of closed rings.
template <class Cost, class Stop>
std::vector<CgalPolygon> SimplifyRings(const std::vector<const CgalPolygon*>& rings,
                                       const Cost& cost, const Stop& stop) {
  using Vb = PS::Vertex_base_2<Kernel>;
  using Fb = CGAL::Constrained_triangulation_face_base_2<Kernel>;
  using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
  using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
  using Pct = CGAL::Constrained_triangulation_plus_2<Cdt>;
  Pct pct;
  std::vector<typename Pct::Constraint_id> ids;
  ids.reserve(rings.size());
  for (const CgalPolygon* ring : rings) ids.push_back(pct.insert_constraint(*ring));
  PS::Polyline_simplification_2<Pct, Cost, Stop> simplifier(pct, cost, stop);
  while (simplifier()) {
  }
  std::vector<CgalPolygon> out(rings.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    // The constraint of a closed ring ends with its first vertex again.
    auto it = pct.vertices_in_constraint_begin(ids[i]);
    const auto end = pct.vertices_in_constraint_end(ids[i]);
    for (auto next = std::next(it); next != end; it = next++) out[i].push_back((*it)->point());
  }
  return out;
}

// visit(g) for every group g of `member_rings` (the rings of each group), the groups with the
// most rings first. A room with many rings (thousands of clutter specks) shares them with one
// more thread unless `threads` == 1 or none can be started: the groups are independent and
// each writes only its own rings, so the result does not depend on the threads. Exceptions
// from visit (CGAL, allocation) are rethrown on the calling thread.
template <class Visit>
void ForEachGroup(const std::vector<std::vector<std::size_t>>& member_rings, int threads,
                  const Visit& visit) {
  std::vector<std::size_t> order(member_rings.size());
  for (std::size_t g = 0; g < order.size(); ++g) order[g] = g;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return member_rings[a].size() > member_rings[b].size();
  });
  std::atomic<std::size_t> next{0};
  auto take = [&] {
    for (std::size_t i = next.fetch_add(1); i < order.size(); i = next.fetch_add(1)) {
      visit(order[i]);
    }
  };
  std::size_t rings = 0;
  for (const auto& members : member_rings) rings += members.size();
  constexpr std::size_t kSharedRings = 256;  // Below this a thread costs more than it saves.
  std::future<void> helper;
  if (threads != 1 && member_rings.size() > 1 && rings >= kSharedRings) {
    try {
      helper = std::async(std::launch::async, take);
    } catch (const std::system_error&) {
      // No thread: all groups on this one.
    }
  }
  try {
    take();
  } catch (...) {
    next = order.size();  // The helper stops after its current group.
    if (helper.valid()) helper.wait();
    throw;
  }
  if (helper.valid()) helper.get();
}

// The outline simplified within simplify_tolerance_m if the result is still a valid room
// polygon around the label point, else the exact outline.
//
// Rings that cannot interact are simplified apart (InteractingRingGroups), which gives the same
// rings as simplifying all of them together and is much faster: CGAL's constraint hierarchy
// grows superlinearly with the number of rings, and a room on a SLAM map holds thousands of
// specks of clutter. Why it is the same: removing vertex v between u and w replaces the path
// u-v-w by the chord u-w, and CGAL allows it unless another vertex lies in the triangle u-v-w.
// The triangle lies within the tolerance of the chord (v does, as the cost is at most
// tolerance^2), and the chord within the tolerance of the ring's original points between u and
// w, so the triangle lies inside the ring's box grown by the tolerance. Rings of different
// groups never have a vertex in one another's triangles, so each ring's removals depend only
// on its own group's costs (ties broken by the same global vertex ranks) and stop when the
// group's cheapest cost exceeds the tolerance, as in the joint run.
CgalPolygonWithHoles ChooseRoomPolygon(const RoomOutline& outline, Point2 label_point,
                                       const RoomGraphConfig& config) {
  CgalPolygonWithHoles exact(outline.outer, outline.holes.begin(), outline.holes.end());
  if (config.simplify_tolerance_m <= 0.0) return exact;
  const double tol2 = config.simplify_tolerance_m * config.simplify_tolerance_m;
  std::vector<CgalPoint> points(outline.outer.vertices_begin(), outline.outer.vertices_end());
  for (const CgalPolygon& hole : outline.holes) {
    points.insert(points.end(), hole.vertices_begin(), hole.vertices_end());
  }
  std::sort(points.begin(), points.end(), RankedSquaredDistanceCost::LessXy);
  const RankedSquaredDistanceCost cost(&points, tol2);
  const PS::Stop_above_cost_threshold stop(tol2);
  const std::vector<std::size_t> group =
      InteractingRingGroups(outline, config.simplify_tolerance_m);
  const std::size_t groups = *std::max_element(group.begin(), group.end()) + 1;
  std::vector<std::vector<const CgalPolygon*>> members(groups);
  std::vector<std::vector<std::size_t>> member_rings(groups);
  for (std::size_t i = 0; i < group.size(); ++i) {
    members[group[i]].push_back(i == 0 ? &outline.outer : &outline.holes[i - 1]);
    member_rings[group[i]].push_back(i);
  }
  std::vector<CgalPolygon> rings(group.size());
  ForEachGroup(member_rings, config.threads, [&](std::size_t g) {
    std::vector<CgalPolygon> simplified = SimplifyRings(members[g], cost, stop);
    for (std::size_t k = 0; k < simplified.size(); ++k) {
      rings[member_rings[g][k]] = simplified[k];  // Polygon_2 has no move assignment.
    }
  });
  CgalPolygonWithHoles simplified(rings[0], rings.begin() + 1, rings.end());
  if (ValidRoomPolygon(simplified, label_point)) return simplified;
  return exact;
}

// The polygon, area, centroid and label point of room k (label k + 1). `clearance`: the
// distance transform of InteriorValue over the grid, or empty: then it is computed on the
// room's crop (the bounding box and a one-cell ring), which gives the same values for the
// room's cells: the nearest zero of a room cell lies in the room's bounding box (walking from
// the cell towards any farther zero, the last cell of the room before leaving it is an edge
// cell of the room, and closer). Thread-safe (reads only).
Result<Room> BuildRoom(int k, const RoomCells& rc, const LabelImage& image, const GridFrame& frame,
                       const cv::Mat& clearance, const RoomGraphConfig& config) {
  const double res = frame.resolution_m;
  RoomCrop crop = CropLargestPiece(k + 1, rc, image);
  // The label point is independent of the boundary work below, so a large room computes it on
  // another thread.
  auto find_label_cell = [&]() -> Cell { return FindLabelCell(crop, rc, image, frame, clearance); };
  constexpr std::int64_t kConcurrentLabelPointCells = 200000;
  std::future<Cell> label_cell_future;
  if (config.threads != 1 && rc.count >= kConcurrentLabelPointCells) {
    try {
      label_cell_future = std::async(std::launch::async, find_label_cell);
    } catch (const std::system_error&) {
      // No thread: computed below on this one.
    }
  }
  auto label_cell_now = [&]() -> Cell {
    return label_cell_future.valid() ? label_cell_future.get() : find_label_cell();
  };
  RemoveSaddles(crop.mask, crop.h, crop.w);
  const std::vector<Loop> loops = TraceLoops(crop.mask, crop.h, crop.w);
  if (loops.empty()) {
    return MakeError(ErrorCode::kInternal, "BuildRoomGraph: room ", k + 1,
                     ": boundary tracing found no loop");
  }
  const RoomOutline outline = WorldOutline(loops, rc, frame);
  const Point2 label_point = frame.CellCenter(label_cell_now());
  const CgalPolygonWithHoles chosen = ChooseRoomPolygon(outline, label_point, config);
  if (!ValidRoomPolygon(chosen, label_point)) {
    return MakeError(ErrorCode::kInternal, "BuildRoomGraph: room ", k + 1,
                     ": traced polygon is not valid (simple, CCW outer, CW holes) or does "
                     "not contain its label point");
  }
  Room room;
  room.id = RoomId{k};
  room.number = k + 1;
  room.polygon = ToPolygonWithHoles(chosen);
  room.area_m2 = static_cast<double>(rc.count) * res * res;
  room.centroid = {.x = rc.sum_x / static_cast<double>(rc.count),
                   .y = rc.sum_y / static_cast<double>(rc.count)};
  room.label_point = label_point;
  return room;
}

// The nearest-room partition of the grid near the rooms and the boundary it has between rooms,
// for the adjacency (see the file comment).
struct NearestRooms {
  // Per cell: the label of the nearest room cell (OpenCV's 5x5 chamfer distance with pixel
  // labels) if that distance is at most half_gap_cells, else 0.
  std::vector<std::int32_t> room;
  double half_gap_cells = 0.0;
  // (a, b) label pairs, a < b: number of cell edges between their parts within the half gap.
  std::map<std::pair<std::int32_t, std::int32_t>, std::int64_t> shared;
};

// Which blocks of kBlock x kBlock cells hold a room cell: a cheap test for a tile's margin box.
class RoomBlocks {
 public:
  static constexpr int kBlock = 16;

  explicit RoomBlocks(const LabelImage& image)
      : block_cols_((image.cols + kBlock - 1) / kBlock),
        has_room_(static_cast<std::size_t>((image.rows + kBlock - 1) / kBlock) *
                      static_cast<std::size_t>(block_cols_),
                  0) {
    for (int r = 0; r < image.rows; ++r) {
      const std::int32_t* lab =
          &image.data[static_cast<std::size_t>(r) * static_cast<std::size_t>(image.cols)];
      std::uint8_t* blocks =
          &has_room_[static_cast<std::size_t>(r / kBlock) * static_cast<std::size_t>(block_cols_)];
      for (int c = 0; c < image.cols; ++c) {
        if (lab[c] != 0) blocks[c / kBlock] = 1;
      }
    }
  }

  // Whether any cell of [r0, r1) x [c0, c1) may be a room cell (its block holds one).
  bool Any(int r0, int r1, int c0, int c1) const {
    for (int br = r0 / kBlock; br <= (r1 - 1) / kBlock; ++br) {
      for (int bc = c0 / kBlock; bc <= (c1 - 1) / kBlock; ++bc) {
        if (has_room_[static_cast<std::size_t>(br) * static_cast<std::size_t>(block_cols_) +
                      static_cast<std::size_t>(bc)] != 0) {
          return true;
        }
      }
    }
    return false;
  }

 private:
  int block_cols_;
  std::vector<std::uint8_t> has_room_;
};

// The chamfer transform of one box of the label image: per cell of the box the distance to
// and the seed index of the nearest room cell, and the room label of each seed index.
struct BoxTransform {
  cv::Mat dist;   // CV_32F, box-sized, cells.
  cv::Mat seeds;  // CV_32S, box-sized.
  std::vector<std::int32_t> room_of_seed;
};

// Throws cv::Exception.
BoxTransform NearestInBox(const LabelImage& image, int r0, int r1, int c0, int c1) {
  cv::Mat not_room(r1 - r0, c1 - c0, CV_8U);
  for (int r = r0; r < r1; ++r) {
    auto* p = not_room.ptr<std::uint8_t>(r - r0);
    for (int c = c0; c < c1; ++c) p[c - c0] = image.at(r, c) == 0 ? 255 : 0;
  }
  BoxTransform out;
  cv::distanceTransform(not_room, out.dist, out.seeds, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  for (int r = r0; r < r1; ++r) {
    const int* v = out.seeds.ptr<int>(r - r0);
    for (int c = c0; c < c1; ++c) {
      const std::int32_t l = image.at(r, c);
      if (l == 0) continue;
      const auto sd = static_cast<std::size_t>(v[c - c0]);
      if (out.room_of_seed.size() <= sd) out.room_of_seed.resize(sd + 1, 0);
      out.room_of_seed[sd] = l;
    }
  }
  return out;
}

// Per cell the label of the nearest room cell within `half_gap_cells`, else 0 (NearestRooms).
// The transform runs tile by tile, each tile with a margin wider than the half gap, and tiles
// with no room cell within the margin are skipped (the unknown outside, thick walls): a cell
// at chamfer distance d <= half gap from its nearest room cell is reached by a chamfer path
// inside the box of the two (chamfer distance >= Chebyshev distance), so the margin holds all
// the transform needs to give that cell the same distance and label as on the whole grid.
// Throws cv::Exception.
std::vector<std::int32_t> NearestRoomCells(const LabelImage& image, double half_gap_cells) {
  constexpr int kTile = 256;
  const int rows = image.rows;
  const int cols = image.cols;
  std::vector<std::int32_t> nearest(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols),
                                    0);
  const int margin = static_cast<int>(std::ceil(half_gap_cells)) + 4;
  const RoomBlocks blocks(image);
  for (int tr = 0; tr < rows; tr += kTile) {
    for (int tc = 0; tc < cols; tc += kTile) {
      const int r0 = std::max(0, tr - margin), r1 = std::min(rows, tr + kTile + margin);
      const int c0 = std::max(0, tc - margin), c1 = std::min(cols, tc + kTile + margin);
      if (!blocks.Any(r0, r1, c0, c1)) continue;
      const BoxTransform box = NearestInBox(image, r0, r1, c0, c1);
      for (int r = tr; r < std::min(rows, tr + kTile); ++r) {
        const int* v = box.seeds.ptr<int>(r - r0);
        const float* d = box.dist.ptr<float>(r - r0);
        std::int32_t* o = &nearest[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols)];
        for (int c = tc; c < std::min(cols, tc + kTile); ++c) {
          if (static_cast<double>(d[c - c0]) > half_gap_cells) continue;
          const auto sd = static_cast<std::size_t>(v[c - c0]);
          o[c] = sd < box.room_of_seed.size() ? box.room_of_seed[sd] : 0;
        }
      }
    }
  }
  return nearest;
}

// (a, b) label pairs, a < b: the number of 4-neighbour cell edges between their cells.
std::map<std::pair<std::int32_t, std::int32_t>, std::int64_t> SharedEdges(
    const std::vector<std::int32_t>& nearest, int rows, int cols) {
  std::map<std::pair<std::int32_t, std::int32_t>, std::int64_t> shared;
  auto consider = [&](std::size_t i, std::size_t j) {
    const std::int32_t a = nearest[i];
    const std::int32_t b = nearest[j];
    if (a == 0 || b == 0 || a == b) return;
    ++shared[{std::min(a, b), std::max(a, b)}];
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const auto i = static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) +
                     static_cast<std::size_t>(c);
      if (c + 1 < cols) consider(i, i + 1);
      if (r + 1 < rows) consider(i, i + static_cast<std::size_t>(cols));
    }
  }
  return shared;
}

// Throws cv::Exception (caught by the caller). Thread-safe (reads only).
NearestRooms ComputeNearestRooms(const LabelImage& image, const GridFrame& frame, int k_rooms,
                                 const RoomGraphConfig& config) {
  NearestRooms out;
  out.half_gap_cells = 0.5 * config.adjacency_max_gap_m / frame.resolution_m + 0.5;
  if (k_rooms > 0) {
    out.room = NearestRoomCells(image, out.half_gap_cells);
  } else {
    out.room.assign(frame.size(), 0);
  }
  out.shared = SharedEdges(out.room, frame.rows, frame.cols);
  return out;
}

}  // namespace

std::string InferRoomType(std::string_view text) {
  // Alphabetic words, lower case, in order.
  std::vector<std::string> words;
  std::string current;
  for (char ch : ToLower(text)) {
    if (std::isalpha(static_cast<unsigned char>(ch))) {
      current += ch;
    } else if (!current.empty()) {
      words.push_back(current);
      current.clear();
    }
  }
  if (!current.empty()) words.push_back(current);
  static const std::vector<std::pair<std::string, std::string>> kWords = {
      {"kitchen", "kitchen"},        {"kitchenette", "kitchen"}, {"bedroom", "bedroom"},
      {"bedrooms", "bedroom"},       {"bed", "bedroom"},         {"bathroom", "bathroom"},
      {"bath", "bathroom"},          {"wc", "bathroom"},         {"toilet", "bathroom"},
      {"toilets", "bathroom"},       {"restroom", "bathroom"},   {"shower", "bathroom"},
      {"lavatory", "bathroom"},      {"living", "living room"},  {"lounge", "living room"},
      {"livingroom", "living room"}, {"dining", "dining room"},  {"office", "office"},
      {"study", "office"},           {"hallway", "hallway"},     {"hall", "hallway"},
      {"corridor", "hallway"},       {"entrance", "hallway"},    {"entry", "hallway"},
      {"foyer", "hallway"},          {"lobby", "hallway"},
  };
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (words[i] == "tv" && i + 1 < words.size() && words[i + 1] == "room") return "living room";
    if (words[i] == "family" && i + 1 < words.size() && words[i + 1] == "room")
      return "living room";
    for (const auto& [word, type] : kWords) {
      if (words[i] == word) return type;
    }
  }
  return "";
}

Status Validate(const RoomGraphConfig& config) {
  auto check = [](const char* field, double v) -> Status {
    if (!std::isfinite(v) || v < 0.0) {
      return MakeError(ErrorCode::kInvalidArgument, "RoomGraphConfig.", field, " = ",
                       std::to_string(v), ": must be finite and >= 0");
    }
    return OkStatus();
  };
  RN_RETURN_IF_ERROR(check("simplify_tolerance_m", config.simplify_tolerance_m));
  RN_RETURN_IF_ERROR(check("adjacency_max_gap_m", config.adjacency_max_gap_m));
  RN_RETURN_IF_ERROR(check("min_shared_boundary_m", config.min_shared_boundary_m));
  if (config.threads < 0 || config.threads > 256) {
    return MakeError(ErrorCode::kInvalidArgument, "RoomGraphConfig.threads = ", config.threads,
                     ": must be in 0..256");
  }
  return OkStatus();
}

namespace {

// Per room: cell count, centroid sums and bounding box.
// Errors: kInvalidArgument (a label outside 1..k_rooms, a room with no cells).
Result<std::vector<RoomCells>> GatherRoomCells(const LabelImage& image, const GridFrame& frame,
                                               int k_rooms) {
  std::vector<RoomCells> cells(static_cast<std::size_t>(k_rooms));
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      const std::int32_t l = image.at(r, c);
      if (l == 0) continue;
      if (l < 0 || l > k_rooms) {
        return MakeError(ErrorCode::kInvalidArgument, "BuildRoomGraph: label ", l, " at cell (", r,
                         ", ", c, ") is outside 1..room_count = ", k_rooms);
      }
      auto& rc = cells[static_cast<std::size_t>(l - 1)];
      const Point2 p = frame.CellCenter({r, c});
      ++rc.count;
      rc.sum_x += p.x;
      rc.sum_y += p.y;
      rc.min_r = std::min(rc.min_r, r);
      rc.min_c = std::min(rc.min_c, c);
      rc.max_r = std::max(rc.max_r, r);
      rc.max_c = std::max(rc.max_c, c);
    }
  }
  for (int k = 0; k < k_rooms; ++k) {
    if (cells[static_cast<std::size_t>(k)].count == 0) {
      return MakeError(ErrorCode::kInvalidArgument, "BuildRoomGraph: room ", k + 1,
                       " has no cells in the label image");
    }
  }
  return cells;
}

// BuildRoom with OpenCV and CGAL exceptions turned into kInternal errors.
Result<Room> BuildRoomCaught(std::size_t k, const RoomCells& rc, const LabelImage& image,
                             const GridFrame& frame, const cv::Mat& clearance,
                             const RoomGraphConfig& config) {
  const int number = static_cast<int>(k) + 1;
  try {
    return BuildRoom(static_cast<int>(k), rc, image, frame, clearance, config);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "BuildRoomGraph: room ", number, ": OpenCV: ", e.what());
  } catch (const std::exception& e) {  // CGAL::Failure_exception is a std::logic_error.
    return MakeError(ErrorCode::kInternal, "BuildRoomGraph: room ", number, ": CGAL: ", e.what());
  }
}

Result<NearestRooms> ComputeNearestRoomsCaught(const LabelImage& image, const GridFrame& frame,
                                               int k_rooms, const RoomGraphConfig& config) {
  try {
    return ComputeNearestRooms(image, frame, k_rooms, config);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "BuildRoomGraph: OpenCV: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "BuildRoomGraph: out of memory");
  }
}

// Clearance inside rooms (distance to the nearest cell of another label or none): computed on
// each room's crop inside BuildRoom (in parallel), unless the crops together are larger than
// the grid; then once for the whole grid here. The values are the same either way. Empty if
// the crops are used.
Result<cv::Mat> WholeGridClearance(const LabelImage& image, const GridFrame& frame,
                                   const std::vector<RoomCells>& cells) {
  double crop_cells = 0.0;
  for (const RoomCells& rc : cells) {
    crop_cells += static_cast<double>(rc.max_r - rc.min_r + 3) * (rc.max_c - rc.min_c + 3);
  }
  cv::Mat clearance;
  try {
    if (crop_cells > static_cast<double>(frame.size())) {
      cv::Mat interior(frame.rows, frame.cols, CV_8U);
      for (int r = 0; r < frame.rows; ++r) {
        auto* p = interior.ptr<std::uint8_t>(r);
        for (int c = 0; c < frame.cols; ++c) p[c] = InteriorValue(image, r, c);
      }
      cv::distanceTransform(interior, clearance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    }
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "BuildRoomGraph: OpenCV: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "BuildRoomGraph: out of memory");
  }
  return clearance;
}

struct RoomsAndPartition {
  std::vector<Room> rooms;  // Index k: room k.
  NearestRooms nearest;
};

// Two independent halves run concurrently: the room polygons (one room at a time, largest
// first, on every thread) and the nearest-room partition for the adjacency (on one thread,
// which then helps with the rooms). Each room's result has its own slot, so the graph does not
// depend on the number of threads. Errors: the clearance's, the partition's, else the first
// failing room's in room order.
Result<RoomsAndPartition> BuildRoomsAndPartition(const std::vector<RoomCells>& cells,
                                                 const LabelImage& image, const GridFrame& frame,
                                                 const RoomGraphConfig& config) {
  const std::size_t room_count = cells.size();
  const int k_rooms = static_cast<int>(room_count);
  std::vector<std::optional<Result<Room>>> results(room_count);
  std::vector<std::size_t> order(room_count);
  for (std::size_t k = 0; k < room_count; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cells[a].count > cells[b].count; });
  std::atomic<std::size_t> next_room{0};
  std::optional<Result<cv::Mat>> clearance;
  std::latch clearance_ready(1);
  auto take_rooms = [&] {
    clearance_ready.wait();
    if (!clearance->has_value()) return;
    for (std::size_t i = next_room.fetch_add(1); i < room_count; i = next_room.fetch_add(1)) {
      const std::size_t k = order[i];
      results[k] = BuildRoomCaught(k, cells[k], image, frame, **clearance, config);
    }
  };
  std::optional<Result<NearestRooms>> nearest;
  auto partition = [&] { nearest = ComputeNearestRoomsCaught(image, frame, k_rooms, config); };
  const int threads = config.threads > 0
                          ? config.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> helpers;
  bool partitioned = false;
  if (threads > 1) {
    try {
      helpers.emplace_back([&] {
        partition();
        take_rooms();
      });
      partitioned = true;
      for (int t = 2; t < threads && static_cast<std::size_t>(t) < room_count; ++t) {
        helpers.emplace_back(take_rooms);
      }
    } catch (const std::system_error&) {
      // No more threads: the calling thread does the rest.
    }
  }
  clearance = WholeGridClearance(image, frame, cells);
  clearance_ready.count_down();
  take_rooms();
  if (!partitioned) partition();
  for (std::thread& t : helpers) t.join();
  if (!clearance->has_value()) return std::move(*clearance).error();
  if (!nearest->has_value()) return std::move(*nearest).error();
  RoomsAndPartition out{.nearest = std::move(**nearest)};
  for (std::size_t k = 0; k < room_count; ++k) {
    if (!results[k]->has_value()) return std::move(*results[k]).error();
    out.rooms.push_back(std::move(**results[k]));
  }
  return out;
}

// The nearest room's label (within half a gap) at world point p, or 0.
std::int32_t NearestRoomAt(const NearestRooms& nearest, const GridFrame& frame, Point2 p) {
  const auto cell = frame.WorldToCell(p);
  if (!cell) return 0;
  return nearest.room[frame.Index(*cell)];
}

// Adjacency from shared boundaries of at least min_shared_boundary_m, plus the rooms on either
// side of each door's midpoint (one cell along its normal), sorted by (a, b).
std::vector<RoomAdjacency> BuildAdjacency(const NearestRooms& nearest,
                                          const std::vector<Segment2>& doors,
                                          const GridFrame& frame, const RoomGraphConfig& config) {
  const double res = frame.resolution_m;
  std::vector<RoomAdjacency> adjacency;
  std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> edge_index;
  for (const auto& [pair, count] : nearest.shared) {
    const double len = static_cast<double>(count) * res;
    if (len < config.min_shared_boundary_m) continue;
    edge_index[pair] = adjacency.size();
    adjacency.push_back(RoomAdjacency{
        .a = RoomId{pair.first - 1}, .b = RoomId{pair.second - 1}, .shared_boundary_m = len});
  }
  for (const Segment2& door : doors) {
    const Point2 mid = (door.a + door.b) * 0.5;
    const Point2 dir = door.b - door.a;
    const double len = Norm(dir);
    if (len <= 0.0) continue;
    const Point2 normal{.x = -dir.y / len * res, .y = dir.x / len * res};
    const std::int32_t a = NearestRoomAt(nearest, frame, mid + normal);
    const std::int32_t b = NearestRoomAt(nearest, frame, mid - normal);
    if (a == 0 || b == 0 || a == b) continue;
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    auto it = edge_index.find(key);
    if (it == edge_index.end()) {
      it = edge_index.emplace(key, adjacency.size()).first;
      adjacency.push_back(RoomAdjacency{
          .a = RoomId{key.first - 1}, .b = RoomId{key.second - 1}, .shared_boundary_m = len});
    }
    adjacency[it->second].doors.push_back(door);
  }
  std::sort(adjacency.begin(), adjacency.end(), [](const RoomAdjacency& x, const RoomAdjacency& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  return adjacency;
}

// Names from text labels inside a room (nearest room within half a gap otherwise).
std::vector<Room> NameRooms(std::vector<Room> rooms, const std::vector<TextLabel>& labels,
                            const LabelImage& image, const NearestRooms& nearest,
                            const GridFrame& frame) {
  for (const TextLabel& text : labels) {
    const std::string name = Trim(text.text);
    if (name.empty()) continue;
    std::int32_t room = 0;
    if (const auto cell = frame.WorldToCell(text.position)) {
      room = image.at(*cell);
      if (room == 0) room = NearestRoomAt(nearest, frame, text.position);
    }
    if (room == 0) continue;
    Room& target = rooms[static_cast<std::size_t>(room - 1)];
    target.name = target.name.empty() ? name : target.name + " / " + name;
    if (target.type.empty()) target.type = InferRoomType(name);
  }
  return rooms;
}

}  // namespace

Result<RoomGraph> BuildRoomGraph(const OccupancyGrid& grid, const RoomSegmentation& segmentation,
                                 const std::vector<TextLabel>& labels,
                                 const RoomGraphConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (auto status = Validate(grid); !status)
    return WithContext(status.error(), "BuildRoomGraph: grid");
  const GridFrame& frame = grid.frame;
  const LabelImage& image = segmentation.labels;
  if (image.rows != frame.rows || image.cols != frame.cols || image.data.size() != frame.size()) {
    return MakeError(ErrorCode::kInvalidArgument, "BuildRoomGraph: label image is ", image.rows,
                     "x", image.cols, " but the grid is ", frame.rows, "x", frame.cols);
  }
  const int k_rooms = segmentation.room_count;
  if (k_rooms < 0) {
    return MakeError(ErrorCode::kInvalidArgument, "BuildRoomGraph: room_count = ", k_rooms);
  }
  RN_ASSIGN_OR_RETURN(const std::vector<RoomCells> cells, GatherRoomCells(image, frame, k_rooms));
  RN_ASSIGN_OR_RETURN(RoomsAndPartition built, BuildRoomsAndPartition(cells, image, frame, config));
  RoomGraph graph;
  graph.adjacency = BuildAdjacency(built.nearest, segmentation.doors, frame, config);
  graph.rooms = NameRooms(std::move(built.rooms), labels, image, built.nearest, frame);
  return graph;
}

}  // namespace reasonnavi::preprocess
