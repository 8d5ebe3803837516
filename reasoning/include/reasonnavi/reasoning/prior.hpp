// reasonnavi/reasoning/prior.hpp
//
// builtin:prior, the network-free baseline (docs/design.md §3.4). Room: the room whose name or type
// (from CAD labels or review) best matches the goal under an object-to-room prior table written
// by the project for the HM3D ObjectNav categories (chair, couch/sofa, potted plant, bed, toilet,
// tv/tv_monitor) and common household objects; rooms without a known type share a small uniform
// weight, ties go to the larger room. A text goal's words refine this: a room named after "in"
// ("in the study") chooses rooms of that type (a room with exactly that name first), and each
// furniture anchor ("on the desk") multiplies a room's weight by its own prior. Node: the node
// nearest a plan text label in that room that names an anchor or the object, else the node with
// the best vantage, i.e. the largest free area visible within sensor range, by ray casting on
// the occupancy grid (72 rays).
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

// What a text goal's description says beyond its object (other goals: the object only).
struct GoalWords {
  std::string object;                // GoalObject(goal).
  std::string room_phrase;           // The words after "in (the)" that name a room, e.g. "study".
  std::string room_type;             // RoomTypeOf(room_phrase), e.g. "office"; empty without one.
  std::vector<std::string> anchors;  // Other objects the relations name ("on the desk": desk).
};
// "the lamp on the desk in the study" -> {lamp, "study", office, {desk}}. Anchors come from the
// relation phrases (after near, on, by, ...), not from the target phrase or the room's.
GoalWords ReadGoalWords(const GoalSpec& goal);

// Visible free area from `p` within `range_m` [m^2], 72 rays over `grid`.
double VisibleFreeArea(const OccupancyGrid& grid, Point2 p, double range_m);

// Errors: kFailedPrecondition (no rooms with nodes).
Result<Candidate> PriorCandidate(const GoalSpec& goal, const SiteMap& site,
                                 double sensor_range_m = 5.0);

}  // namespace reasonnavi::reasoning
