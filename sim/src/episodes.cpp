// Seeded episode generation, goal descriptions and goal images; metric formulas.
#include "reasonnavi/sim/episodes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include "episodes_internal.hpp"
#include "random.hpp"
#include "reasonnavi/sim/metrics.hpp"
#include "reasonnavi/sim/scene_generation.hpp"

namespace reasonnavi::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t HashString(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (char ch : s) h = (h ^ static_cast<std::uint8_t>(ch)) * 1099511628211ull;
  return h;
}

Error Bad(const std::string& field, const std::string& what) {
  return MakeError(ErrorCode::kInvalidArgument, field, ": ", what);
}

}  // namespace

EpisodeMetrics ComputeMetrics(const MetricInputs& in) {
  EpisodeMetrics m;
  m.success = in.success ? 1.0 : 0.0;
  m.dtg_m = in.dtg_m;
  const double l = in.d0_m, p = in.path_m;
  if (in.success) m.spl = (std::max(p, l) > 0) ? l / std::max(p, l) : 1.0;
  if (!std::isfinite(in.dtg_m)) {
    m.soft_spl = 0.0;
  } else if (l <= 0) {
    m.soft_spl = in.dtg_m <= 0 ? 1.0 : 0.0;
  } else {
    m.soft_spl = std::max(0.0, 1.0 - in.dtg_m / l) * l / std::max(l, p);
  }
  return m;
}

Status Validate(const SuccessConfig& c) {
  if (!(c.success_distance_m > 0)) return Bad("success.success_distance_m", "must be > 0");
  if (!(c.viewpoint_radius_m > 0)) return Bad("success.viewpoint_radius_m", "must be > 0");
  if (!(c.viewpoint_success_m > 0)) return Bad("success.viewpoint_success_m", "must be > 0");
  return OkStatus();
}

Status Validate(const EpisodeConfig& c) {
  if (c.count < 0) return Bad("episodes.count", "must be >= 0");
  if (!(c.min_geodesic_m >= 0 && c.max_geodesic_m > c.min_geodesic_m)) {
    return Bad("episodes.min_geodesic_m/max_geodesic_m", "need 0 <= min < max");
  }
  RN_RETURN_IF_ERROR(Validate(c.success));
  RN_RETURN_IF_ERROR(Validate(c.goal_camera));
  return OkStatus();
}

std::vector<Cell> GoalRegion(const World& world, const std::vector<int>& targets,
                             const SuccessConfig& success) {
  std::set<Cell> cells;
  for (int t : targets) {
    const auto near = success.mode == SuccessMode::kObjectDistance
                          ? world.CellsNearObject(t, success.success_distance_m, true)
                          : world.CellsNearObject(t, success.viewpoint_radius_m, true);
    cells.insert(near.begin(), near.end());
  }
  return {cells.begin(), cells.end()};
}

namespace {

std::string RoomOf(const World& world, Point2 p) {
  for (const auto& r : world.scene().rooms) {
    if (Contains(r.polygon, p)) return r.name;
  }
  return "";
}

Point2 ObjectCentre(const SceneObject& o) { return Centroid({o.polygon, {}}); }

std::string AttributePhrase(const SceneObject& o) {
  std::string s;
  for (const char* key : {"size", "color", "material", "style"}) {
    if (auto it = o.attributes.find(key); it != o.attributes.end() && !it->second.empty()) {
      s += it->second + " ";
    }
  }
  return s + o.category;
}

}  // namespace

std::string DescribeObject(const World& world, int index) {
  const auto& objects = world.scene().objects;
  const SceneObject& o = objects[static_cast<std::size_t>(index)];
  const Point2 c = ObjectCentre(o);
  std::ostringstream s;
  s << "the " << AttributePhrase(o);
  if (!o.description.empty()) s << " (" << o.description << ")";
  const std::string room = RoomOf(world, c);
  if (!room.empty()) s << " in the " << room;
  std::vector<std::pair<double, int>> near;
  for (std::size_t j = 0; j < objects.size(); ++j) {
    if (static_cast<int>(j) == index || objects[j].category == o.category) continue;
    const double d = Distance(c, ObjectCentre(objects[j]));
    if (d <= 3.0 && RoomOf(world, ObjectCentre(objects[j])) == room)
      near.push_back({d, static_cast<int>(j)});
  }
  std::sort(near.begin(), near.end());
  if (!near.empty()) {
    s << ", near the " << AttributePhrase(objects[static_cast<std::size_t>(near[0].second)]);
    if (near.size() > 1)
      s << " and the " << AttributePhrase(objects[static_cast<std::size_t>(near[1].second)]);
  }
  std::string text = s.str();
  text[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
  return text + ".";
}

Result<EncodedImage> RenderGoalImage(const World& world, int index, const CameraConfig& camera,
                                     std::uint64_t seed) {
  const SceneObject& o = world.scene().objects[static_cast<std::size_t>(index)];
  const Point2 c = ObjectCentre(o);
  std::vector<Cell> cells = world.CellsNearObject(index, 2.5, true);
  std::vector<Cell> far;
  for (const Cell& cell : cells) {
    if (world.DistanceToObject(world.frame().CellCenter(cell), index) >= 0.6) far.push_back(cell);
  }
  if (!far.empty()) cells = far;
  if (cells.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "object '", o.id, "': no view point sees it");
  }
  Rng rng(seed);
  Pose2 best_pose;
  int best_pixels = -1;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const Cell cell = cells[static_cast<std::size_t>(rng.Below(static_cast<int>(cells.size())))];
    const Point2 p = world.frame().CellCenter(cell);
    const Pose2 pose{p.x, p.y, std::atan2(c.y - p.y, c.x - p.x)};
    CameraConfig small = camera;
    small.width = std::max(32, camera.width / 4);
    small.height = std::max(24, camera.height / 4);
    const RenderedFrame f = world.Render(pose, small);
    const int pixels =
        static_cast<int>(std::count(f.instance.data.begin(), f.instance.data.end(), index));
    if (pixels > best_pixels) {
      best_pixels = pixels;
      best_pose = pose;
    }
  }
  if (best_pixels <= 0) {
    return MakeError(ErrorCode::kFailedPrecondition, "object '", o.id,
                     "': not visible from any view point");
  }
  return EncodePngImage(world.RenderColor(best_pose, camera));
}

namespace {

struct Candidate {
  std::vector<int> targets;
  std::string category;
};

// Builds the goal, region and field for `targets`, then samples a start. nullopt-like via
// empty goal_cells when infeasible.
Result<Episode> BuildEpisode(const World& world, const EpisodeConfig& config, TaskKind task,
                             const std::vector<int>& targets, Rng& rng, std::uint64_t seed,
                             const std::optional<Pose2>& fixed_start, DistanceField* field_out) {
  Episode ep;
  ep.task = task;
  ep.targets = targets;
  ep.seed = seed;
  const auto& objects = world.scene().objects;
  const SceneObject& first = objects[static_cast<std::size_t>(targets.front())];
  ep.goal.category = first.category;
  ep.goal_cells = GoalRegion(world, targets, config.success);
  if (ep.goal_cells.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "object '", first.id,
                     "': no navigable goal region");
  }
  DistanceField field = world.GeodesicField(ep.goal_cells);
  if (fixed_start) {
    ep.start = *fixed_start;
    ep.start_geodesic_m = world.FieldAt(field, fixed_start->position());
    if (!std::isfinite(ep.start_geodesic_m)) {
      return MakeError(ErrorCode::kFailedPrecondition, "start (", fixed_start->x, ", ",
                       fixed_start->y, ") cannot reach the goal '", first.id, "'");
    }
  } else {
    std::vector<int> starts;
    for (int i = 0; i < static_cast<int>(field.distance.size()); ++i) {
      const double d = field.distance[static_cast<std::size_t>(i)];
      if (d >= config.min_geodesic_m && d <= config.max_geodesic_m) starts.push_back(i);
    }
    if (starts.empty()) {
      return MakeError(ErrorCode::kFailedPrecondition, "object '", first.id,
                       "': no start at geodesic ", config.min_geodesic_m, "..",
                       config.max_geodesic_m, " m");
    }
    const int s = starts[static_cast<std::size_t>(rng.Below(static_cast<int>(starts.size())))];
    const Point2 p = world.frame().CellCenter(world.navigable().CellOf(s));
    const int turns = static_cast<int>(std::round(360.0 / world.config().agent.turn_angle_deg));
    const double yaw =
        NormalizeAngle(rng.Below(std::max(1, turns)) * world.config().agent.turn_angle_deg *
                       std::numbers::pi / 180.0);
    ep.start = {p.x, p.y, yaw};
    ep.start_geodesic_m = field.distance[static_cast<std::size_t>(s)];
  }
  ep.goal.kind = task == TaskKind::kObjNav   ? GoalKind::kObject
                 : task == TaskKind::kImgNav ? GoalKind::kImage
                                             : GoalKind::kText;
  if (task == TaskKind::kTextNav) {
    ep.goal.text = DescribeObject(world, targets.front());
  } else if (task == TaskKind::kImgNav) {
    RN_ASSIGN_OR_RETURN(ep.goal.image_png, RenderGoalImage(world, targets.front(),
                                                           config.goal_camera, MixSeed(seed, 77)));
  }
  if (field_out != nullptr) *field_out = std::move(field);
  return ep;
}

std::vector<Candidate> Candidates(const World& world, const EpisodeConfig& config) {
  std::vector<Candidate> out;
  const auto& objects = world.scene().objects;
  if (config.task == TaskKind::kObjNav) {
    std::vector<std::string> cats;
    for (const auto& o : objects) {
      if (std::find(cats.begin(), cats.end(), o.category) != cats.end()) continue;
      if (!config.categories.empty() &&
          std::find(config.categories.begin(), config.categories.end(), o.category) ==
              config.categories.end()) {
        continue;
      }
      cats.push_back(o.category);
    }
    std::sort(cats.begin(), cats.end());
    for (const auto& c : cats) {
      Candidate cand{.category = c};
      for (std::size_t i = 0; i < objects.size(); ++i) {
        if (objects[i].category == c) cand.targets.push_back(static_cast<int>(i));
      }
      out.push_back(cand);
    }
  } else {
    for (std::size_t i = 0; i < objects.size(); ++i) {
      out.push_back({.targets = {static_cast<int>(i)}, .category = objects[i].category});
    }
  }
  return out;
}

}  // namespace

Result<Episode> GenerateEpisodeWithField(const World& world, const EpisodeConfig& config, int index,
                                         DistanceField* field) {
  RN_RETURN_IF_ERROR(Validate(config));
  const std::vector<Candidate> cands = Candidates(world, config);
  if (cands.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "scene '", world.scene().name,
                     "' has no objects for ", std::string(TaskName(config.task)));
  }
  const std::uint64_t seed =
      MixSeed(MixSeed(MixSeed(config.random_seed, HashString(world.scene().name)),
                      static_cast<std::uint64_t>(config.task)),
              static_cast<std::uint64_t>(index));
  Rng rng(seed);
  Error last = MakeError(ErrorCode::kFailedPrecondition, "no feasible goal");
  for (int attempt = 0; attempt < 32; ++attempt) {
    const Candidate& c = cands[static_cast<std::size_t>(rng.Below(static_cast<int>(cands.size())))];
    auto ep = BuildEpisode(world, config, config.task, c.targets, rng, seed, std::nullopt, field);
    if (ep) {
      ep->index = index;
      ep->id = world.scene().name + "/" + std::string(TaskName(config.task)) + "/" +
               std::to_string(index);
      return ep;
    }
    last = ep.error();
  }
  return WithContext(last, "scene '" + world.scene().name + "': episode " + std::to_string(index));
}

Result<Episode> GenerateEpisode(const World& world, const EpisodeConfig& config, int index) {
  return GenerateEpisodeWithField(world, config, index, nullptr);
}

Result<std::vector<Episode>> GenerateEpisodes(const World& world, const EpisodeConfig& config) {
  std::vector<Episode> out;
  for (int i = 0; i < config.count; ++i) {
    RN_ASSIGN_OR_RETURN(Episode e, GenerateEpisode(world, config, i));
    out.push_back(std::move(e));
  }
  return out;
}

Result<Episode> FixedEpisodeWithField(const World& world, const EpisodeConfig& config,
                                      int fixed_index, DistanceField* field) {
  const FixedEpisode& fe = world.scene().episodes[static_cast<std::size_t>(fixed_index)];
  std::vector<int> targets;
  const auto& objects = world.scene().objects;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (fe.task == TaskKind::kObjNav ? objects[i].category == fe.goal : objects[i].id == fe.goal) {
      targets.push_back(static_cast<int>(i));
    }
  }
  if (targets.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "scene '", world.scene().name,
                     "': fixed episode goal '", fe.goal, "' not found");
  }
  const std::uint64_t seed = MixSeed(MixSeed(config.random_seed, HashString(world.scene().name)),
                                     1000003ull + static_cast<std::uint64_t>(fixed_index));
  Rng rng(seed);
  auto ep = BuildEpisode(world, config, fe.task, targets, rng, seed, fe.start, field);
  if (!ep)
    return WithContext(ep.error(), "scene '" + world.scene().name + "': fixed episode " +
                                       std::to_string(fixed_index));
  ep->index = fixed_index;
  ep->id = world.scene().name + "/" + std::string(TaskName(fe.task)) + "/fixed" +
           std::to_string(fixed_index);
  return ep;
}

Result<std::vector<Episode>> FixedEpisodes(const World& world, const EpisodeConfig& config) {
  std::vector<Episode> out;
  for (std::size_t i = 0; i < world.scene().episodes.size(); ++i) {
    if (world.scene().episodes[i].task != config.task) continue;
    RN_ASSIGN_OR_RETURN(Episode e,
                        FixedEpisodeWithField(world, config, static_cast<int>(i), nullptr));
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace reasonnavi::sim
