#include "reasonnavi/core/grid_traversal.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <set>
#include <vector>

namespace reasonnavi {
namespace {

// Dyadic resolution and origin: crossing points of dyadic segments are computed exactly.
const GridFrame kFrame{.rows = 10, .cols = 20, .resolution_m = 0.5, .origin = {-2.0, 1.0}};

std::vector<Cell> Walk(const GridFrame& f, Point2 a, Point2 b) {
  std::vector<Cell> cells;
  TraverseSegment(f, a, b, [&](const CellSpan& s) {
    cells.push_back(s.cell);
    return true;
  });
  return cells;
}

// The supercover reference, independent of the walk: the cells WorldToCellUnchecked gives for
// the end points, for the midpoints between consecutive grid-line crossings and, with
// `at_crossings`, for the crossing points themselves (exact only for dyadic input, where they
// catch corner cells touched at a single point).
std::set<Cell> Reference(const GridFrame& f, Point2 a, Point2 b, bool at_crossings) {
  std::vector<double> ts{0.0, 1.0};
  auto add_crossings = [&](double from, double to) {
    const double lo = std::min(from, to), hi = std::max(from, to);
    for (double k = std::ceil(lo); k <= hi; k += 1.0) {
      if (to != from) ts.push_back(std::clamp((k - from) / (to - from), 0.0, 1.0));
    }
  };
  add_crossings((a.x - f.origin.x) / f.resolution_m, (b.x - f.origin.x) / f.resolution_m);
  add_crossings((a.y - f.origin.y) / f.resolution_m, (b.y - f.origin.y) / f.resolution_m);
  std::sort(ts.begin(), ts.end());
  auto at = [&](double t) { return f.WorldToCellUnchecked(a + (b - a) * t); };
  std::set<Cell> cells{at(0.0), at(1.0)};
  for (std::size_t i = 0; i < ts.size(); ++i) {
    if (at_crossings) cells.insert(at(ts[i]));
    if (i + 1 < ts.size() && ts[i + 1] > ts[i]) cells.insert(at(0.5 * (ts[i] + ts[i + 1])));
  }
  return cells;
}

// Order and shape: starts in a's cell, ends in b's, each step moves to a 4- or 8-neighbour,
// no cell twice.
void ExpectWellFormed(const GridFrame& f, Point2 a, Point2 b, const std::vector<Cell>& cells) {
  ASSERT_FALSE(cells.empty());
  EXPECT_EQ(cells.front(), f.WorldToCellUnchecked(a));
  EXPECT_EQ(cells.back(), f.WorldToCellUnchecked(b));
  for (std::size_t i = 1; i < cells.size(); ++i) {
    const int dr = std::abs(cells[i].row - cells[i - 1].row);
    const int dc = std::abs(cells[i].col - cells[i - 1].col);
    EXPECT_TRUE(dr <= 1 && dc <= 1 && dr + dc >= 1) << "step " << i;
  }
  EXPECT_EQ(std::set<Cell>(cells.begin(), cells.end()).size(), cells.size());
}

TEST(GridTraversal, RandomSegmentsVisitExactlyTheSupercover) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> x(-3.0, 9.0), y(0.0, 7.0), len(0.0, 3.0);
  std::uniform_real_distribution<double> angle(-3.2, 3.2);
  for (int i = 0; i < 5000; ++i) {
    const Point2 a{x(rng), y(rng)};
    const double l = i % 2 == 0 ? len(rng) : 4.0 * len(rng);
    const double th = angle(rng);
    const Point2 b{a.x + l * std::cos(th), a.y + l * std::sin(th)};
    const std::vector<Cell> cells = Walk(kFrame, a, b);
    ExpectWellFormed(kFrame, a, b, cells);
    EXPECT_EQ(std::set<Cell>(cells.begin(), cells.end()), Reference(kFrame, a, b, false))
        << "segment " << i << " (" << a.x << ", " << a.y << ") -> (" << b.x << ", " << b.y << ")";
  }
}

TEST(GridTraversal, DenseSamplesLieInVisitedCells) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 7.0);
  const GridFrame f{.rows = 40, .cols = 40, .resolution_m = 0.05, .origin = {-0.3, 0.1}};
  for (int i = 0; i < 500; ++i) {
    const Point2 a{u(rng), u(rng)}, b{u(rng), u(rng)};
    const std::vector<Cell> cells = Walk(f, a, b);
    const std::set<Cell> visited(cells.begin(), cells.end());
    constexpr int kSamples = 4000;
    for (int k = 0; k <= kSamples; ++k) {
      const Cell c = f.WorldToCellUnchecked(a + (b - a) * (static_cast<double>(k) / kSamples));
      ASSERT_TRUE(visited.count(c)) << "segment " << i << " sample " << k;
    }
  }
}

TEST(GridTraversal, SpansCoverTheSegmentInOrder) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 8.0);
  for (int i = 0; i < 1000; ++i) {
    const Point2 a{u(rng), u(rng) * 0.6 + 1.0}, b{u(rng), u(rng) * 0.6 + 1.0};
    double t = 0.0;
    TraverseSegment(kFrame, a, b, [&](const CellSpan& s) {
      EXPECT_DOUBLE_EQ(s.t_enter, t);
      EXPECT_LE(s.t_enter, s.t_exit);
      if (s.t_exit - s.t_enter > 1e-9) {
        const double mid = 0.5 * (s.t_enter + s.t_exit);
        EXPECT_EQ(kFrame.WorldToCellUnchecked(a + (b - a) * mid), s.cell);
      }
      t = s.t_exit;
      return true;
    });
    EXPECT_DOUBLE_EQ(t, 1.0);
  }
}

struct Case {
  const char* name;
  Point2 a, b;
};

TEST(GridTraversal, CornerCasesMatchTheExactReference) {
  // kFrame: x borders at -2, -1.5, ...; y borders at 1, 1.5, ...
  const std::vector<Case> cases = {
      {"zero length", {0.2, 2.2}, {0.2, 2.2}},
      {"zero length on a corner", {0.0, 2.0}, {0.0, 2.0}},
      {"horizontal inside a row", {-1.9, 2.2}, {3.1, 2.2}},
      {"horizontal on a border", {-1.75, 2.0}, {1.25, 2.0}},
      {"vertical on a border, downwards", {0.5, 4.75}, {0.5, 1.25}},
      {"vertical inside a column", {0.1, 1.1}, {0.1, 5.9}},
      {"diagonal through corners", {-1.75, 1.25}, {0.75, 3.75}},
      {"diagonal through corners, backwards", {0.75, 3.75}, {-1.75, 1.25}},
      {"anti-diagonal through corners", {-1.75, 3.75}, {0.75, 1.25}},
      {"anti-diagonal through corners, backwards", {0.75, 1.25}, {-1.75, 3.75}},
      {"corner to corner", {-1.0, 2.0}, {0.0, 3.0}},
      {"corner to corner, backwards", {0.0, 3.0}, {-1.0, 2.0}},
      {"start on a vertical border, leftwards", {0.0, 2.2}, {-1.2, 2.2}},
      {"end on a horizontal border", {0.2, 2.2}, {0.2, 3.0}},
      {"slope 1/2 through corners", {-2.0, 1.0}, {2.0, 3.0}},
      {"outside the frame", {-4.25, -1.25}, {-2.75, 0.75}},
  };
  for (const Case& c : cases) {
    const std::vector<Cell> cells = Walk(kFrame, c.a, c.b);
    ExpectWellFormed(kFrame, c.a, c.b, cells);
    EXPECT_EQ(std::set<Cell>(cells.begin(), cells.end()), Reference(kFrame, c.a, c.b, true))
        << c.name;
  }
}

TEST(GridTraversal, ExactCornerRulesByHand) {
  auto cell = [](Point2 p) { return kFrame.WorldToCellUnchecked(p); };
  // Same-direction diagonal: straight from corner cell to corner cell (3 cells).
  EXPECT_EQ(Walk(kFrame, {-1.75, 1.25}, {-0.75, 2.25}),
            (std::vector<Cell>{cell({-1.75, 1.25}), cell({-1.25, 1.75}), cell({-0.75, 2.25})}));
  // Mixed directions: the corner point's own cell is visited between the two (5 cells).
  EXPECT_EQ(Walk(kFrame, {-1.75, 2.25}, {-0.75, 1.25}),
            (std::vector<Cell>{cell({-1.75, 2.25}), cell({-1.5, 2.0}), cell({-1.25, 1.75}),
                               cell({-1.0, 1.5}), cell({-0.75, 1.25})}));
  EXPECT_EQ(Walk(kFrame, {0.2, 2.2}, {0.2, 2.2}).size(), 1u);
}

TEST(GridTraversal, VisitorStopsEarly) {
  int visited = 0;
  const bool complete = TraverseSegment(kFrame, {-1.9, 2.2}, {3.1, 2.2},
                                        [&](const CellSpan&) { return ++visited < 3; });
  EXPECT_FALSE(complete);
  EXPECT_EQ(visited, 3);
  EXPECT_TRUE(
      TraverseSegment(kFrame, {-1.9, 2.2}, {3.1, 2.2}, [](const CellSpan&) { return true; }));
}

TEST(GridTraversal, NonFiniteEndVisitsNothing) {
  EXPECT_TRUE(Walk(kFrame, {0.0, 2.0}, {std::nan(""), 2.0}).empty());
  EXPECT_TRUE(Walk(kFrame, {INFINITY, 2.0}, {0.0, 2.0}).empty());
}

}  // namespace
}  // namespace reasonnavi
