// The reasonnavi agent for eval/navigate: scene sites, scene bundles and the cached waypoint
// lookup, eval reasoners, the agent factory.
#include "reasonnavi_agent.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>

#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/core/text.hpp"
#include "reasonnavi/preprocess/node_sampling.hpp"
#include "reasonnavi/preprocess/room_segmentation.hpp"
#include "reasonnavi/reasoning/prior.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::cli {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

int RoomAt(const SiteMap& site, Point2 p) {
  const auto cell = site.plan.grid.frame.WorldToCell(p);
  if (!cell || !site.room_labels.Contains(*cell)) return -1;
  return site.room_labels.at(*cell) - 1;
}

// The node of each room with the largest visible free area (best vantage); -1 if none.
std::vector<int> VantageNodes(const SiteMap& site) {
  std::vector<int> best(site.rooms.size(), -1);
  std::vector<double> area(site.rooms.size(), -1.0);
  for (std::size_t i = 0; i < site.nodes.size(); ++i) {
    const NavNode& n = site.nodes[i];
    if (!n.room.valid() || n.room.value >= static_cast<std::int64_t>(site.rooms.size())) continue;
    const double a = reasoning::VisibleFreeArea(site.plan.grid, n.position, 5.0);
    const auto r = static_cast<std::size_t>(n.room.value);
    if (a > area[r]) {
      area[r] = a;
      best[r] = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace

Result<ReasonerSpec> ParseReasonerSpec(std::string_view spec) {
  ReasonerSpec out;
  out.text = std::string(spec);
  if (spec == "oracle") {
    out.kind = ReasonerKind::kOracle;
  } else if (spec == "builtin:prior") {
    out.kind = ReasonerKind::kBuiltinPrior;
  } else if (spec == "cached") {
    out.kind = ReasonerKind::kCached;
  } else if (spec.rfind("noisy:", 0) == 0) {
    const std::string num(spec.substr(6));
    char* end = nullptr;
    const double p = std::strtod(num.c_str(), &end);
    if (num.empty() || end != num.c_str() + num.size() || !(p >= 0.0 && p <= 1.0)) {
      return MakeError(ErrorCode::kInvalidArgument, "--reasoner noisy:P needs P in [0, 1], got '",
                       std::string(spec), "'");
    }
    out.kind = ReasonerKind::kNoisy;
    out.p = p;
  } else {
    return MakeError(ErrorCode::kInvalidArgument, "--reasoner '", std::string(spec),
                     "' is not one of cached, builtin:prior, oracle, noisy:P");
  }
  return out;
}

Result<std::shared_ptr<const SceneSite>> SiteForScene(const sim::Scene& scene) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const SceneSite>> cache;
  const std::string key = scene.name + "|" + scene.file.string();
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  auto out = std::make_shared<SceneSite>();
  SiteMap& site = out->site;
  site.name = scene.name;
  site.plan.grid = scene.walls;
  const GridFrame& f = scene.walls.frame;
  if (!scene.rooms.empty()) {
    site.room_labels = LabelImage(f.rows, f.cols, 0);
    for (std::size_t k = 0; k < scene.rooms.size(); ++k) {
      const sim::SceneRoom& sr = scene.rooms[k];
      Room room;
      room.id = RoomId{static_cast<std::int64_t>(k)};
      room.number = static_cast<int>(k) + 1;
      room.name = sr.name;
      room.type = sr.type;
      room.polygon.outer = sr.polygon;
      room.centroid = Centroid(room.polygon);
      room.label_point = room.centroid;
      const Box2 box = BoundingBox(sr.polygon);
      const Cell a = f.WorldToCellUnchecked({box.min.x, box.max.y});
      const Cell b = f.WorldToCellUnchecked({box.max.x, box.min.y});
      int cells = 0;
      for (int r = std::max(0, a.row); r <= std::min(f.rows - 1, b.row); ++r) {
        for (int c = std::max(0, a.col); c <= std::min(f.cols - 1, b.col); ++c) {
          if (site.room_labels.at(r, c) != 0) continue;
          if (scene.walls.at({r, c}) != CellState::kFree) continue;
          if (!Contains(sr.polygon, f.CellCenter({r, c}))) continue;
          site.room_labels.at(r, c) = static_cast<std::int32_t>(k) + 1;
          ++cells;
        }
      }
      room.area_m2 = cells * f.resolution_m * f.resolution_m;
      site.rooms.push_back(std::move(room));
    }
  } else {
    RN_ASSIGN_OR_RETURN(preprocess::RoomSegmentation seg, preprocess::SegmentRooms(scene.walls));
    site.room_labels = seg.labels;
    for (int k = 0; k < seg.room_count; ++k) {
      Room room;
      room.id = RoomId{k};
      room.number = k + 1;
      site.rooms.push_back(room);
    }
    std::vector<double> sx(site.rooms.size(), 0.0), sy(site.rooms.size(), 0.0),
        n(site.rooms.size(), 0.0);
    for (int r = 0; r < f.rows; ++r) {
      for (int c = 0; c < f.cols; ++c) {
        const int l = seg.labels.at(r, c) - 1;
        if (l < 0 || l >= seg.room_count) continue;
        const Point2 p = f.CellCenter({r, c});
        sx[static_cast<std::size_t>(l)] += p.x;
        sy[static_cast<std::size_t>(l)] += p.y;
        n[static_cast<std::size_t>(l)] += 1.0;
      }
    }
    for (std::size_t k = 0; k < site.rooms.size(); ++k) {
      if (n[k] > 0)
        site.rooms[k].centroid = site.rooms[k].label_point = {sx[k] / n[k], sy[k] / n[k]};
      site.rooms[k].area_m2 = n[k] * f.resolution_m * f.resolution_m;
    }
  }
  RN_ASSIGN_OR_RETURN(site.nodes, preprocess::SampleNodes(scene.walls, site.room_labels));
  if (site.nodes.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "scene '", scene.name,
                     "' has no navigation nodes");
  }
  std::lock_guard<std::mutex> lock(mutex);
  auto [it, inserted] = cache.emplace(key, std::move(out));
  return it->second;
}

Result<std::vector<executor::GoalCandidate>> ReasonCandidates(const ReasonerSpec& spec,
                                                              const sim::EpisodeContext& ctx,
                                                              const SceneSite& scene_site) {
  const SiteMap& site = scene_site.site;
  std::vector<executor::GoalCandidate> out;
  if (spec.kind == ReasonerKind::kCached) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        "--reasoner cached reads the bundle (CachedWaypointCandidates), not a scene site");
  }
  if (spec.kind == ReasonerKind::kBuiltinPrior) {
    RN_ASSIGN_OR_RETURN(reasoning::Candidate c, reasoning::PriorCandidate(ctx.episode.goal, site));
    out.push_back({.position = c.position, .score = 1.0, .label = "builtin:prior"});
    for (NodeId n : c.node_alternatives) {
      if (out.size() >= 3) break;
      if (n.valid() && n.value < static_cast<std::int64_t>(site.nodes.size())) {
        out.push_back({.position = site.nodes[static_cast<std::size_t>(n.value)].position,
                       .score = 0.5,
                       .label = "builtin:prior alternative"});
      }
    }
    return out;
  }
  // Ground-truth reasoners.
  const std::vector<int>& targets = ctx.episode.targets;
  if (targets.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "episode ", ctx.episode.id, " has no targets");
  }
  // Per target instance, the node the start reaches soonest among those within success reach
  // of its footprint that see it (no wall between: the success radius reaches through walls,
  // the detector does not), else the node nearest the footprint; instances ranked by that geodesic
  // from the start. This is the upper bound of a reasoner that knows where the object is:
  // it picks the instance an optimal agent would go to, and the node on the near side of it.
  const double reach_m = 0.75 * ctx.success.success_distance_m;
  std::optional<Cell> start_cell = ctx.world.frame().WorldToCell(ctx.episode.start.position());
  if (!start_cell) {
    return MakeError(ErrorCode::kFailedPrecondition, "episode ", ctx.episode.id,
                     " starts off the map");
  }
  const sim::DistanceField from_start = ctx.world.GeodesicField({*start_cell});
  struct Choice {
    double geodesic = kInf;   // Start to node [m].
    double footprint = kInf;  // Node to the target footprint [m].
    int node = -1;
  };
  std::vector<std::pair<double, executor::GoalCandidate>> ranked;
  for (int t : targets) {
    Choice near, nearest;
    for (std::size_t i = 0; i < site.nodes.size(); ++i) {
      const Point2 p = site.nodes[i].position;
      const double g = ctx.world.FieldAt(from_start, p);
      if (!std::isfinite(g)) continue;
      const double d = ctx.world.DistanceToObject(p, t);
      if (g < near.geodesic && ctx.world.SeesObject(p, t, reach_m))
        near = {g, d, static_cast<int>(i)};
      if (d < nearest.footprint) nearest = {g, d, static_cast<int>(i)};
    }
    const Choice& c = near.node >= 0 ? near : nearest;
    if (c.node < 0) continue;
    ranked.push_back({c.geodesic + c.footprint,
                      {.position = site.nodes[static_cast<std::size_t>(c.node)].position,
                       .score = 1.0 / (1.0 + c.footprint),
                       .label = "oracle"}});
  }
  if (ranked.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "no navigation node of scene '",
                     ctx.scene().name, "' can reach the goal of ", ctx.episode.id);
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<executor::GoalCandidate> oracle;
  for (const auto& [cost, candidate] : ranked) {
    if (oracle.size() >= 3) break;
    oracle.push_back(candidate);
  }
  if (spec.kind == ReasonerKind::kOracle) return oracle;

  // noisy:P
  std::mt19937_64 rng(sim::MixSeed(ctx.episode.seed, 0x6e6f697379ULL));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const int right_room = RoomAt(site, oracle.front().position);
  const std::vector<int> vantage = VantageNodes(site);
  std::vector<int> rooms;  // Other rooms that have a vantage node.
  for (std::size_t r = 0; r < site.rooms.size(); ++r) {
    if (static_cast<int>(r) != right_room && vantage[r] >= 0) rooms.push_back(static_cast<int>(r));
  }
  const bool right = uni(rng) < spec.p || rooms.empty();
  if (right) {
    // The right room: the oracle's ranking (noisy:1 is the oracle).
    out = oracle;
    for (executor::GoalCandidate& c : out) c.label = "noisy: right room";
  } else {
    // Plausible wrong room: weight by the object-to-room prior of its type (small floor).
    const auto prior = reasoning::ObjectRoomPrior(ctx.episode.goal.category);
    std::vector<double> w;
    for (int r : rooms) {
      const Room& room = site.rooms[static_cast<std::size_t>(r)];
      const std::string type =
          ToLower(room.type.empty() ? reasoning::RoomTypeOf(room.name) : room.type);
      double weight = 0.05;
      for (const auto& [t, pw] : prior) {
        if (ToLower(t) == type) weight += pw;
      }
      w.push_back(weight);
    }
    std::discrete_distribution<int> pick(w.begin(), w.end());
    const int room = rooms[static_cast<std::size_t>(pick(rng))];
    out.push_back(
        {.position =
             site.nodes[static_cast<std::size_t>(vantage[static_cast<std::size_t>(room)])].position,
         .score = 1.0,
         .label = "noisy: wrong room " + std::to_string(room + 1)});
    rooms.erase(std::find(rooms.begin(), rooms.end(), room));
  }
  // Ranked fall-backs: other rooms in a seeded order (the right room may be among them).
  if (!right && right_room >= 0 && vantage[static_cast<std::size_t>(right_room)] >= 0) {
    rooms.push_back(-1);  // Placeholder for the right room: the oracle node.
  }
  std::shuffle(rooms.begin(), rooms.end(), rng);
  for (int r : rooms) {
    if (out.size() >= 3) break;
    if (r < 0) {
      out.push_back(oracle.front());
      out.back().label = "noisy: fallback (right room)";
    } else {
      out.push_back(
          {.position =
               site.nodes[static_cast<std::size_t>(vantage[static_cast<std::size_t>(r)])].position,
           .score = 0.5,
           .label = "noisy: fallback room " + std::to_string(r + 1)});
    }
  }
  return out;
}

Result<MapId> FindSceneMap(const cache::Bundle& bundle, const std::string& scene_name,
                           const std::string& map_name, bool allow_only_map) {
  if (!map_name.empty()) return bundle.FindMap(map_name);
  Result<MapId> by_name = bundle.FindMap(scene_name);
  if (by_name || !allow_only_map) {
    if (by_name) return by_name;
    return WithContext(by_name.error(), "scene '" + scene_name + "'");
  }
  RN_ASSIGN_OR_RETURN(std::vector<cache::MapSummary> maps, bundle.ListMaps());
  if (maps.size() == 1) return maps.front().id;
  std::string names;
  for (const auto& m : maps) names += (names.empty() ? "" : ", ") + m.name;
  return MakeError(ErrorCode::kInvalidArgument, bundle.path().string(), " has ", maps.size(),
                   " maps (", names, ") and none is named '", scene_name, "': pick one with --map");
}

Result<std::vector<executor::GoalCandidate>> CachedWaypointCandidates(cache::Bundle& bundle,
                                                                      MapId map,
                                                                      const std::string& category) {
  cache::GoalStore goals(bundle);
  cache::DecisionLog decisions(bundle);
  auto where = [&]() {
    Result<cache::MapSummary> summary = bundle.GetMapSummary(map);
    return "map '" + (summary ? summary->name : std::to_string(map.value)) + "' of " +
           bundle.path().string();
  };
  RN_ASSIGN_OR_RETURN(std::optional<GoalId> goal,
                      goals.FindGoal(map, cache::GoalKind::kObject, category));
  if (!goal) {
    return MakeError(ErrorCode::kNotFound, "no cached decision for goal '", category, "' on ",
                     where(), " (no such goal: run `reasonnavi reason ", bundle.path().string(),
                     " --goal ", category, "` first)");
  }
  Result<cache::Waypoint> wp = decisions.WaypointLookup(map, *goal);
  if (!wp) {
    return WithContext(wp.error(), "no cached decision for goal '" + category + "' on " + where());
  }
  std::vector<executor::GoalCandidate> out{
      {.position = wp->position,
       .score = 1.0,
       .label = std::string("cached ") + std::string(cache::WaypointSourceName(wp->source))}};
  // Alternatives as stored by the reasoning module: nodes (with a position), then rooms
  // (without one, skipped).
  for (const cache::DecisionAlternative& a : wp->alternatives) {
    if (!a.position) continue;
    const std::string node = a.node.valid() ? " node " + std::to_string(a.node.value) : "";
    out.push_back({.position = *a.position, .score = 0.5, .label = "cached alternative" + node});
  }
  return out;
}

namespace {

// One scene's bundle, opened read-only, and its map as a site. `mutex` serialises the use of
// `bundle` (cache::Bundle is not thread-safe); `site` is immutable after opening.
struct SceneBundle {
  explicit SceneBundle(cache::Bundle b) : bundle(std::move(b)) {}
  std::mutex mutex;
  cache::Bundle bundle;
  MapId map;
  std::shared_ptr<const SceneSite> site;
};

// The scene's bundle: `options.bundle`, or <scene folder>/site.db. nullptr when there is none
// and `required` is false (builtin:prior then uses the scene's own site).
// Errors (required): kNotFound naming the scene and the path(s) tried; errors of Open/GetMap.
Result<std::shared_ptr<SceneBundle>> OpenSceneBundle(const std::string& explicit_bundle,
                                                     const sim::Scene& scene, bool required) {
  namespace fs = std::filesystem;
  const bool given = !explicit_bundle.empty();
  fs::path path;
  if (given) {
    path = explicit_bundle;
  } else if (!scene.file.empty()) {
    path = scene.file.parent_path() / "site.db";
  }
  if (path.empty()) {
    if (!required) return std::shared_ptr<SceneBundle>();
    return MakeError(ErrorCode::kNotFound, "--reasoner cached: scene '", scene.name,
                     "' was not read from a scene.json, so it has no <scene folder>/site.db; "
                     "pass --bundle FILE");
  }
  std::error_code ec;
  if (!given && !fs::exists(path, ec)) {
    if (!required) return std::shared_ptr<SceneBundle>();
    return MakeError(ErrorCode::kNotFound, "--reasoner cached: no bundle for scene '", scene.name,
                     "': tried ", path.string(),
                     " (pass --bundle FILE, or preprocess the scene's "
                     "plan into that file and run `reasonnavi reason` on it)");
  }
  Result<cache::Bundle> opened = cache::Bundle::Open(path, cache::OpenMode::kReadOnly);
  if (!opened) {
    return WithContext(opened.error(),
                       (given ? "--bundle for scene '" : "bundle of scene '") + scene.name + "'");
  }
  auto out = std::make_shared<SceneBundle>(std::move(*opened));
  // A shared --bundle is matched by map name only; the scene's own site.db may hold one map of
  // any name.
  Result<MapId> map = FindSceneMap(out->bundle, scene.name, "", /*allow_only_map=*/!given);
  if (!map) {
    if (!required) return std::shared_ptr<SceneBundle>();
    return MakeError(map.error().code, "--reasoner cached: no map for scene '", scene.name, "' in ",
                     path.string(), ": ", map.error().message);
  }
  out->map = *map;
  RN_ASSIGN_OR_RETURN(SiteMap site, out->bundle.GetMap(out->map));
  out->site = std::make_shared<const SceneSite>(SceneSite{std::move(site)});
  return out;
}

// What every episode thread of one factory shares: the options and the scenes' bundles,
// opened once per scene.
struct FactoryState {
  ReasonnaviAgentOptions options;
  std::mutex mutex;
  std::map<std::string, std::shared_ptr<SceneBundle>> bundles;  // nullptr: scene has none.

  bool uses_bundles() const {
    return options.reasoner.kind == ReasonerKind::kCached ||
           options.reasoner.kind == ReasonerKind::kBuiltinPrior;
  }

  Result<std::shared_ptr<SceneBundle>> ForScene(const sim::Scene& scene) {
    const std::string key = scene.name + "|" + scene.file.string();
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = bundles.find(key); it != bundles.end()) return it->second;
    RN_ASSIGN_OR_RETURN(
        std::shared_ptr<SceneBundle> b,
        OpenSceneBundle(options.bundle, scene, options.reasoner.kind == ReasonerKind::kCached));
    bundles.emplace(key, b);
    return b;
  }
};

Result<sim::AgentFactory> MakeFactory(std::shared_ptr<FactoryState> state) {
  RN_RETURN_IF_ERROR(executor::Validate(state->options.navigator));
  return sim::AgentFactory(
      [state](const sim::EpisodeContext& ctx) -> Result<std::unique_ptr<Agent>> {
        const ReasonnaviAgentOptions& opts = state->options;
        Result<std::vector<executor::GoalCandidate>> candidates =
            MakeError(ErrorCode::kInternal, "no candidates");
        if (opts.reasoner.kind == ReasonerKind::kCached) {
          RN_ASSIGN_OR_RETURN(std::shared_ptr<SceneBundle> b, state->ForScene(ctx.scene()));
          {
            std::lock_guard<std::mutex> lock(b->mutex);
            candidates = CachedWaypointCandidates(b->bundle, b->map, ctx.episode.goal.category);
          }
          // A goal without a usable decision fails this episode (agent_error), not the run.
          if (!candidates && candidates.error().code != ErrorCode::kNotFound) {
            return candidates.error();
          }
        } else {
          std::shared_ptr<const SceneSite> site;
          if (state->uses_bundles()) {
            RN_ASSIGN_OR_RETURN(std::shared_ptr<SceneBundle> b, state->ForScene(ctx.scene()));
            if (b) site = b->site;
          }
          if (!site) {
            RN_ASSIGN_OR_RETURN(site, SiteForScene(ctx.scene()));
          }
          candidates = ReasonCandidates(opts.reasoner, ctx, *site);
          if (!candidates) return candidates.error();
        }
        executor::NavigatorConfig cfg = opts.navigator;
        cfg.max_steps = ctx.world.config().agent.max_steps;
        cfg.verification.success_distance_m = ctx.success.success_distance_m;
        auto provider = [candidates](const GoalSpec&, const Observation&)
            -> Result<std::vector<executor::GoalCandidate>> { return candidates; };
        return std::unique_ptr<Agent>(
            new ReportingNavigatorAgent(ctx.static_map(), provider, cfg, "reasonnavi"));
      });
}

}  // namespace

Result<sim::AgentFactory> MakeReasonnaviFactory(const ReasonnaviAgentOptions& options) {
  auto state = std::make_shared<FactoryState>();
  state->options = options;
  return MakeFactory(std::move(state));
}

Result<sim::AgentFactory> MakeReasonnaviFactory(const ReasonnaviAgentOptions& options,
                                                const std::vector<sim::Scene>& scenes) {
  auto state = std::make_shared<FactoryState>();
  state->options = options;
  RN_RETURN_IF_ERROR(executor::Validate(options.navigator));
  if (state->uses_bundles()) {
    for (const sim::Scene& scene : scenes) RN_RETURN_IF_ERROR(state->ForScene(scene));
  }
  return MakeFactory(std::move(state));
}

std::optional<Point2> ReportingNavigatorAgent::chosen_waypoint() const {
  const executor::Navigator* nav = navigator();
  if (nav == nullptr || nav->candidates().empty()) return std::nullopt;
  const int i = std::clamp(last_result().debug.candidate_index, 0,
                           static_cast<int>(nav->candidates().size()) - 1);
  return nav->candidates()[static_cast<std::size_t>(i)].position;
}

std::string ReportingNavigatorAgent::outcome() const {
  const executor::StepResult& r = last_result();
  if (r.status == executor::NavStatus::kRunning) return {};
  const std::string head = r.reason == executor::FailureReason::kNone
                               ? std::string("reached")
                               : std::string(executor::ToString(r.reason));
  return head + ": " + r.message;
}

}  // namespace reasonnavi::cli
