// reasonnavi/deploy/agent_factory.hpp
//
// The `reasonnavi` agent of `reasonnavi eval` and the bench: the executor's Navigator driven by
// the candidate provider of --reasoner (candidate_providers.hpp), in the sim's action space
// (navigator_config.hpp).
//
// Bundles (cached, builtin:prior): `bundle` (one file with a map per scene, matched by map name
// = scene name) or, if empty, `<scene folder>/site.db` (its map named like the scene, or its
// only map). A goal without a cached decision fails that episode (EpisodeResult::agent_error),
// not the run. Sites of scenes without a bundle come from `sites` (SceneSites).
//
// Example:
//   RN_ASSIGN_OR_RETURN(sim::AgentFactory factory,
//                       MakeReasonnaviFactory({.reasoner = *ParseReasonerSpec("oracle")}, scenes));
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reasonnavi/deploy/candidate_providers.hpp"
#include "reasonnavi/deploy/perception.hpp"
#include "reasonnavi/deploy/scene_sites.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/sim/evaluation.hpp"

namespace reasonnavi::deploy {

struct ReasonnaviAgentOptions {
  ReasonerSpec reasoner;
  // The executor's own settings; the action settings are replaced by the sim's per episode.
  executor::NavigatorConfig navigator;
  // Bundle for cached / builtin:prior (see the file comment); empty = <scene folder>/site.db.
  std::string bundle;
  // Scene sites, may be shared between factories (a bench runs several on the same scenes);
  // nullptr = a cache of the factory's own.
  std::shared_ptr<SceneSites> sites;
  // The executor's Detector (and Segmenter) per episode; empty: the simulator's seeded detector
  // (MakeSeededPerception). An error from it fails the run.
  PerceptionFactory perception;
  // Detection masks (--segmenter gt|depth): the depth-mode segmenter fills missing masks, or
  // with kDepth replaces the sim's ground-truth ones (executor/depth_segmenter.hpp).
  executor::MaskSource masks = executor::MaskSource::kGroundTruth;
  executor::DepthSegmenterConfig segmenter;
};

// The agent factory for sim::RunEvaluation. Bundles are opened at the first episode of each
// scene. Errors: kInvalidArgument (bad navigator or segmenter config). The factory fails (and so
// the run) when `cached` finds no bundle for a scene (the message names the scene and the paths
// tried).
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
  std::vector<Point2> candidates() const override;
};

}  // namespace reasonnavi::deploy
