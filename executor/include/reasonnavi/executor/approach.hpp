// reasonnavi/executor/approach.hpp
//
// Where to stand to see a detected target from close by, when the nearest approach point left
// it beyond success distance (furniture in the way, a wall between): the reachable cell nearest
// the target's seen surface that lies away from every approach already tried, so the next try
// comes from another side of the object.
//
// Example:
//   std::optional<Point2> q = ApproachFromAnotherSide(cost, reachable, surface, tried, {});
#pragma once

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

// The cell of `reachable` (a CostMap::ReachableMask of `cost`'s frame) nearest the points of
// `surface` within config.radius_m of them and farther than config.separation_m from every
// point of `tried`, as its centre; ties go to the lower row, then column. nullopt if none, if
// `surface` is empty or the mask is not of the frame's size. No errors.
std::optional<Point2> ApproachFromAnotherSide(const CostMap& cost, const BinaryMask& reachable,
                                              const std::vector<Point2>& surface,
                                              const std::vector<Point2>& tried,
                                              const SideRetryConfig& config);

}  // namespace reasonnavi::executor
