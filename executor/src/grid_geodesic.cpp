// 8-connected A* on the cost map's valid cells (see grid_geodesic.hpp).
#include "reasonnavi/executor/grid_geodesic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace reasonnavi::executor {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.4142135623730951;
// CostMap::SegmentValid's sample spacing (cost_map.cpp) [m].
constexpr double kSegmentSampleM = 0.05;
constexpr int kDr[8] = {-1, 1, 0, 0, -1, -1, 1, 1};
constexpr int kDc[8] = {0, 0, -1, 1, -1, 1, -1, 1};

struct Open {
  double f;
  double g;
  int index;
  bool operator>(const Open& o) const { return f != o.f ? f > o.f : g < o.g; }
};

// Per-cell step weight: +inf for invalid cells, else 1 + cost_share * (state cost - 1).
std::vector<double> CellWeights(const CostMap& cost, double cost_share, double relax_m) {
  const GridFrame& f = cost.frame();
  std::vector<double> w(f.size(), kInf);
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const Cell cell{r, c};
      if (!cost.IsValid(cell, relax_m)) continue;
      // The relaxed band has no state cost of its own: it costs what the valid edge costs.
      const double s = cost.StateCost(f.CellCenter(cell));
      w[f.Index(cell)] = 1.0 + cost_share * ((std::isfinite(s) ? s : 2.0) - 1.0);
    }
  }
  return w;
}

double Octile(Cell a, Cell b) {
  const double dr = std::abs(a.row - b.row);
  const double dc = std::abs(a.col - b.col);
  return std::max(dr, dc) + (kSqrt2 - 1.0) * std::min(dr, dc);
}

GridGeodesic TracePath(const GridFrame& f, const std::vector<int>& parent, int goal, double cost) {
  GridGeodesic out;
  out.cost = cost;
  for (int i = goal; i >= 0; i = parent[static_cast<std::size_t>(i)]) {
    out.cells.push_back({i / f.cols, i % f.cols});
  }
  std::reverse(out.cells.begin(), out.cells.end());
  for (std::size_t i = 1; i < out.cells.size(); ++i) {
    const bool diagonal =
        out.cells[i].row != out.cells[i - 1].row && out.cells[i].col != out.cells[i - 1].col;
    out.length_m += (diagonal ? kSqrt2 : 1.0) * f.resolution_m;
  }
  return out;
}

}  // namespace

std::optional<GridGeodesic> ShortestGridPath(const CostMap& cost, Point2 start, Point2 goal,
                                             GeodesicWeight weight, double relax_m) {
  return ShortestBlendedGridPath(cost, start, goal, weight == GeodesicWeight::kLength ? 0.0 : 1.0,
                                 relax_m);
}

std::optional<GridGeodesic> ShortestBlendedGridPath(const CostMap& cost, Point2 start, Point2 goal,
                                                    double cost_share, double relax_m) {
  const GridFrame& f = cost.frame();
  const Cell s = f.WorldToCellUnchecked(start);
  const Cell t = f.WorldToCellUnchecked(goal);
  if (!f.Contains(s) || !f.Contains(t) || !cost.IsValid(s, relax_m) || !cost.IsValid(t, relax_m))
    return std::nullopt;
  if (!(cost_share >= 0.0 && cost_share <= 1.0)) return std::nullopt;
  const std::vector<double> w = CellWeights(cost, cost_share, relax_m);
  std::vector<double> g(f.size(), kInf);
  std::vector<int> parent(f.size(), -1);
  std::vector<std::uint8_t> closed(f.size(), 0);
  std::priority_queue<Open, std::vector<Open>, std::greater<>> open;
  const int target = static_cast<int>(f.Index(t));
  g[f.Index(s)] = 0.0;
  open.push({Octile(s, t) * f.resolution_m, 0.0, static_cast<int>(f.Index(s))});
  std::int64_t expansions = 0;
  while (!open.empty()) {
    const Open cur = open.top();
    open.pop();
    const auto ci = static_cast<std::size_t>(cur.index);
    if (closed[ci] != 0) continue;
    closed[ci] = 1;
    ++expansions;
    if (cur.index == target) {
      GridGeodesic out = TracePath(f, parent, target, cur.g);
      out.expansions = expansions;
      return out;
    }
    const Cell c{cur.index / f.cols, cur.index % f.cols};
    for (int k = 0; k < 8; ++k) {
      const Cell n{c.row + kDr[k], c.col + kDc[k]};
      if (!f.Contains(n)) continue;
      const std::size_t ni = f.Index(n);
      if (closed[ni] != 0 || !std::isfinite(w[ni])) continue;
      if (k >= 4 && (!std::isfinite(w[f.Index({c.row + kDr[k], c.col})]) ||
                     !std::isfinite(w[f.Index({c.row, c.col + kDc[k]})])))
        continue;  // No corner cutting.
      const double step = (k >= 4 ? kSqrt2 : 1.0) * f.resolution_m * 0.5 * (w[ci] + w[ni]);
      const double ng = cur.g + step;
      if (ng >= g[ni]) continue;
      g[ni] = ng;
      parent[ni] = cur.index;
      open.push({ng + Octile(n, t) * f.resolution_m, ng, static_cast<int>(ni)});
    }
  }
  return std::nullopt;
}

std::vector<Point2> GeodesicPolyline(const GridFrame& frame, const std::vector<Cell>& path,
                                     Point2 start, Point2 goal) {
  std::vector<Point2> out{start};
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const int dr0 = path[i].row - path[i - 1].row;
    const int dc0 = path[i].col - path[i - 1].col;
    const int dr1 = path[i + 1].row - path[i].row;
    const int dc1 = path[i + 1].col - path[i].col;
    if (dr0 != dr1 || dc0 != dc1) out.push_back(frame.CellCenter(path[i]));
  }
  out.push_back(goal);
  return out;
}

bool SegmentValidTraced(const CostMap& cost, Point2 a, Point2 b) {
  const GridFrame& f = cost.frame();
  const double len = Distance(a, b);
  const int n = std::max(1, static_cast<int>(std::ceil(len / kSegmentSampleM)));
  const double spacing = len / n;
  // A point s from a sample is valid if the sample's cell distance - s - (two half cell
  // diagonals) - half a cell still exceeds the robot radius (IsValid's rule); the float
  // distance field gets a micrometre of slack.
  const double keep = cost.config().robot_radius_m + f.resolution_m * (kSqrt2 + 0.5) + 1e-6;
  int i = 0;
  while (i <= n) {
    const double t = static_cast<double>(i) / n;
    const Cell c = f.WorldToCellUnchecked(a + (b - a) * t);  // SegmentValid's sample i.
    if (!cost.IsValid(c)) return false;
    const double free_m = cost.Distance(c) - keep;
    const double skip = spacing > 0.0 ? std::floor(free_m / spacing) : 0.0;
    i += skip > static_cast<double>(n) ? n + 1 : std::max(1, static_cast<int>(skip));
  }
  return true;
}

BinaryMask Corridor(const GridFrame& frame, const std::vector<Cell>& path, double radius_m) {
  BinaryMask mask(frame.rows, frame.cols, 0);
  const int rc = static_cast<int>(std::ceil(radius_m / frame.resolution_m));
  const double r2 = (radius_m / frame.resolution_m) * (radius_m / frame.resolution_m);
  for (std::size_t i = 0; i < path.size(); ++i) {
    // Consecutive cells overlap almost entirely: stamp every few cells, and the last one.
    if (i % static_cast<std::size_t>(std::max(1, rc / 2)) != 0 && i + 1 != path.size()) continue;
    for (int dr = -rc; dr <= rc; ++dr) {
      for (int dc = -rc; dc <= rc; ++dc) {
        const Cell c{path[i].row + dr, path[i].col + dc};
        if (dr * dr + dc * dc <= r2 && frame.Contains(c)) mask.at(c) = 1;
      }
    }
  }
  return mask;
}

}  // namespace reasonnavi::executor
