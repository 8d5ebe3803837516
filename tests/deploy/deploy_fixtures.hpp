// Scenes and episodes built in code for the deploy tests: two rooms (bedroom | kitchen) split
// by a wall with a door (on tests/sim's RoomGrid), a bed in the bedroom and a chair in the kitchen;
// 0.05 m/cell. WrittenHouse: a generated house on disk.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "reasonnavi/deploy/scene_map.hpp"
#include "reasonnavi/sim/episodes.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/scene.hpp"
#include "reasonnavi/sim/scene_generation.hpp"
#include "reasonnavi/sim/world.hpp"
#include "sim_fixtures.hpp"  // tests/sim

namespace reasonnavi::deploy::testing {

inline constexpr double kWidthM = 8.0;
inline constexpr double kHeightM = 4.0;
inline constexpr double kWallX0 = 4.0;  // Inner wall slab [4.0, 4.2] with a door y in [1.5, 2.5].
inline constexpr double kWallX1 = 4.2;

inline Polygon2 Rect(double x0, double y0, double x1, double y1) {
  return {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
}

// sim's walled room with its inner wall slab, and a door cut into the slab.
inline OccupancyGrid TwoRoomGrid() {
  OccupancyGrid grid = sim::testing::RoomGrid(kWidthM, kHeightM, kWallX0);
  const GridFrame& f = grid.frame;
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const Point2 p = f.CellCenter({r, c});
      if (p.x > kWallX0 && p.x < kWallX1 && p.y >= 1.5 && p.y <= 2.5) {
        grid.cells[f.Index({r, c})] = CellState::kFree;
      }
    }
  }
  return grid;
}

// `annotated`: with the two room annotations (else rooms come from segmentation).
inline sim::Scene TwoRoomScene(bool annotated = true) {
  sim::Scene s;
  s.name = "two_rooms";
  s.map.kind = sim::MapRefKind::kImage;
  s.map.relative_path = "map.png";
  s.walls = TwoRoomGrid();
  s.objects = {
      {.id = "bed_1", .category = "bed", .polygon = Rect(0.8, 0.8, 2.0, 1.8), .height_m = 0.6},
      {.id = "chair_1", .category = "chair", .polygon = Rect(6.6, 2.8, 7.1, 3.3), .height_m = 0.9}};
  if (annotated) {
    s.rooms = {{.name = "bedroom", .type = "bedroom", .polygon = Rect(0.2, 0.2, kWallX0, 3.8)},
               {.name = "kitchen", .type = "kitchen", .polygon = Rect(kWallX1, 0.2, 7.8, 3.8)}};
  }
  return s;
}

// A world, one objnav episode for `goal` from `start`, and its context. Not movable: the
// context refers to the members.
struct EpisodeFixture {
  sim::World world;
  sim::Episode episode;
  sim::DistanceField geodesic;
  sim::SuccessConfig success;

  sim::EpisodeContext context() const {
    return {.world = world, .episode = episode, .geodesic = geodesic, .success = success};
  }
};

inline std::unique_ptr<EpisodeFixture> MakeEpisode(const sim::Scene& scene, const std::string& goal,
                                                   Pose2 start, std::uint64_t seed = 1) {
  Result<sim::World> world = sim::World::Build(scene, sim::SimConfig{});
  EXPECT_TRUE(world) << ToString(world.error());
  sim::EpisodeConfig ec{.task = sim::TaskKind::kObjNav, .count = 1, .random_seed = seed};
  ec.categories = {goal};
  Result<sim::Episode> episode = sim::GenerateEpisode(*world, ec, 0);
  EXPECT_TRUE(episode) << ToString(episode.error());
  episode->start = start;
  episode->seed = seed;
  sim::DistanceField field = world->GeodesicField(episode->goal_cells);
  return std::unique_ptr<EpisodeFixture>(new EpisodeFixture{
      .world = std::move(*world), .episode = std::move(*episode), .geodesic = std::move(field)});
}

// Generated house 7 (5 rooms) written to `dir` with `labels` on its plans and read back as
// `reasonnavi eval` reads it.
inline sim::Scene WrittenHouse(sim::PlanLabels labels, const std::filesystem::path& dir) {
  Result<sim::GeneratedScene> h =
      sim::GenerateHouse({.random_seed = 7, .labels = labels, .rooms = 5});
  EXPECT_TRUE(h) << ToString(h.error());
  EXPECT_TRUE(sim::WriteGeneratedScene(*h, dir));
  Result<sim::Scene> scene = sim::LoadScene(dir / "scene.json", SceneMapLoader());
  EXPECT_TRUE(scene) << ToString(scene.error());
  return *scene;
}

}  // namespace reasonnavi::deploy::testing
