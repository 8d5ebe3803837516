#include "reasonnavi/executor/approach.hpp"

#include <gtest/gtest.h>

#include "grid_world.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::BoxGrid;
using reasonnavi::testing::FillBox;

TEST(Approach, AnotherSideIsAwayFromTheTriedOnes) {
  OccupancyGrid g = BoxGrid(120, 120);                         // 6 m x 6 m.
  FillBox(g, {{2.5, 2.5}, {3.5, 3.5}}, CellState::kOccupied);  // The object.
  auto cost = CostMap::Compute(g);
  ASSERT_TRUE(cost.has_value());
  const BinaryMask reachable = cost->ReachableMask({1.0, 1.0});
  const std::vector<Point2> surface = {{2.5, 3.0}, {3.5, 3.0}, {3.0, 2.5}, {3.0, 3.5}};
  const SideRetryConfig config;
  auto first = ApproachFromAnotherSide(*cost, reachable, surface, {}, config);
  ASSERT_TRUE(first.has_value());
  EXPECT_TRUE(cost->IsValidAt(*first));
  double d = 1e9;
  for (const Point2& q : surface) d = std::min(d, Distance(*first, q));
  EXPECT_LT(d, 0.5);  // Right by the object.
  const std::vector<Point2> tried = {*first};
  auto second = ApproachFromAnotherSide(*cost, reachable, surface, tried, config);
  ASSERT_TRUE(second.has_value());
  EXPECT_GT(Distance(*second, *first), config.separation_m);
  // Every side tried (a huge separation): none left.
  const SideRetryConfig wide{.separation_m = 10.0};
  EXPECT_FALSE(ApproachFromAnotherSide(*cost, reachable, surface, tried, wide));
  EXPECT_FALSE(ApproachFromAnotherSide(*cost, reachable, {}, {}, config));
  EXPECT_FALSE(ApproachFromAnotherSide(*cost, BinaryMask(3, 3, 1), surface, {}, config));
}

TEST(Approach, ValidateNamesTheField) {
  EXPECT_TRUE(Validate(SideRetryConfig{}).has_value());
  auto s = Validate(SideRetryConfig{.max_retries = -1});
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("max_retries"), std::string::npos);
  EXPECT_FALSE(Validate(SideRetryConfig{.radius_m = 0.0}).has_value());
}

}  // namespace
}  // namespace reasonnavi::executor
