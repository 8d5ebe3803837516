// The `reasonnavi` agent of `reasonnavi eval` and `reasonnavi navigate`: the executor's
// Navigator driven by a reasoner that supplies ranked goal candidates per episode.
//
// Reasoners (the --reasoner flag):
//   oracle        a navigation node at a true target instance (upper bound; ground truth): per
//                 instance the node nearest the start among those within 0.75 x success distance
//                 of its footprint, instances ranked by geodesic distance from the start
//   noisy:P       the right room (the oracle node) with probability P, else a plausible wrong
//                 room (room type favoured by the object-to-room prior) and its best-vantage
//                 node; seeded by the episode seed (ground truth)
//   builtin:prior the network-free baseline of the reasoning module on the scene's rooms/nodes
//   cached        not available in eval (no bundle per scene); `navigate` reads the bundle
//
// Nodes per scene: Poisson-disk sampling (preprocess) on the static map, rooms from the scene's
// room annotations (or room segmentation when a scene has none). Built once per scene, shared
// between episode threads.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

struct ReasonnaviAgentOptions {
  ReasonerSpec reasoner;
  executor::NavigatorConfig navigator;
};

// The agent factory for sim::RunEvaluation. Errors: kInvalidArgument (bad navigator config,
// `cached` requested).
Result<sim::AgentFactory> MakeReasonnaviFactory(const ReasonnaviAgentOptions& options);

// An executor::NavigatorAgent that also reports its waypoint to the evaluation runner.
class ReportingNavigatorAgent : public executor::NavigatorAgent, public sim::WaypointReporter {
 public:
  using executor::NavigatorAgent::NavigatorAgent;
  std::optional<Point2> chosen_waypoint() const override;
};

}  // namespace reasonnavi::cli
