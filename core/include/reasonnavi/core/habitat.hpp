// reasonnavi/core/habitat.hpp
//
// The one description of the Habitat ObjectNav action space and task (the 2021 challenge
// settings the project evaluates with). The simulator's and the executor's configs take their
// defaults from here, so the two agree unless a caller sets them apart on purpose.
//
// Example:
//   struct AgentConfig { double forward_step_m = kHabitatObjectNav.forward_step_m; };
#pragma once

#include <numbers>

namespace reasonnavi {

struct HabitatActionSpace {
  double forward_step_m = 0.25;     // MOVE_FORWARD [m].
  double turn_angle_deg = 30.0;     // TURN_LEFT / TURN_RIGHT [deg].
  int max_steps = 500;              // Actions per episode, STOP included.
  double success_distance_m = 1.0;  // STOP this close to the goal object counts [m].
  double agent_radius_m = 0.18;     // The agent's disc (LoCoBot-sized) [m].

  constexpr double turn_angle_rad() const { return turn_angle_deg * std::numbers::pi / 180.0; }
  // Headings reachable by turning: 360 degrees / turn angle (12 for 30 degrees).
  constexpr int headings() const {
    // NOLINTNEXTLINE(bugprone-incorrect-roundings): constexpr (std::lround is not); positive.
    return static_cast<int>(360.0 / turn_angle_deg + 0.5);
  }
};

inline constexpr HabitatActionSpace kHabitatObjectNav{};

}  // namespace reasonnavi
