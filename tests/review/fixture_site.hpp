// A small, fully specified site for the review tests: a 10 m x 6 m floor with four rectangular
// rooms (one named with HTML and script in it, to check that the page renders it as text),
// walls between them with door gaps, a grid of nodes in each room, a plan PNG and one
// overview render. Built from first principles so that the tests do not depend on the
// preprocessing pipeline.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "reasonnavi/core/site.hpp"
#include "reasonnavi/preprocess/image_io.hpp"

namespace reasonnavi::testing {

inline constexpr const char* kHostileRoomName =
    "<img src=x onerror=\"window.__xss=1\"><script>window.__xss=2</script>Lab & Co";

struct FixtureRoomBox {
  double x0, y0, x1, y1;
  const char* name;
  const char* type;
};

inline SiteMap MakeFixtureSite(const std::string& name = "ground", double x_offset = 0.0) {
  const std::vector<FixtureRoomBox> boxes = {
      {0.0, 0.0, 4.0, 6.0, "Kitchen", "kitchen"},
      {4.0, 0.0, 7.0, 6.0, "Bedroom", "bedroom"},
      {7.0, 0.0, 10.0, 3.0, kHostileRoomName, ""},
      {7.0, 3.0, 10.0, 6.0, "", ""},
  };
  SiteMap site;
  site.name = name;
  GridFrame frame{
      .rows = 120, .cols = 200, .resolution_m = 0.05, .origin = {.x = x_offset, .y = 0.0}};
  site.plan.grid.frame = frame;
  site.plan.grid.cells.assign(frame.size(), CellState::kFree);
  site.room_labels = LabelImage(frame.rows, frame.cols, 0);
  // Rooms: label cells by box; walls on box borders, with a 1 m door gap in each shared wall.
  for (int row = 0; row < frame.rows; ++row) {
    for (int col = 0; col < frame.cols; ++col) {
      const Point2 p = frame.CellCenter({.row = row, .col = col});
      const double x = p.x - x_offset, y = p.y;
      for (std::size_t k = 0; k < boxes.size(); ++k) {
        const auto& b = boxes[k];
        if (x >= b.x0 && x < b.x1 && y >= b.y0 && y < b.y1) {
          site.room_labels.at(row, col) = static_cast<std::int32_t>(k + 1);
        }
      }
      const bool outer = x < 0.1 || x > 9.9 || y < 0.1 || y > 5.9;
      const bool wall4 = std::abs(x - 4.0) < 0.05 && !(y > 2.5 && y < 3.5);
      const bool wall7 = std::abs(x - 7.0) < 0.05 && !(y > 1.0 && y < 2.0) && !(y > 4.0 && y < 5.0);
      const bool wall3 = x > 7.0 && std::abs(y - 3.0) < 0.05 && !(x > 8.0 && x < 9.0);
      if (outer || wall4 || wall7 || wall3) {
        site.plan.grid.cells[frame.Index({.row = row, .col = col})] = CellState::kOccupied;
        site.room_labels.at(row, col) = 0;
      }
    }
  }
  Image plan{.width = frame.cols, .height = frame.rows, .channels = 1};
  plan.pixels.resize(plan.size_bytes());
  for (std::size_t i = 0; i < frame.size(); ++i) {
    plan.pixels[i] = site.plan.grid.cells[i] == CellState::kOccupied ? 30 : 245;
  }
  site.plan.plan_png = preprocess::EncodePng(plan).value();
  site.plan.plan_pixel_to_world = frame.ImageToWorldTransform();
  site.plan.source_kind = MapSourceKind::kImage;
  site.plan.source_path = "fixture:" + name;

  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const auto& b = boxes[k];
    Room room;
    room.id = RoomId{static_cast<std::int64_t>(k)};
    room.number = static_cast<int>(k) + 1;
    room.name = b.name;
    room.type = b.type;
    room.polygon.outer.vertices = {{b.x0 + x_offset, b.y0},
                                   {b.x1 + x_offset, b.y0},
                                   {b.x1 + x_offset, b.y1},
                                   {b.x0 + x_offset, b.y1}};
    room.area_m2 = (b.x1 - b.x0) * (b.y1 - b.y0);
    room.centroid = {.x = (b.x0 + b.x1) / 2 + x_offset, .y = (b.y0 + b.y1) / 2};
    room.label_point = room.centroid;
    site.rooms.push_back(room);
    int number = 1;
    for (double y = b.y0 + 0.6; y < b.y1 - 0.4; y += 0.8) {
      for (double x = b.x0 + 0.6; x < b.x1 - 0.4; x += 0.8) {
        NavNode node;
        node.id = NodeId{static_cast<std::int64_t>(site.nodes.size())};
        node.number = number++;
        node.position = {.x = x + x_offset, .y = y};
        node.room = room.id;
        site.nodes.push_back(node);
      }
    }
  }
  auto door = [x_offset](double ax, double ay, double bx, double by) {
    return Segment2{.a = {.x = ax + x_offset, .y = ay}, .b = {.x = bx + x_offset, .y = by}};
  };
  site.adjacency = {
      {.a = RoomId{0}, .b = RoomId{1}, .shared_boundary_m = 6.0, .doors = {door(4, 2.5, 4, 3.5)}},
      {.a = RoomId{1}, .b = RoomId{2}, .shared_boundary_m = 3.0, .doors = {door(7, 1, 7, 2)}},
      {.a = RoomId{1}, .b = RoomId{3}, .shared_boundary_m = 3.0, .doors = {door(7, 4, 7, 5)}},
      {.a = RoomId{2}, .b = RoomId{3}, .shared_boundary_m = 3.0, .doors = {door(8, 3, 9, 3)}},
  };
  site.renders.push_back(Render{.kind = RenderKind::kRoomsOverview,
                                .width = plan.width,
                                .height = plan.height,
                                .pixel_to_world = site.plan.plan_pixel_to_world,
                                .png = site.plan.plan_png});
  site.parameters_json = "{\"fixture\":true}";
  site.provenance = {.source_path = site.plan.source_path,
                     .source_sha256 = std::string(64, '0'),
                     .reasonnavi_version = "test",
                     .created_utc = "2026-01-01T00:00:00Z"};
  return site;
}

}  // namespace reasonnavi::testing
