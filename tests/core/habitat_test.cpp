#include "reasonnavi/core/habitat.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace reasonnavi {
namespace {

TEST(Habitat, ObjectNavActionSpace) {
  EXPECT_EQ(kHabitatObjectNav.forward_step_m, 0.25);
  EXPECT_EQ(kHabitatObjectNav.turn_angle_deg, 30.0);
  EXPECT_EQ(kHabitatObjectNav.turn_angle_rad(), std::numbers::pi / 6.0);
  EXPECT_EQ(kHabitatObjectNav.headings(), 12);
  EXPECT_EQ(kHabitatObjectNav.max_steps, 500);
  EXPECT_EQ(kHabitatObjectNav.success_distance_m, 1.0);
  EXPECT_EQ((HabitatActionSpace{.turn_angle_deg = 15.0}.headings()), 24);
}

}  // namespace
}  // namespace reasonnavi
