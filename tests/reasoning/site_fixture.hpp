// site_fixture.hpp: a small real two-room site (10 m x 6 m, a wall with a door at x = 5 m), with
// named rooms, numbered nodes and real renders from preprocess::RenderForMllm.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include "reasonnavi/core/site.hpp"
#include "reasonnavi/preprocess/render.hpp"

namespace reasonnavi::testing {

inline SiteMap TwoRoomSite(const std::string& left_name = "BEDROOM",
                           const std::string& right_name = "KITCHEN") {
  SiteMap site;
  site.name = "ground";
  const int rows = 120, cols = 200;
  OccupancyGrid& grid = site.plan.grid;
  grid.frame = GridFrame{.rows = rows, .cols = cols, .resolution_m = 0.05, .origin = {0.0, 0.0}};
  grid.cells.assign(grid.frame.size(), CellState::kFree);
  site.room_labels = LabelImage(rows, cols, 0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const bool border = r < 2 || c < 2 || r >= rows - 2 || c >= cols - 2;
      const bool wall = (c == 99 || c == 100) && !(r >= 50 && r < 70);  // Door 1 m wide.
      // A block of furniture in the right room's corner (hides part of the view).
      const bool block = r >= 10 && r < 40 && c >= 170 && c < 190;
      if (border || wall || block) {
        grid.cells[grid.frame.Index({r, c})] = CellState::kOccupied;
      } else {
        site.room_labels.at(r, c) = c < 100 ? 1 : 2;
      }
    }
  }
  auto box = [](double x0, double y0, double x1, double y1) {
    return PolygonWithHoles2{.outer =
                                 Polygon2{.vertices = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}}};
  };
  site.rooms.push_back(Room{.id = RoomId{0},
                            .number = 1,
                            .name = left_name,
                            .polygon = box(0.1, 0.1, 4.95, 5.9),
                            .area_m2 = 28.6,
                            .centroid = {2.5, 3.0},
                            .label_point = {2.5, 3.0}});
  site.rooms.push_back(Room{.id = RoomId{1},
                            .number = 2,
                            .name = right_name,
                            .polygon = box(5.05, 0.1, 9.9, 5.9),
                            .area_m2 = 27.4,
                            .centroid = {7.5, 3.0},
                            .label_point = {7.5, 3.0}});
  site.adjacency.push_back(RoomAdjacency{.a = RoomId{0},
                                         .b = RoomId{1},
                                         .shared_boundary_m = 5.8,
                                         .doors = {Segment2{{5.0, 2.5}, {5.0, 3.5}}}});
  const std::vector<std::pair<Point2, int>> nodes = {{{1.0, 1.0}, 0}, {{2.5, 3.0}, 0},
                                                     {{4.0, 5.0}, 0}, {{9.4, 5.4}, 1},
                                                     {{7.0, 3.0}, 1}, {{6.0, 1.0}, 1}};
  int number[2] = {0, 0};
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int room = nodes[i].second;
    site.nodes.push_back(NavNode{.id = NodeId{static_cast<std::int64_t>(i)},
                                 .number = ++number[room],
                                 .position = nodes[i].first,
                                 .room = RoomId{room}});
  }
  site.parameters_json = "{}";
  site.provenance = Provenance{.source_path = "fixture",
                               .source_sha256 = "0",
                               .reasonnavi_version = "test",
                               .created_utc = "2026-01-01T00:00:00Z"};
  auto renders = preprocess::RenderForMllm(site);
  if (!renders) {  // A broken fixture: nothing below can be meaningful.
    std::fprintf(stderr, "TwoRoomSite: %s\n", ToString(renders.error()).c_str());
    std::abort();
  }
  site.renders = *renders;
  return site;
}

}  // namespace reasonnavi::testing
