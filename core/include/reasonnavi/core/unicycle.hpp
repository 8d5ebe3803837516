// reasonnavi/core/unicycle.hpp
//
// The exact motion of a unicycle (differential-drive) base holding a velocity command: a straight
// line for zero yaw rate, else a circular arc of radius v / w. The simulator integrates commands
// with it and the executor's tracker predicts the arcs it checks for collisions with it, so both
// sides agree on where a command takes the robot.
//
// Example:
//   Pose2 next = IntegrateArc(pose, 0.5, 1.0, 0.5);  // 0.25 m along an arc of radius 0.5 m
#pragma once

#include "reasonnavi/core/geometry.hpp"

namespace reasonnavi {

// The pose after holding forward speed `linear_mps` [m/s] (negative = backwards) and yaw rate
// `angular_radps` [rad/s, CCW positive] for `duration_s` [s] from `start`, in `start`'s frame
// (world unless named otherwise). Closed form, no sub-stepping: yaw advances by w t and the
// position moves along the arc (|w| < 1e-12 counts as straight). The yaw is wrapped to (-pi, pi].
Pose2 IntegrateArc(const Pose2& start, double linear_mps, double angular_radps, double duration_s);

}  // namespace reasonnavi
