// reasonnavi/executor/grid_geodesic.hpp
//
// The 8-connected geodesic on a CostMap: A* over its valid cells with cardinal steps of one cell,
// diagonal steps of sqrt(2) cells, and no corner cutting (a diagonal step needs both cells it
// passes between to be valid). Steps cost their length, or (kCost) their length times the mean
// state cost of the two cells, the grid form of the planner's state-cost-integral objective. The
// global planner uses it as a warm start and a homotopy corridor; bench/ uses it as the
// reference a planned path is measured against.
//
// Example:
//   std::optional<GridGeodesic> g = ShortestGridPath(cost, start, goal, GeodesicWeight::kCost);
//   if (g) Use(g->cells);
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/executor/cost_map.hpp"

namespace reasonnavi::executor {

enum class GeodesicWeight : std::uint8_t {
  kLength,  // Steps cost their length: the shortest 8-connected path.
  kCost,    // Length times the mean state cost of the step's two cells.
};

struct GridGeodesic {
  std::vector<Cell> cells;  // From the start's cell to the goal's cell.
  double cost = 0.0;        // Sum of step costs [m] (equal to length_m with kLength).
  double length_m = 0.0;    // 8-connected length [m].
  std::int64_t expansions = 0;
};

// nullopt if the start's or goal's cell is not valid (validity relaxed by `relax_m`) or the goal
// is not connected to the start. O(N log N) for N expanded cells. No errors.
std::optional<GridGeodesic> ShortestGridPath(const CostMap& cost, Point2 start, Point2 goal,
                                             GeodesicWeight weight, double relax_m = 0.0);

// Between the two: steps cost their length times 1 + cost_share * (mean state cost - 1), so
// cost_share 0 is kLength and 1 is kCost; in between trades clearance for length. nullopt as
// above, and for a cost_share outside [0, 1]. No errors.
std::optional<GridGeodesic> ShortestBlendedGridPath(const CostMap& cost, Point2 start, Point2 goal,
                                                    double cost_share, double relax_m = 0.0);

// The cells of `path` with their straight runs collapsed to the run's ends (same cells visited,
// fewer vertices), as world points: `start`, the turning cells' centres, `goal`.
std::vector<Point2> GeodesicPolyline(const GridFrame& frame, const std::vector<Cell>& path,
                                     Point2 start, Point2 goal);

// The answer of cost.SegmentValid(a, b) (the same 5 cm samples), but sphere-traced: from a
// sample whose cell lies d from the nearest obstacle, the samples within d - robot radius -
// 1.92 cells are valid by the triangle inequality and are skipped. Long segments through open
// space cost a few samples instead of one per 5 cm. No errors.
bool SegmentValidTraced(const CostMap& cost, Point2 a, Point2 b);

// Cells within `radius_m` of a cell of `path` (1), others 0; the frame's size.
BinaryMask Corridor(const GridFrame& frame, const std::vector<Cell>& path, double radius_m);

}  // namespace reasonnavi::executor
