#include "reasonnavi/core/unicycle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace reasonnavi {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(IntegrateArc, ZeroYawRateMovesStraightAlongTheHeading) {
  const Pose2 p = IntegrateArc({.x = 1.0, .y = 2.0, .yaw = kPi / 2.0}, 0.5, 0.0, 2.0);
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.yaw, kPi / 2.0);
  const Pose2 back = IntegrateArc({.x = 1.0, .y = 2.0, .yaw = 0.0}, -0.25, 0.0, 2.0);
  EXPECT_NEAR(back.x, 0.5, 1e-12);
}

TEST(IntegrateArc, QuarterCircleEndsOnTheCircleFacingAlongIt) {
  // Radius v / w = 0.5 m, turned CCW by w t = pi / 2: centre (2, 3.5) left of the start.
  const Pose2 p = IntegrateArc({.x = 2.0, .y = 3.0, .yaw = 0.0}, 0.5, 1.0, kPi / 2.0);
  EXPECT_NEAR(p.x, 2.5, 1e-12);
  EXPECT_NEAR(p.y, 3.5, 1e-12);
  EXPECT_NEAR(p.yaw, kPi / 2.0, 1e-12);
  // Clockwise: the centre is on the right.
  const Pose2 cw = IntegrateArc({.x = 2.0, .y = 3.0, .yaw = 0.0}, 0.5, -1.0, kPi / 2.0);
  EXPECT_NEAR(cw.x, 2.5, 1e-12);
  EXPECT_NEAR(cw.y, 2.5, 1e-12);
  EXPECT_NEAR(cw.yaw, -kPi / 2.0, 1e-12);
}

TEST(IntegrateArc, SplittingTheDurationGivesTheSamePose) {
  const Pose2 start{.x = -1.0, .y = 0.5, .yaw = 2.5};
  const Pose2 whole = IntegrateArc(start, 0.4, 0.9, 3.0);
  Pose2 parts = start;
  for (int i = 0; i < 6; ++i) parts = IntegrateArc(parts, 0.4, 0.9, 0.5);
  EXPECT_NEAR(parts.x, whole.x, 1e-12);
  EXPECT_NEAR(parts.y, whole.y, 1e-12);
  EXPECT_NEAR(parts.yaw, whole.yaw, 1e-12);
  EXPECT_GT(whole.yaw, -kPi);  // 2.5 + 2.7 rad wrapped to (-pi, pi].
  EXPECT_LE(whole.yaw, kPi);
}

TEST(IntegrateArc, TurnInPlaceKeepsThePositionAndTinyRatesApproachTheLine) {
  const Pose2 spin = IntegrateArc({.x = 1.0, .y = 1.0, .yaw = 0.0}, 0.0, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(spin.x, 1.0);
  EXPECT_DOUBLE_EQ(spin.y, 1.0);
  EXPECT_NEAR(spin.yaw, 1.0, 1e-12);
  const Pose2 line = IntegrateArc({}, 1.0, 0.0, 1.0);
  const Pose2 almost = IntegrateArc({}, 1.0, 1e-9, 1.0);
  EXPECT_NEAR(almost.x, line.x, 1e-9);
  EXPECT_NEAR(almost.y, line.y, 1e-6);
}

}  // namespace
}  // namespace reasonnavi
