// The `reasonnavi` agent of `reasonnavi eval` and `reasonnavi navigate`: the executor's
// Navigator driven by a reasoner that supplies ranked goal candidates per episode.
//
// Reasoners (the --reasoner flag):
//   oracle        a navigation node at a true target instance (upper bound; ground truth): per
//                 instance the node nearest the start among those within 0.75 x success distance
//                 of its footprint with a line of sight to it, instances ranked by geodesic
//                 distance from the start
//   noisy:P       the right room (the oracle node) with probability P, else a plausible wrong
//                 room (room type favoured by the object-to-room prior) and its best-vantage
//                 node; seeded by the episode seed (ground truth)
//   builtin:prior the network-free baseline of the reasoning module, on the bundle's site
//                 (rooms with names, nodes) when the scene has a bundle, else on the scene's
//                 rooms and sampled nodes
//   cached        the bundle's waypoint for the goal (a human override first, then the cached
//                 decision), then the decision's node alternatives; no reasoning at run time.
//                 Every task looks up the object goal of the episode's category.
//
// Bundles (cached, builtin:prior): `bundle` (one file with a map per scene, matched by map name
// = scene name) or, if empty, `<scene folder>/site.db` (its map named like the scene, or its
// only map). Each scene's bundle is opened read-only once and shared between episode threads
// (lookups are serialised by a mutex: cache::Bundle is not thread-safe). A goal without a
// cached decision fails that episode (EpisodeResult::agent_error), not the run.
//
// Nodes per scene without a bundle: Poisson-disk sampling (preprocess) on the static map, rooms
// from the scene's room annotations (or room segmentation when a scene has none). Built once
// per scene, shared between episode threads.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/sim/evaluation.hpp"

namespace reasonnavi::cli {

enum class ReasonerKind { kOracle, kNoisy, kBuiltinPrior, kCached };

struct ReasonerSpec {
  ReasonerKind kind = ReasonerKind::kOracle;
  double p = 1.0;  // noisy:P
  std::string text;
};

// "oracle", "noisy:0.6", "builtin:prior", "cached". Errors: kInvalidArgument naming the value.
Result<ReasonerSpec> ParseReasonerSpec(std::string_view spec);

// A scene as a site: static map, rooms (polygons, names, types, label raster) and nodes.
struct SceneSite {
  SiteMap site;
};

// Builds (and caches by scene name; thread-safe) the site of a scene.
Result<std::shared_ptr<const SceneSite>> SiteForScene(const sim::Scene& scene);

// Ranked candidates for one episode. Errors: kFailedPrecondition (no nodes, no targets).
Result<std::vector<executor::GoalCandidate>> ReasonCandidates(const ReasonerSpec& spec,
                                                              const sim::EpisodeContext& context,
                                                              const SceneSite& site);

// The bundle's map for a scene: `map_name` if given, else the map named like the scene, else
// (with `allow_only_map`) the bundle's only map. Errors: kNotFound / kInvalidArgument naming
// the bundle, the scene and the maps present.
Result<MapId> FindSceneMap(const cache::Bundle& bundle, const std::string& scene_name,
                           const std::string& map_name = "", bool allow_only_map = true);

// The cached waypoint of object goal `category` on `map` as executor candidates: the human
// override first, then the cached decision (cache::DecisionStore::WaypointLookup), then the
// decision's node alternatives in their stored order. The one lookup of navigate and eval.
// Errors: kNotFound (no such goal, or no usable waypoint; the message names the goal, the map
// and the bundle file), kDataLoss (unreadable alternatives), other store errors.
Result<std::vector<executor::GoalCandidate>> CachedWaypointCandidates(cache::Bundle& bundle,
                                                                      MapId map,
                                                                      const std::string& category);

struct ReasonnaviAgentOptions {
  ReasonerSpec reasoner;
  executor::NavigatorConfig navigator;
  // Bundle for cached / builtin:prior (see the file comment); empty = <scene folder>/site.db.
  std::string bundle;
};

// The agent factory for sim::RunEvaluation. Bundles are opened at the first episode of each
// scene. Errors: kInvalidArgument (bad navigator config). The factory fails (and so the run)
// when `cached` finds no bundle for a scene (the message names the scene and the paths tried).
Result<sim::AgentFactory> MakeReasonnaviFactory(const ReasonnaviAgentOptions& options);
// The same, opening the bundles of `scenes` first, so a missing bundle is reported before any
// episode runs. Errors: also kNotFound (cached: a scene without a bundle or map), errors of
// cache::Bundle::Open.
Result<sim::AgentFactory> MakeReasonnaviFactory(const ReasonnaviAgentOptions& options,
                                                const std::vector<sim::Scene>& scenes);

// An executor::NavigatorAgent that also reports its waypoint to the evaluation runner.
class ReportingNavigatorAgent : public executor::NavigatorAgent, public sim::WaypointReporter {
 public:
  using executor::NavigatorAgent::NavigatorAgent;
  std::optional<Point2> chosen_waypoint() const override;
  std::string outcome() const override;  // The executor's terminal status and message.
};

}  // namespace reasonnavi::cli
