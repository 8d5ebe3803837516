// test_maps.hpp: small but complete SiteMaps for the cache tests (every field non-trivial).
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include "reasonnavi/core/site.hpp"

namespace reasonnavi::cache::testing {

inline SiteMap MakeTestMap(const std::string& name, std::uint32_t seed = 1, int rows = 40,
                           int cols = 60, int room_count = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(-10.0, 10.0);
  SiteMap map;
  map.name = name;
  map.plan.grid.frame = GridFrame{.rows = rows,
                                  .cols = cols,
                                  .resolution_m = 0.05,
                                  .origin = {.x = -1.25 + seed, .y = 0.1 / 3.0}};
  map.plan.grid.cells.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
  for (std::size_t i = 0; i < map.plan.grid.cells.size(); ++i) {
    map.plan.grid.cells[i] = static_cast<CellState>(rng() % 3);
  }
  map.plan.plan_png.resize(257);
  for (auto& b : map.plan.plan_png) b = static_cast<std::uint8_t>(rng());
  map.plan.plan_pixel_to_world = Affine2{
      .m00 = 0.05, .m01 = 0.0, .m02 = coord(rng), .m10 = 0.0, .m11 = -0.05, .m12 = coord(rng)};
  map.plan.labels = {
      TextLabel{.text = "KITCHEN", .position = {coord(rng), coord(rng)}, .height_m = 0.3},
      TextLabel{.text = "Bad \"room\" <b>&", .position = {coord(rng), coord(rng)}}};
  map.plan.source_kind = MapSourceKind::kDxf;
  map.plan.source_path = "/data/" + name + ".dxf";
  map.plan.notes = "units: mm from $INSUNITS";
  map.room_labels = LabelImage(rows, cols, 0);
  for (auto& v : map.room_labels.data)
    v = static_cast<std::int32_t>(rng() % static_cast<std::uint32_t>(room_count + 1));
  for (int k = 0; k < room_count; ++k) {
    Room room;
    room.id = RoomId{k};
    room.number = k + 1;
    room.name = k == 0 ? "kitchen" : "room " + std::to_string(k + 1);
    room.type = k == 0 ? "kitchen" : "";
    room.polygon.outer.vertices = {
        {0.0 + k, 0.0}, {1.0 + k, 0.0}, {1.0 + k, coord(rng)}, {0.0 + k, 1.0}};
    if (k == 1) {
      room.polygon.holes.push_back(Polygon2{{{0.2, 0.2}, {0.2, 0.4}, {0.4, 0.4}}});
      room.polygon.holes.push_back(Polygon2{{{0.5, 0.5}, {0.5, 0.6}, {0.6, 0.6}, {0.6, 0.55}}});
    }
    room.area_m2 = coord(rng) + 20.0;
    room.centroid = {coord(rng), coord(rng)};
    room.label_point = {coord(rng), coord(rng)};
    map.rooms.push_back(room);
  }
  for (int k = 0; k + 1 < room_count; ++k) {
    RoomAdjacency adjacency{
        .a = RoomId{k}, .b = RoomId{k + 1}, .shared_boundary_m = coord(rng) + 10};
    adjacency.doors.push_back(Segment2{{coord(rng), coord(rng)}, {coord(rng), coord(rng)}});
    if (k == 0) adjacency.doors.push_back(Segment2{{1, 2}, {3, 4}});
    map.adjacency.push_back(adjacency);
  }
  for (int i = 0; i < 3 * room_count + 1; ++i) {
    NavNode node;
    node.id = NodeId{i};
    node.number = i % 3 + 1;
    node.position = {coord(rng), coord(rng)};
    node.room = i == 3 * room_count ? RoomId{} : RoomId{i / 3};
    map.nodes.push_back(node);
  }
  Render overview{.kind = RenderKind::kRoomsOverview,
                  .room = RoomId{},
                  .width = 64,
                  .height = 32,
                  .pixel_to_world = map.plan.plan_pixel_to_world};
  overview.png.assign(100, 7);
  map.renders.push_back(overview);
  for (int k = 0; k < room_count; ++k) {
    for (RenderKind kind : {RenderKind::kRoomCrop, RenderKind::kRoomNodes}) {
      Render render{.kind = kind,
                    .room = RoomId{k},
                    .width = 30 + k,
                    .height = 20,
                    .pixel_to_world =
                        Affine2{.m00 = 0.01, .m02 = coord(rng), .m11 = -0.01, .m12 = coord(rng)}};
      render.png.resize(50 + static_cast<std::size_t>(k));
      for (auto& b : render.png) b = static_cast<std::uint8_t>(rng());
      map.renders.push_back(render);
    }
  }
  map.parameters_json = R"({"segmentation":{"method":"adaptive"},"nodes":{"radius_m":0.5}})";
  map.provenance = Provenance{.source_path = map.plan.source_path,
                              .source_sha256 = std::string(64, 'a'),
                              .reasonnavi_version = "0.1.0",
                              .created_utc = "2026-12-14T03:00:00Z"};
  return map;
}

inline bool SameMap(const SiteMap& a, const SiteMap& b) {
  return a.name == b.name && a.plan.grid == b.plan.grid && a.plan.plan_png == b.plan.plan_png &&
         a.plan.plan_pixel_to_world == b.plan.plan_pixel_to_world &&
         a.plan.labels == b.plan.labels && a.plan.source_kind == b.plan.source_kind &&
         a.plan.source_path == b.plan.source_path && a.plan.notes == b.plan.notes &&
         a.room_labels == b.room_labels && a.rooms == b.rooms && a.adjacency == b.adjacency &&
         a.nodes == b.nodes && a.renders == b.renders && a.parameters_json == b.parameters_json &&
         a.provenance == b.provenance;
}

}  // namespace reasonnavi::cache::testing
