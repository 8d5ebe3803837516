#include "reasonnavi/core/unicycle.hpp"

#include <cmath>

namespace reasonnavi {

Pose2 IntegrateArc(const Pose2& start, double linear_mps, double angular_radps, double duration_s) {
  const Pose2& p = start;
  const double v = linear_mps;
  const double w = angular_radps;
  const double t = duration_s;
  if (std::abs(w) < 1e-12) {
    return {p.x + v * t * std::cos(p.yaw), p.y + v * t * std::sin(p.yaw), p.yaw};
  }
  const double yaw = p.yaw + w * t;
  const double r = v / w;
  return {p.x + r * (std::sin(yaw) - std::sin(p.yaw)), p.y - r * (std::cos(yaw) - std::cos(p.yaw)),
          NormalizeAngle(yaw)};
}

}  // namespace reasonnavi
