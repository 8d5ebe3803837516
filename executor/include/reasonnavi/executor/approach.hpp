// reasonnavi/executor/approach.hpp
//
// Where to stand for a goal point:
//   - ApproachWaypoint: the reasoner's waypoint often lies in or behind the object it names (a
//     TV against the wall by a door, a bed's node inside the bed). Planning to the nearest valid
//     cell of the waypoint picks a side by straight-line distance, which may be the far side of
//     the object, a detour through another door. Instead: of the reachable cells within a radius
//     that see the waypoint past the floor plan's walls, the one with the shortest route robot ->
//     cell -> waypoint, the path length to the cell plus the straight sight line (an A* towards the
//     waypoint whose goals are those cells and whose exit cost is the sight line).
//   - ApproachFromAnotherSide: when the nearest approach point left a detected target (or an
//     unreachable waypoint) beyond reach (furniture in the way, a wall between), the reachable
//     cell nearest the target's seen surface that lies away from every approach already tried,
//     so the next try comes from another side of the object. WaypointFromAnotherSide does the
//     same around a waypoint that has no reachable cell near it.
//
//   - NearestByRoute: the reachable cell of a region (the stop region around a detected target)
//     with the shortest route from the robot, so the robot enters the region where its route
//     meets it, not at the point nearest in a straight line (which may lie behind furniture).
//
// Example:
//   std::optional<Point2> g = ApproachWaypoint(cost, reachable, walls, robot, waypoint, last, {});
//   std::optional<Point2> q = ApproachFromAnotherSide(cost, reachable, surface, tried, {});
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/cost_map.hpp"

namespace reasonnavi::executor {

struct SideRetryConfig {
  int max_retries = 2;        // Other sides tried before giving up on the target.
  double radius_m = 2.5;      // Approach cells within this of the seen surface [m].
  double separation_m = 1.0;  // A new side is at least this far from every tried one [m].
};

// Errors: kInvalidArgument naming the field.
Status Validate(const SideRetryConfig& config);

struct WaypointApproachConfig {
  bool enabled = true;    // Off: the waypoint relocated to its nearest valid cell, as before.
  double radius_m = 1.0;  // Approach cells within this of the waypoint [m].
  // The waypoint itself (when reachable), else the last choice, stays unless another route is
  // this much shorter (the 8-connected grid overestimates straight lines by up to 8%) [m].
  double hysteresis_m = 0.25;
  double seed_radius_m = 0.5;  // Off every reachable cell, the robot starts from those within [m].
};

// Errors: kInvalidArgument naming the field.
Status Validate(const WaypointApproachConfig& config);

// The cell centre of `reachable` (a CostMap::ReachableMask of `cost`'s frame) within
// config.radius_m of `waypoint` that sees it and has the shortest route from `robot`: the
// 8-connected path length over `reachable` (no corner cutting) plus the straight distance to the
// waypoint. A cell sees the waypoint when the straight line to it crosses no cell of `walls`
// (the floor plan's walls, in the same frame; objects the robot has seen do not block) except
// the wall the waypoint itself lies in. `waypoint` itself, when reachable, and then `current`
// are preferred within config.hysteresis_m. nullopt if no such cell, if the robot has no
// reachable cell within seed_radius_m or a mask is not of the frame's size. No errors.
std::optional<Point2> ApproachWaypoint(const CostMap& cost, const BinaryMask& reachable,
                                       const BinaryMask& walls, Point2 robot, Point2 waypoint,
                                       std::optional<Point2> current,
                                       const WaypointApproachConfig& config);

// The cell of `reachable` (a CostMap::ReachableMask of `cost`'s frame) nearest the points of
// `surface` within config.radius_m of them and farther than config.separation_m from every
// point of `tried`, as its centre; ties go to the lower row, then column. nullopt if none, if
// `surface` is empty or the mask is not of the frame's size. No errors.
std::optional<Point2> ApproachFromAnotherSide(const CostMap& cost, const BinaryMask& reachable,
                                              const std::vector<Point2>& surface,
                                              const std::vector<Point2>& tried,
                                              const SideRetryConfig& config);

// The cell of `reachable` nearest `waypoint` within config.radius_m that sees it past `walls`
// (as in ApproachWaypoint) and lies farther than config.separation_m from every point of
// `tried`, as its centre; ties go to the lower row, then column. For a waypoint with no
// reachable cell near it: the approach points around it, one side after another. nullopt if
// none or a mask is not of the frame's size. No errors.
std::optional<Point2> WaypointFromAnotherSide(const CostMap& cost, const BinaryMask& reachable,
                                              const BinaryMask& walls, Point2 waypoint,
                                              const std::vector<Point2>& tried,
                                              const SideRetryConfig& config);

// The cell centre of `reachable` (a CostMap::ReachableMask of `cost`'s frame) within `radius_m`
// of `centre` where `inside(cell centre)` holds that has the shortest route from `robot` (the
// 8-connected path length over `reachable`, no corner cutting; ties by cell index). The robot
// starts from its cell, or off the reachable cells from those within `seed_radius_m` [m]. An A*
// with the lower bound max(0, |cell - centre| - radius_m). nullopt if no such cell is reachable,
// the robot has no reachable cell within seed_radius_m or the mask is not of the frame's size.
// No errors.
std::optional<Point2> NearestByRoute(const CostMap& cost, const BinaryMask& reachable, Point2 robot,
                                     Point2 centre, double radius_m,
                                     const std::function<bool(Point2)>& inside,
                                     double seed_radius_m);

}  // namespace reasonnavi::executor
