#include "reasonnavi/deploy/navigator_config.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace reasonnavi::deploy {
namespace {

TEST(WithSimActions, CarriesEverySharedSettingOver) {
  // Values unlike both modules' defaults, so a setting left out shows.
  const sim::AgentConfig agent{
      .forward_step_m = 0.4, .turn_angle_deg = 15.0, .radius_m = 0.25, .max_steps = 321};
  const sim::SuccessConfig success{.success_distance_m = 0.9};
  executor::NavigatorConfig base;
  base.paper_mode = true;
  base.replan_period_steps = 5;
  const executor::NavigatorConfig cfg = WithSimActions(base, agent, success);
  EXPECT_DOUBLE_EQ(cfg.forward_step_m, 0.4);
  EXPECT_DOUBLE_EQ(cfg.turn_angle_rad, 15.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(cfg.vfh.headings, 24);
  EXPECT_EQ(cfg.max_steps, 321);
  EXPECT_DOUBLE_EQ(cfg.cost.robot_radius_m, 0.25);
  EXPECT_DOUBLE_EQ(cfg.vfh.robot_radius_m, 0.25);
  EXPECT_DOUBLE_EQ(cfg.verification.success_distance_m, 0.9);
  // The executor's own settings stay.
  EXPECT_TRUE(cfg.paper_mode);
  EXPECT_EQ(cfg.replan_period_steps, 5);
  const Status valid = executor::Validate(cfg);
  EXPECT_TRUE(valid) << (valid ? "" : ToString(valid.error()));
}

TEST(WithSimActions, TheDefaultsOfBothModulesAgree) {
  const executor::NavigatorConfig own;
  const executor::NavigatorConfig cfg =
      WithSimActions(own, sim::AgentConfig{}, sim::SuccessConfig{});
  EXPECT_DOUBLE_EQ(cfg.forward_step_m, own.forward_step_m);
  EXPECT_DOUBLE_EQ(cfg.turn_angle_rad, own.turn_angle_rad);
  EXPECT_EQ(cfg.vfh.headings, own.vfh.headings);
  EXPECT_EQ(cfg.max_steps, own.max_steps);
  EXPECT_DOUBLE_EQ(cfg.cost.robot_radius_m, own.cost.robot_radius_m);
  EXPECT_DOUBLE_EQ(cfg.vfh.robot_radius_m, own.vfh.robot_radius_m);
  EXPECT_DOUBLE_EQ(cfg.verification.success_distance_m, own.verification.success_distance_m);
}

}  // namespace
}  // namespace reasonnavi::deploy
