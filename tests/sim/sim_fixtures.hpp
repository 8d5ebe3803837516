// Scenes built in code for the sim tests: a walled rectangular room, optional inner wall and
// objects, at 0.05 m/cell, origin (0, 0); and the World built from one.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "reasonnavi/sim/scene.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::sim::testing {

// A width x height [m] room with 0.2 m walls around; `inner_wall_x` > 0 adds a full-height wall
// slab [x, x + 0.2] across the whole room.
inline OccupancyGrid RoomGrid(double width_m, double height_m, double inner_wall_x = -1.0) {
  const double res = 0.05;
  GridFrame frame{.rows = static_cast<int>(std::lround(height_m / res)),
                  .cols = static_cast<int>(std::lround(width_m / res)),
                  .resolution_m = res,
                  .origin = {0.0, 0.0}};
  OccupancyGrid grid{frame, std::vector<CellState>(frame.size(), CellState::kFree)};
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      const Point2 p = frame.CellCenter({r, c});
      const bool border = p.x < 0.2 || p.y < 0.2 || p.x > width_m - 0.2 || p.y > height_m - 0.2;
      const bool inner = inner_wall_x > 0 && p.x > inner_wall_x && p.x < inner_wall_x + 0.2;
      if (border || inner) grid.cells[frame.Index({r, c})] = CellState::kOccupied;
    }
  }
  return grid;
}

inline SceneObject Box(const std::string& id, const std::string& category, double x0, double y0,
                       double x1, double y1, double height) {
  return SceneObject{.id = id,
                     .category = category,
                     .polygon = {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}},
                     .height_m = height};
}

inline Scene RoomScene(double width_m, double height_m, double inner_wall_x = -1.0,
                       std::vector<SceneObject> objects = {}) {
  Scene s;
  s.name = "room";
  s.map.kind = MapRefKind::kImage;
  s.map.relative_path = "map.png";
  s.walls = RoomGrid(width_m, height_m, inner_wall_x);
  s.objects = std::move(objects);
  return s;
}

// A scene World::Build rejects fails the test with its error.
inline World MakeWorld(const Scene& scene, const SimConfig& config = {}) {
  auto w = World::Build(scene, config);
  EXPECT_TRUE(w.has_value()) << (w ? "" : w.error().message);
  return std::move(*w);
}

}  // namespace reasonnavi::sim::testing
