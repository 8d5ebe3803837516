// reasonnavi/reasoning/prior.hpp
//
// builtin:prior, the network-free baseline (docs/design.md §3.4). Room: the room whose name or type
// (from CAD labels or review) best matches the goal under an object-to-room prior table written
// by the project for the HM3D ObjectNav categories (chair, couch/sofa, potted plant, bed, toilet,
// tv/tv_monitor) and common household objects; rooms without a known type share a small uniform
// weight, ties go to the larger room. Node: the node of that room with the best vantage, i.e. the
// largest free area visible within sensor range, by ray casting on the occupancy grid (72 rays).
// Its decisions carry the name "builtin:prior"; it is never presented as an MLLM.
//
// Example:
//   Result<Candidate> c = PriorCandidate(goal, site);
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/reasoning/reasoner.hpp"

namespace reasonnavi::reasoning {

// Canonical room type of a room name such as "MASTER BED RM" -> "bedroom"; "" if unknown.
std::string RoomTypeOf(std::string_view name_or_type);

// Prior weights P(room type | object) for an object category (case-insensitive, synonyms such
// as sofa/couch, tv/tv_monitor, plant/potted plant); empty if the object is unknown.
std::vector<std::pair<std::string, double>> ObjectRoomPrior(std::string_view category);

// The object category a goal names: its category, else the first known object word in its text.
std::string GoalObject(const GoalSpec& goal);

// Visible free area from `p` within `range_m` [m^2], 72 rays over `grid`.
double VisibleFreeArea(const OccupancyGrid& grid, Point2 p, double range_m);

// Errors: kFailedPrecondition (no rooms with nodes).
Result<Candidate> PriorCandidate(const GoalSpec& goal, const SiteMap& site,
                                 double sensor_range_m = 5.0);

}  // namespace reasonnavi::reasoning
