// tests/executor/map_fixture.hpp: the executor's static maps built from a test grid, for the
// local-planning tests (VFH*, the path tracker).
//
// Example:
//   const MapFixture f = MakeMapFixture(BoxGrid(120, 120));
//   VfhDecision d = VfhStar().Select(f.map, f.cost, pose, target, pose.yaw);
#pragma once

#include <gtest/gtest.h>

#include <utility>

#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/executor/cost_map.hpp"
#include "reasonnavi/executor/occupancy_map.hpp"

namespace reasonnavi::testing {

struct MapFixture {
  executor::OccupancyMap map;
  executor::CostMap cost;  // Default CostMapConfig.
};

// A grid the maps reject fails the test with their error (the dereference then throws
// std::bad_variant_access, which ends the test, not the run).
inline MapFixture MakeMapFixture(const OccupancyGrid& grid) {
  auto map = executor::OccupancyMap::Create(grid);
  EXPECT_TRUE(map.has_value()) << (map ? "" : map.error().message);
  auto cost = executor::CostMap::Compute(*map);
  EXPECT_TRUE(cost.has_value()) << (cost ? "" : cost.error().message);
  return {std::move(*map), std::move(*cost)};
}

}  // namespace reasonnavi::testing
