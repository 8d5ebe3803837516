// The eval reasoners as candidate providers: oracle (ground truth), noisy:P, builtin:prior,
// cached (the bundle's waypoint).
#include "reasonnavi/deploy/candidate_providers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <random>
#include <utility>

#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/cache/goal_store.hpp"
#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/core/text.hpp"
#include "reasonnavi/reasoning/prior.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::deploy {
namespace {

using CandidateList = std::vector<executor::GoalCandidate>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxCandidates = 3;  // Oracle, noisy and prior rankings are this long.
constexpr double kVantageRadiusM = 5.0;    // Visible free area around a node [m].
constexpr double kWrongRoomFloor = 0.05;   // Prior weight of a room type the prior omits.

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
    const double a = reasoning::VisibleFreeArea(site.plan.grid, n.position, kVantageRadiusM);
    const auto r = static_cast<std::size_t>(n.room.value);
    if (a > area[r]) {
      area[r] = a;
      best[r] = static_cast<int>(i);
    }
  }
  return best;
}

// For one target instance: the node the start reaches soonest among those within `reach_m` of
// its footprint that see it, else the node nearest the footprint.
struct NodeChoice {
  double geodesic = kInf;   // Start to node [m].
  double footprint = kInf;  // Node to the target footprint [m].
  int node = -1;
};

NodeChoice ChooseNode(const sim::EpisodeContext& ctx, const SiteMap& site,
                      const sim::DistanceField& from_start, int target, double reach_m) {
  NodeChoice near, nearest;
  for (std::size_t i = 0; i < site.nodes.size(); ++i) {
    const Point2 p = site.nodes[i].position;
    const double g = ctx.world.FieldAt(from_start, p);
    if (!std::isfinite(g)) continue;
    const double d = ctx.world.DistanceToObject(p, target);
    if (g < near.geodesic && ctx.world.SeesObject(p, target, reach_m))
      near = {g, d, static_cast<int>(i)};
    if (d < nearest.footprint) nearest = {g, d, static_cast<int>(i)};
  }
  return near.node >= 0 ? near : nearest;
}

// The oracle's ranking. Per target instance, ChooseNode with success reach (the success radius
// reaches through walls, the detector does not, hence the line of sight); instances ranked by
// geodesic from the start plus distance to the footprint. The upper bound of a reasoner that
// knows where the object is: the instance an optimal agent would go to, its near-side node.
Result<CandidateList> OracleCandidates(const sim::EpisodeContext& ctx, const SiteMap& site) {
  const std::vector<int>& targets = ctx.episode.targets;
  if (targets.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "episode ", ctx.episode.id, " has no targets");
  }
  const double reach_m = 0.75 * ctx.success.success_distance_m;
  std::optional<Cell> start_cell = ctx.world.frame().WorldToCell(ctx.episode.start.position());
  if (!start_cell) {
    return MakeError(ErrorCode::kFailedPrecondition, "episode ", ctx.episode.id,
                     " starts off the map");
  }
  const sim::DistanceField from_start = ctx.world.GeodesicField({*start_cell});
  std::vector<std::pair<double, executor::GoalCandidate>> ranked;
  for (int t : targets) {
    const NodeChoice c = ChooseNode(ctx, site, from_start, t, reach_m);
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
  CandidateList oracle;
  for (const auto& [cost, candidate] : ranked) {
    if (oracle.size() >= kMaxCandidates) break;
    oracle.push_back(candidate);
  }
  return oracle;
}

// A wrong room of `rooms` drawn by the object-to-room prior of its type (small floor).
int PickWrongRoom(const sim::EpisodeContext& ctx, const SiteMap& site,
                  const std::vector<int>& rooms, std::mt19937_64& rng) {
  const auto prior = reasoning::ObjectRoomPrior(ctx.episode.goal.category);
  std::vector<double> w;
  for (int r : rooms) {
    const Room& room = site.rooms[static_cast<std::size_t>(r)];
    const std::string type =
        ToLower(room.type.empty() ? reasoning::RoomTypeOf(room.name) : room.type);
    double weight = kWrongRoomFloor;
    for (const auto& [t, pw] : prior) {
      if (ToLower(t) == type) weight += pw;
    }
    w.push_back(weight);
  }
  std::discrete_distribution<int> pick(w.begin(), w.end());
  return rooms[static_cast<std::size_t>(pick(rng))];
}

Point2 VantagePosition(const SiteMap& site, const std::vector<int>& vantage, int room) {
  return site.nodes[static_cast<std::size_t>(vantage[static_cast<std::size_t>(room)])].position;
}

// noisy:P on top of the oracle's ranking: the right room with probability p, else a wrong room;
// then other rooms (the right one among them, as the oracle node) in a seeded order.
CandidateList NoisyCandidates(const sim::EpisodeContext& ctx, const SiteMap& site, double p,
                              const CandidateList& oracle) {
  std::mt19937_64 rng(sim::MixSeed(ctx.episode.seed, 0x6e6f697379ULL));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const int right_room = RoomAt(site, oracle.front().position);
  const std::vector<int> vantage = VantageNodes(site);
  std::vector<int> rooms;  // Other rooms that have a vantage node.
  for (std::size_t r = 0; r < site.rooms.size(); ++r) {
    if (static_cast<int>(r) != right_room && vantage[r] >= 0) rooms.push_back(static_cast<int>(r));
  }
  CandidateList out;
  const bool right = uni(rng) < p || rooms.empty();
  if (right) {
    out = oracle;  // noisy:1 is the oracle.
    for (executor::GoalCandidate& c : out) c.label = "noisy: right room";
  } else {
    const int room = PickWrongRoom(ctx, site, rooms, rng);
    out.push_back({.position = VantagePosition(site, vantage, room),
                   .score = 1.0,
                   .label = "noisy: wrong room " + std::to_string(room + 1)});
    rooms.erase(std::find(rooms.begin(), rooms.end(), room));
  }
  if (!right && right_room >= 0 && vantage[static_cast<std::size_t>(right_room)] >= 0) {
    rooms.push_back(-1);  // Placeholder for the right room: the oracle node.
  }
  std::shuffle(rooms.begin(), rooms.end(), rng);
  for (int r : rooms) {
    if (out.size() >= kMaxCandidates) break;
    if (r < 0) {
      out.push_back(oracle.front());
      out.back().label = "noisy: fallback (right room)";
    } else {
      out.push_back({.position = VantagePosition(site, vantage, r),
                     .score = 0.5,
                     .label = "noisy: fallback room " + std::to_string(r + 1)});
    }
  }
  return out;
}

Result<CandidateList> PriorCandidates(const sim::EpisodeContext& ctx, const SiteMap& site) {
  RN_ASSIGN_OR_RETURN(reasoning::Candidate c, reasoning::PriorCandidate(ctx.episode.goal, site));
  CandidateList out{{.position = c.position, .score = 1.0, .label = "builtin:prior"}};
  for (NodeId n : c.node_alternatives) {
    if (out.size() >= kMaxCandidates) break;
    if (n.valid() && n.value < static_cast<std::int64_t>(site.nodes.size())) {
      out.push_back({.position = site.nodes[static_cast<std::size_t>(n.value)].position,
                     .score = 0.5,
                     .label = "builtin:prior alternative"});
    }
  }
  return out;
}

// The decision's node alternatives as candidates, in their stored order; room alternatives
// (without a position) are skipped.
CandidateList AlternativeCandidates(const std::vector<cache::DecisionAlternative>& alternatives) {
  CandidateList out;
  for (const cache::DecisionAlternative& a : alternatives) {
    if (!a.position) continue;
    const std::string node = a.node.valid() ? " node " + std::to_string(a.node.value) : "";
    out.push_back({.position = *a.position, .score = 0.5, .label = "cached alternative" + node});
  }
  return out;
}

// The waypoint and then its node alternatives as candidates.
CandidateList WaypointCandidates(const cache::Waypoint& wp) {
  CandidateList out{
      {.position = wp.position,
       .score = 1.0,
       .label = std::string("cached ") + std::string(cache::WaypointSourceName(wp.source))}};
  const CandidateList alternatives = AlternativeCandidates(wp.alternatives);
  out.insert(out.end(), alternatives.begin(), alternatives.end());
  return out;
}

// The `reasonnavi reason` flags that would store a decision for `goal`.
std::string ReasonFlagsFor(const GoalSpec& goal) {
  switch (goal.kind) {
    case GoalKind::kObject:
      return "--goal " + goal.category;
    case GoalKind::kText:
      return "--text " + JsonQuote(goal.text);
    case GoalKind::kImage:
      return "--goal-image FILE";
  }
  return "";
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

Result<CandidateList> OracleProvider::Candidates(const sim::EpisodeContext& context) const {
  RN_ASSIGN_OR_RETURN(std::shared_ptr<const SceneSite> site, sites_(context.scene()));
  return OracleCandidates(context, site->site);
}

Result<CandidateList> NoisyProvider::Candidates(const sim::EpisodeContext& context) const {
  RN_ASSIGN_OR_RETURN(std::shared_ptr<const SceneSite> site, sites_(context.scene()));
  RN_ASSIGN_OR_RETURN(CandidateList oracle, OracleCandidates(context, site->site));
  return NoisyCandidates(context, site->site, p_, oracle);
}

Result<CandidateList> PriorProvider::Candidates(const sim::EpisodeContext& context) const {
  std::shared_ptr<const SceneSite> site;
  if (bundles_) {
    RN_ASSIGN_OR_RETURN(std::shared_ptr<SceneBundle> b, bundles_(context.scene()));
    if (b) site = b->site;
  }
  if (!site) {
    RN_ASSIGN_OR_RETURN(site, plans_(context.scene()));
  }
  return PriorCandidates(context, site->site);
}

Result<CandidateList> CachedProvider::Candidates(const sim::EpisodeContext& context) const {
  RN_ASSIGN_OR_RETURN(std::shared_ptr<SceneBundle> b, bundles_(context.scene()));
  if (!b) {
    return MakeError(ErrorCode::kNotFound, "--reasoner cached: no bundle for scene '",
                     context.scene().name, "'");
  }
  std::lock_guard<std::mutex> lock(b->mutex);
  return CachedWaypointCandidates(b->bundle, b->map, context.episode.goal, options_);
}

std::unique_ptr<CandidateProvider> MakeCandidateProvider(const ReasonerSpec& spec,
                                                         BundleSource bundles, SiteSource sites) {
  switch (spec.kind) {
    case ReasonerKind::kOracle:
      return std::make_unique<OracleProvider>(std::move(sites));
    case ReasonerKind::kNoisy:
      return std::make_unique<NoisyProvider>(spec.p, std::move(sites));
    case ReasonerKind::kBuiltinPrior: {
      auto plans = std::make_shared<SceneSites>();
      return std::make_unique<PriorProvider>(
          std::move(bundles), [plans](const sim::Scene& scene) { return plans->ForPlan(scene); });
    }
    case ReasonerKind::kCached:
      return std::make_unique<CachedProvider>(
          std::move(bundles), CachedLookupOptions{.category_fallback = spec.category_fallback});
  }
  return nullptr;
}

std::string DescribeGoal(const GoalSpec& goal) {
  switch (goal.kind) {
    case GoalKind::kObject:
      return "object goal '" + goal.category + "'";
    case GoalKind::kText:
      return "text goal '" + goal.text + "'";
    case GoalKind::kImage:
      return "image goal " + Sha256Hex(goal.image_png).substr(0, 12) +
             (goal.category.empty() ? "" : " (category '" + goal.category + "')");
  }
  return "goal";
}

Result<std::vector<GoalId>> FindCachedGoals(cache::Bundle& bundle, MapId map,
                                            const GoalSpec& goal) {
  const cache::GoalStore goals(bundle);
  if (goal.kind == GoalKind::kImage) {
    if (goal.image_png.empty()) {
      return MakeError(ErrorCode::kInvalidArgument, "image goal without an image");
    }
    return goals.FindImageGoals(map, Sha256Hex(goal.image_png));
  }
  RN_ASSIGN_OR_RETURN(
      std::optional<GoalId> one,
      goals.FindGoal(map, goal.kind, goal.kind == GoalKind::kText ? goal.text : goal.category));
  if (!one) return std::vector<GoalId>{};
  return std::vector<GoalId>{*one};
}

Result<sim::EvalRunLabel> DescribeReasoner(const ReasonerSpec& spec,
                                           const std::vector<sim::Scene>& scenes,
                                           const std::string& bundle) {
  sim::EvalRunLabel out{.reasoner = spec.text, .input = ""};
  switch (spec.kind) {
    case ReasonerKind::kOracle:
      out.input = "ground truth: scene.json's target instances";
      return out;
    case ReasonerKind::kNoisy:
      out.input = "ground truth: scene.json's target instances and rooms";
      return out;
    case ReasonerKind::kCached:
      out.input = "cached decisions: the bundles' (what `reasonnavi reason` saw)";
      return out;
    case ReasonerKind::kBuiltinPrior:
      break;
  }
  SceneBundles bundles({.bundle = bundle, .required = false});
  int from_bundle = 0, labelled = 0, labels = 0;
  for (const sim::Scene& scene : scenes) {
    RN_ASSIGN_OR_RETURN(std::shared_ptr<SceneBundle> b, bundles.ForScene(scene));
    if (b) {
      ++from_bundle;
      continue;
    }
    RN_ASSIGN_OR_RETURN(int n, PlanTextLabels(scene));
    labels += n;
    labelled += n > 0 ? 1 : 0;
  }
  const int plans = static_cast<int>(scenes.size()) - from_bundle;
  if (plans == 0) {
    out.input = "bundle sites: every scene's bundle (the user's preprocessed plan)";
    return out;
  }
  out.input = labelled > 0
                  ? "plan labels: text on " + std::to_string(labelled) + " of " +
                        std::to_string(plans) + " preprocessed plans (" + std::to_string(labels) +
                        " labels)"
                  : "no labels: no text on any of " + std::to_string(plans) + " preprocessed plans";
  if (from_bundle > 0) {
    out.input += "; " + std::to_string(from_bundle) + " scenes from their bundle's site";
  }
  return out;
}

Result<CandidateList> CachedWaypointCandidates(cache::Bundle& bundle, MapId map,
                                               const GoalSpec& goal,
                                               const CachedLookupOptions& options) {
  cache::DecisionLog decisions(bundle);
  auto where = [&]() {
    Result<cache::MapSummary> summary = bundle.GetMapSummary(map);
    return "map '" + (summary ? summary->name : std::to_string(map.value)) + "' of " +
           bundle.path().string();
  };
  const std::string name = DescribeGoal(goal);
  if ((goal.kind == GoalKind::kText && goal.text.empty()) ||
      (goal.kind == GoalKind::kObject && goal.category.empty())) {
    return MakeError(ErrorCode::kInvalidArgument, "empty ", name);
  }
  RN_ASSIGN_OR_RETURN(std::vector<GoalId> ids, FindCachedGoals(bundle, map, goal));
  std::optional<Error> failure;
  for (GoalId id : ids) {
    Result<cache::Waypoint> wp = decisions.WaypointLookup(map, id);
    if (wp) return WaypointCandidates(*wp);
    if (wp.error().code != ErrorCode::kNotFound) return wp.error();
    if (!failure) failure = wp.error();
  }
  if (goal.kind != GoalKind::kObject && options.category_fallback && !goal.category.empty()) {
    Result<CandidateList> by_category = CachedWaypointCandidates(
        bundle, map, GoalSpec{.kind = GoalKind::kObject, .category = goal.category}, {});
    if (by_category) {
      for (executor::GoalCandidate& c : *by_category) c.label += " (category fallback)";
    }
    return by_category;
  }
  if (failure) {
    return WithContext(*failure, "no cached decision for " + name + " on " + where());
  }
  return MakeError(ErrorCode::kNotFound, "no cached decision for ", name, " on ", where(),
                   " (no such goal: run `reasonnavi reason ", bundle.path().string(), " ",
                   ReasonFlagsFor(goal), "` first)");
}

}  // namespace reasonnavi::deploy
