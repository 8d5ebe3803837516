// reasonnavi/sim/reference_agents.hpp
//
// Reference agents that validate the world and the metrics:
//  - OraclePathAgent follows the ground-truth geodesic field with discrete actions: at each
//    step it scores the 12 headings by the geodesic distance after one forward step (moves
//    that collide are excluded), turns toward the best one or moves forward, and stops as soon
//    as stopping would succeed. Its SPL is the discretisation limit of the action space.
//  - RandomAgent moves at random (forward/left/right, seeded) and calls STOP when stopping
//    would succeed (habitat_baselines' RandomAgent also stops at the goal): the floor.
#pragma once

#include <cstdint>
#include <memory>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/sim/evaluation.hpp"

namespace reasonnavi::sim {

std::unique_ptr<Agent> MakeOraclePathAgent(const EpisodeContext& context);
std::unique_ptr<Agent> MakeRandomAgent(const EpisodeContext& context);

}  // namespace reasonnavi::sim
