// reasonnavi/executor/cost_map.hpp
//
// Distance field and traversal cost over the online map, in the manner of Nav2's inflation
// layer: an exact Euclidean distance transform to the nearest occupied cell centre (unknown
// counts as free), validity `distance - res/2 >= robot radius`, and a state cost
// `1 + alpha * exp(-k (d - r))` inside the inflation radius, plus a penalty for unknown cells
// (planning through unknown space is allowed but expensive). Also the safety check: the robot's
// connected free component and the relocation of a goal or waypoint to the nearest valid cell
// of that component (never one behind a wall).
//
// Example:
//   RN_ASSIGN_OR_RETURN(CostMap cost, CostMap::Compute(map));
//   std::optional<Point2> goal = cost.RelocateReachable(robot, raw_goal, {1.0, 2.0});
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/habitat.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/occupancy_map.hpp"

namespace reasonnavi::executor {

struct CostConfig {
  double robot_radius_m = kHabitatObjectNav.agent_radius_m;  // [m]
  double inflation_radius_m = 0.70;  // Cost decays to 1 at this distance [m].
  double cost_scaling_per_m = 3.0;   // k [1/m].
  double inflation_weight = 1.0;     // alpha.
  double unknown_penalty = 1.0;      // Added to the cost of an unknown cell.
};

// Errors: kInvalidArgument naming the field.
Status Validate(const CostConfig& config);

// An immutable snapshot, safe to read from several threads.
class CostMap {
 public:
  CostMap() = default;

  // O(cells). Errors: kInvalidArgument (bad config).
  static Result<CostMap> Compute(const OccupancyMap& map, const CostConfig& config = {});
  // From a core grid (tests, benchmarks, the oracle). Same errors plus a bad grid.
  static Result<CostMap> Compute(const OccupancyGrid& grid, const CostConfig& config = {});

  const GridFrame& frame() const { return frame_; }
  const CostConfig& config() const { return config_; }
  // Distance from the cell centre to the nearest occupied cell centre [m]; 0 outside the map.
  double Distance(Cell cell) const;
  double DistanceAt(Point2 world) const;
  // Valid = inside the map and clear of obstacles by the robot radius (minus `relax_m`).
  bool IsValid(Cell cell, double relax_m = 0.0) const;
  bool IsValidAt(Point2 world, double relax_m = 0.0) const;
  bool IsUnknown(Cell cell) const;
  // State cost >= 1 for valid cells; +infinity for invalid ones.
  double StateCost(Point2 world) const;
  // True if every 5 cm sample of the segment is valid.
  bool SegmentValid(Point2 a, Point2 b, double relax_m = 0.0) const;
  // Trapezoid integral of the state cost along the segment at 5 cm samples; +inf if invalid.
  double SegmentCost(Point2 a, Point2 b) const;

  // The 4-connected component of valid cells (validity relaxed by `relax_m`) containing the cell
  // nearest `from` (relocated first if `from` itself is invalid, within `search_radius_m`).
  // Empty mask if none.
  BinaryMask ReachableMask(Point2 from, double search_radius_m = 0.5, double relax_m = 0.0) const;

  // Safety check: `point` itself if valid and reachable from `robot`, else the nearest valid
  // cell within each radius of `radii_m` (tried in order) that is in the robot's component and
  // on the point's side of every wall (the straight line to the point crosses no obstacle,
  // except the one the point lies in); ties go to the cell nearer `tie_break` when given.
  // nullopt if none (goal unreachable).
  std::optional<Point2> RelocateReachable(Point2 robot, Point2 point,
                                          const std::vector<double>& radii_m = {1.0, 2.0},
                                          std::optional<Point2> tie_break = std::nullopt) const;
  // As above with a precomputed ReachableMask.
  std::optional<Point2> RelocateIn(const BinaryMask& reachable, Point2 point,
                                   const std::vector<double>& radii_m = {1.0, 2.0},
                                   std::optional<Point2> tie_break = std::nullopt) const;

 private:
  bool SeesPoint(Cell from, Point2 point) const;
  double CellCost(Cell cell) const;  // StateCost of a cell.

  CostConfig config_;
  GridFrame frame_;
  std::vector<float> distance_m_;
  std::vector<std::uint8_t> unknown_;
};

}  // namespace reasonnavi::executor
