// reasonnavi/executor/vfh_star.hpp
//
// VFH* local heading selection (Ulrich & Borenstein, "VFH*: Local Obstacle Avoidance with
// Look-Ahead Verification", ICRA 2000; histogram as in VFH+, ICRA 1998), adapted to a robot that
// turns in place by 30 degrees: a 72-sector polar histogram of the occupancy map within the
// active window, obstacle enlargement by robot radius + safety distance, a binary histogram with
// hysteresis (tau_low / tau_high), candidates only among the 12 reachable headings, each checked
// for forward feasibility on the distance field, and an A* look-ahead over projected 0.25 m
// steps (n_g steps deep, discount lambda, duplicate (cell, heading) nodes merged).
//
// Example:
//   VfhStar vfh;
//   VfhDecision d = vfh.Select(map, cost, pose, target, heading_origin_rad);
//   if (d.found) TurnTowards(d.heading_rad);
#pragma once

#include <cstdint>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/habitat.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/executor/cost_map.hpp"
#include "reasonnavi/executor/occupancy_map.hpp"

namespace reasonnavi::executor {

struct VfhConfig {
  int sectors = 72;                             // 5 degrees each.
  int headings = kHabitatObjectNav.headings();  // Reachable headings (360 / turn angle).
  double window_radius_m = 2.0;                 // Active window.
  double robot_radius_m = kHabitatObjectNav.agent_radius_m;  // [m]
  double safety_distance_m = 0.10;                           // Enlargement = robot radius + this.
  double tau_low = 1.0;  // Hysteresis thresholds, in edge-cell equivalents.
  double tau_high = 2.0;
  double near_magnitude = 4.0;  // Magnitude of a cell at the robot (an edge cell gives 1).
  double mu1 = 5.0, mu2 = 2.0, mu3 = 2.0;            // Root cost weights (target, turn, previous).
  double mu1p = 5.0, mu2p = 1.0, mu3p = 1.0;         // Projected weights.
  double discount = 0.8;                             // lambda.
  double step_m = kHabitatObjectNav.forward_step_m;  // Projected step d_s [m].
  int depth = 6;                                     // n_g.
  int max_expansions = 200;
  double feasibility_relax_m = 0.0;  // Forward check clearance relaxation [m].
  // Candidate ranking: target misalignment [sectors] times this, plus turn [sectors].
  int candidate_target_weight = 4;
  int max_candidates = 5;  // Candidate headings kept per look-ahead node.
  // Look-ahead nodes merge within square cells of max(merge_cell_min_m, merge_cells * map
  // resolution) [m] and equal heading.
  double merge_cell_min_m = 0.1;
  double merge_cells = 2.0;  // [map cells]
};

// Errors: kInvalidArgument naming the field.
Status Validate(const VfhConfig& config);

struct VfhDecision {
  bool found = false;        // An admissible heading exists.
  int heading_index = 0;     // k in heading_origin + k * 360/headings.
  double heading_rad = 0.0;  // World yaw of the chosen heading.
  int depth_reached = 0;     // Look-ahead depth of the branch that was chosen.
  int expansions = 0;
  std::vector<Point2> branch;  // Projected positions of the chosen branch (debug).
};

// Keeps the binary histogram (hysteresis) and the previous choice between calls. Not
// thread-safe. Deterministic.
class VfhStar {
 public:
  explicit VfhStar(const VfhConfig& config = {});

  // `target` is the carrot (world [m]); `heading_origin_rad` the yaw from which reachable headings
  // are counted (the episode's initial yaw). Unknown cells count as free.
  VfhDecision Select(const OccupancyMap& map, const CostMap& cost, const Pose2& pose, Point2 target,
                     double heading_origin_rad);

  // The binary polar histogram at `position` (1 = blocked), without hysteresis (tests).
  std::vector<std::uint8_t> BinaryHistogram(const OccupancyMap& map, Point2 position) const;
  void Reset();
  const VfhConfig& config() const { return config_; }

 private:
  std::vector<double> PrimaryHistogram(const OccupancyMap& map, Point2 position) const;
  // Applies `histogram` to the hysteresis state and returns the root binary histogram.
  std::vector<std::uint8_t> UpdateRootBinary(const std::vector<double>& histogram);

  VfhConfig config_;
  std::vector<std::uint8_t> last_binary_;
  int last_choice_ = -1;
  // Precomputed window: cell offsets with their distance and sector ranges.
  struct WindowCell {
    int drow = 0, dcol = 0;
    float magnitude = 0.0f;
    int sector_lo = 0, sector_hi = 0;  // Inclusive, may wrap (lo > hi).
  };
  std::vector<WindowCell> window_;
  double window_resolution_m_ = 0.0;
  void BuildWindow(double resolution_m);
};

}  // namespace reasonnavi::executor
