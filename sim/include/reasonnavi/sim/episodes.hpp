// reasonnavi/sim/episodes.hpp
//
// Seeded navigation episodes in a World:
//   objnav  - a category; any instance of it counts (HM3D ObjectNav).
//   imgnav  - one instance; the goal is a rendered first-person colour view of it (PNG).
//   textnav - one instance described from its attributes, its room and nearby objects.
// Starts are navigable cells in the connected component of the goal's success region, at a
// geodesic distance (to that region) of min_geodesic_m..max_geodesic_m, yaw a multiple of the
// turn angle. Episode i of a scene depends only on (seed, scene name, i): generation is
// independent of thread count and of other scenes.
//
// Example:
//   RN_ASSIGN_OR_RETURN(std::vector<Episode> eps,
//                       GenerateEpisodes(world, {.task = TaskKind::kObjNav, .count = 50}));
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/habitat.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/sim/scene.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::sim {

enum class SuccessMode {
  kObjectDistance,     // STOP within success_distance_m (1.0) of a target footprint, with no
                       // wall or other object between (default; the radius alone would count
                       // the far side of a wall, and starts outside a building).
  kHabitatViewpoints,  // STOP with geodesic < 0.1 m to a view point: a navigable cell within
                       // 1.0 m of a target footprint with line of sight to it.
};

struct SuccessConfig {
  SuccessMode mode = SuccessMode::kObjectDistance;
  // kObjectDistance: Euclidean to the footprint, in view [m].
  double success_distance_m = kHabitatObjectNav.success_distance_m;
  // kHabitatViewpoints: how far view points may lie [m].
  double viewpoint_radius_m = kHabitatObjectNav.success_distance_m;
  double viewpoint_success_m = 0.1;  // kHabitatViewpoints: geodesic to the nearest view point.
};
Status Validate(const SuccessConfig& config);

struct EpisodeConfig {
  TaskKind task = TaskKind::kObjNav;
  int count = 10;
  std::uint64_t random_seed = 1;
  double min_geodesic_m = 1.0;
  double max_geodesic_m = 30.0;
  SuccessConfig success;
  CameraConfig goal_camera{.width = 512, .height = 512, .hfov_deg = 79.0};  // imgnav views.
  std::vector<std::string> categories;  // objnav goal categories; empty = every category.
};
Status Validate(const EpisodeConfig& config);

struct Episode {
  std::string id;  // "<scene>/<task>/<index>".
  int index = 0;   // Within its scene and task.
  TaskKind task = TaskKind::kObjNav;
  GoalSpec goal;
  std::vector<int> targets;  // Object indices that count as the goal.
  Pose2 start;
  double start_geodesic_m = 0.0;  // d_0: geodesic start -> goal region [m].
  std::uint64_t seed = 0;         // Per-episode seed (detector, random agents).
  std::vector<Cell> goal_cells;   // The goal region used for d_t (success cells/view points).
};

// The goal region of a set of targets under `success`: for kObjectDistance, navigable cells
// within success_distance_m of a footprint that see it; for kHabitatViewpoints, the view points.
std::vector<Cell> GoalRegion(const World& world, const std::vector<int>& targets,
                             const SuccessConfig& success);

// Generates `config.count` episodes (fewer only if the scene has no feasible goal at all, which
// is kFailedPrecondition). Errors: kInvalidArgument (config).
Result<std::vector<Episode>> GenerateEpisodes(const World& world, const EpisodeConfig& config);

// Builds episode `index` (deterministic in seed, scene name, task, index).
// Errors: kFailedPrecondition if no feasible goal/start exists.
Result<Episode> GenerateEpisode(const World& world, const EpisodeConfig& config, int index);

// The scene's fixed episodes of `task`, completed (targets, goal spec, d_0).
// Errors: kFailedPrecondition if a fixed episode's start cannot reach its goal.
Result<std::vector<Episode>> FixedEpisodes(const World& world, const EpisodeConfig& config);

// TextNav description of object `index`: attributes, category, room, nearby objects.
std::string DescribeObject(const World& world, int index);
// The imgnav goal view of object `index` as PNG (a navigable view point facing it).
// Errors: kFailedPrecondition if no view point sees it; kInternal if encoding fails.
Result<EncodedImage> RenderGoalImage(const World& world, int index, const CameraConfig& camera,
                                     std::uint64_t seed);

}  // namespace reasonnavi::sim
