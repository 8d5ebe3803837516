// Simulator::StepVelocity: a unicycle command held for one control period, with the collision
// rule of move_forward (no sliding; the agent stops at the last free pose). Each sub-step is an
// exact arc (core IntegrateArc).
#include <algorithm>
#include <cmath>

#include "reasonnavi/core/unicycle.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::sim {
namespace {

double Saturate(double value, double limit) {
  if (!std::isfinite(value)) return 0.0;
  return std::clamp(value, -limit, limit);
}

}  // namespace

Status Validate(const VelocityControlConfig& c) {
  auto positive = [](double v, const char* field) -> Status {
    if (std::isfinite(v) && v > 0.0) return OkStatus();
    return MakeError(ErrorCode::kInvalidArgument, "velocity.", field, ": must be > 0 (got ", v,
                     ")");
  };
  RN_RETURN_IF_ERROR(positive(c.period_s, "period_s"));
  RN_RETURN_IF_ERROR(positive(c.max_linear_mps, "max_linear_mps"));
  RN_RETURN_IF_ERROR(positive(c.max_angular_radps, "max_angular_radps"));
  RN_RETURN_IF_ERROR(positive(c.max_substep_m, "max_substep_m"));
  RN_RETURN_IF_ERROR(positive(c.max_substep_rad, "max_substep_rad"));
  return OkStatus();
}

StepOutcome Simulator::StepVelocity(const VelocityCommand& command,
                                    const VelocityControlConfig& config) {
  StepOutcome out;
  if (done_) {
    out.done = true;
    return out;
  }
  const double v = Saturate(command.linear_mps, config.max_linear_mps);
  const double w = Saturate(command.angular_radps, config.max_angular_radps);
  const double t = config.period_s;
  const int n = std::max({1, static_cast<int>(std::ceil(std::abs(v) * t / config.max_substep_m)),
                          static_cast<int>(std::ceil(std::abs(w) * t / config.max_substep_rad))});
  const double h = t / n;
  last_collided_ = false;
  for (int i = 0; i < n; ++i) {
    const Pose2 next = IntegrateArc(pose_, v, w, h);
    if (v != 0.0 && !world_->IsSegmentNavigable(pose_.position(), next.position())) {
      out.collided = true;
      last_collided_ = true;
      ++collisions_;
      break;
    }
    pose_ = next;
    out.moved_m += std::abs(v) * h;
  }
  path_length_m_ += out.moved_m;
  ++steps_;
  if (steps_ >= world_->config().agent.max_steps) done_ = true;
  out.done = done_;
  return out;
}

}  // namespace reasonnavi::sim
