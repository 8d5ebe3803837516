// reasonnavi/deploy/navigator_config.hpp
//
// The executor must act in the action space the simulator scores: the step, the turn, the step
// limit, the robot's body and the success radius all come from the sim's configuration.
//
// Example:
//   executor::NavigatorConfig cfg = WithSimActions({.paper_mode = true}, sim_config.agent,
//                                                  eval_config.success);
#pragma once

#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/sim/episodes.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::deploy {

// `base` with every setting the executor shares with the simulator replaced by the sim's:
// forward_step_m, turn_angle_rad (from turn_angle_deg), VFH*'s headings (360 / turn angle,
// rounded), max_steps, the robot radius of the cost map and of VFH* (agent.radius_m) and
// verification.success_distance_m. No errors: the sim configs are validated where the world is
// built; executor::Validate still rejects a turn angle that does not divide 360 degrees.
executor::NavigatorConfig WithSimActions(executor::NavigatorConfig base,
                                         const sim::AgentConfig& agent,
                                         const sim::SuccessConfig& success);

}  // namespace reasonnavi::deploy
