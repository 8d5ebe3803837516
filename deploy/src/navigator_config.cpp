// The executor's action settings, derived from the simulator's.
#include "reasonnavi/deploy/navigator_config.hpp"

#include <cmath>
#include <numbers>

namespace reasonnavi::deploy {

executor::NavigatorConfig WithSimActions(executor::NavigatorConfig base,
                                         const sim::AgentConfig& agent,
                                         const sim::SuccessConfig& success) {
  base.forward_step_m = agent.forward_step_m;
  base.turn_angle_rad = agent.turn_angle_deg * std::numbers::pi / 180.0;
  // VFH* picks among the headings the turn action can reach.
  base.vfh.headings = static_cast<int>(std::lround(360.0 / agent.turn_angle_deg));
  base.max_steps = agent.max_steps;
  base.cost.robot_radius_m = agent.radius_m;
  base.vfh.robot_radius_m = agent.radius_m;
  base.verification.success_distance_m = success.success_distance_m;
  return base;
}

}  // namespace reasonnavi::deploy
