// reasonnavi/deploy/candidate_providers.hpp
//
// The eval reasoners (the --reasoner flag) as candidate providers: each gives the executor its
// ranked goal candidates for one episode.
//   oracle        a navigation node at a true target instance (upper bound; ground truth): per
//                 instance the node nearest the start among those within 0.75 x success distance
//                 of its footprint with a line of sight to it, instances ranked by geodesic
//                 distance from the start; at most 3
//   noisy:P       the right room (the oracle's ranking) with probability P, else a plausible
//                 wrong room (room type favoured by the object-to-room prior) and its
//                 best-vantage node, then other rooms as fall-backs; seeded by the episode seed
//   builtin:prior the network-free baseline of the reasoning module, on the bundle's site when
//                 the scene has a bundle, else on the site preprocessed from the scene's plan
//                 (SceneSites::ForPlan: the plan's text labels, never scene.json's rooms)
//   cached        the bundle's waypoint for the goal (a human override first, then the cached
//                 decision), then the decision's node alternatives; no reasoning at run time.
//                 The goal is looked up by what it is: an object goal by its category, a text
//                 goal by its description, an image goal by its image's SHA-256
//
// Example:
//   SceneSites sites;
//   OracleProvider oracle([&](const sim::Scene& s) { return sites.ForScene(s); });
//   RN_ASSIGN_OR_RETURN(std::vector<executor::GoalCandidate> goals, oracle.Candidates(context));
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/deploy/scene_bundles.hpp"
#include "reasonnavi/deploy/scene_sites.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/sim/eval_output.hpp"
#include "reasonnavi/sim/evaluation.hpp"

namespace reasonnavi::deploy {

enum class ReasonerKind { kOracle, kNoisy, kBuiltinPrior, kCached };

struct ReasonerSpec {
  ReasonerKind kind = ReasonerKind::kOracle;
  double p = 1.0;  // noisy:P
  std::string text;
  bool category_fallback = false;  // cached: CachedLookupOptions::category_fallback.
};

// "oracle", "noisy:0.6", "builtin:prior", "cached". Errors: kInvalidArgument naming the value.
Result<ReasonerSpec> ParseReasonerSpec(std::string_view spec);

// Where a provider finds a scene's site, and its bundle (nullptr: the scene has none). Both
// are called from episode threads and must be thread-safe.
using SiteSource = std::function<Result<std::shared_ptr<const SceneSite>>(const sim::Scene&)>;
using BundleSource = std::function<Result<std::shared_ptr<SceneBundle>>(const sim::Scene&)>;

// Ranked goal candidates (best first) for one episode. Candidates() is thread-safe.
class CandidateProvider {
 public:
  virtual ~CandidateProvider() = default;
  virtual Result<std::vector<executor::GoalCandidate>> Candidates(
      const sim::EpisodeContext& context) const = 0;
};

// Errors: kFailedPrecondition (no targets, start off the map, no node reaches a target); those
// of the site source.
class OracleProvider : public CandidateProvider {
 public:
  explicit OracleProvider(SiteSource sites) : sites_(std::move(sites)) {}
  Result<std::vector<executor::GoalCandidate>> Candidates(
      const sim::EpisodeContext& context) const override;

 private:
  SiteSource sites_;
};

// `p` in [0, 1]; noisy:1 starts with the oracle's ranking. Errors: those of OracleProvider.
class NoisyProvider : public CandidateProvider {
 public:
  NoisyProvider(double p, SiteSource sites) : p_(p), sites_(std::move(sites)) {}
  Result<std::vector<executor::GoalCandidate>> Candidates(
      const sim::EpisodeContext& context) const override;

 private:
  double p_;
  SiteSource sites_;
};

// The prior's candidate, then up to two of its node alternatives. `bundles` may be empty (no
// bundles) or return nullptr; the site from `plans` is used then (MakeCandidateProvider gives
// SceneSites::ForPlan, what preprocessing the scene's plan yields).
// Errors: those of reasoning::PriorCandidate and of the sources.
class PriorProvider : public CandidateProvider {
 public:
  PriorProvider(BundleSource bundles, SiteSource plans)
      : bundles_(std::move(bundles)), plans_(std::move(plans)) {}
  Result<std::vector<executor::GoalCandidate>> Candidates(
      const sim::EpisodeContext& context) const override;

 private:
  BundleSource bundles_;
  SiteSource plans_;
};

struct CachedLookupOptions {
  // A text or image goal without a cached decision is served its category's object-goal
  // decision (candidates labelled "(category fallback)") instead of failing. Off by default: a
  // text goal names one instance, its category's decision may well be another.
  bool category_fallback = false;
};

// CachedWaypointCandidates on the scene's bundle for the episode's goal (GoalSpec: object,
// text or image). Errors: kNotFound (no bundle for the scene, no such goal, no usable
// waypoint); those of CachedWaypointCandidates and of the bundle source.
class CachedProvider : public CandidateProvider {
 public:
  explicit CachedProvider(BundleSource bundles, CachedLookupOptions options = {})
      : bundles_(std::move(bundles)), options_(options) {}
  Result<std::vector<executor::GoalCandidate>> Candidates(
      const sim::EpisodeContext& context) const override;

 private:
  BundleSource bundles_;
  CachedLookupOptions options_;
};

// The provider of `spec`. `bundles` serves cached and builtin:prior, `sites` (ground truth)
// oracle and noisy:P; builtin:prior without a bundle preprocesses each scene's plan once
// (a SceneSites::ForPlan cache of its own).
std::unique_ptr<CandidateProvider> MakeCandidateProvider(const ReasonerSpec& spec,
                                                         BundleSource bundles, SiteSource sites);

// How messages name a goal: "object goal 'bed'", "text goal 'the blue armchair'", "image
// goal 3f2a9c01b4de (category 'chair')" (the first 12 hex digits of the image's SHA-256).
std::string DescribeGoal(const GoalSpec& goal);

// The bundle's goals that `goal` is: the object goal of its category, the text goal of its
// description (exactly), or the image goals of its image's SHA-256 (any category hint, newest
// first). Empty when there is none. Errors: kInvalidArgument (an image goal without image);
// store errors.
Result<std::vector<GoalId>> FindCachedGoals(cache::Bundle& bundle, MapId map, const GoalSpec& goal);

// The cached waypoint of `goal` on `map` as executor candidates: the human override first,
// then the cached decision (cache::DecisionLog::WaypointLookup), then the decision's node
// alternatives in their stored order. The goal is found by FindCachedGoals; a text or image
// goal never gets its category's decision unless `options.category_fallback`. The one lookup
// of navigate, eval, replay and the Python binding. Not thread-safe on one bundle (lock
// SceneBundle::mutex).
// Errors: kInvalidArgument (empty category or text, image goal without image); kNotFound (no
// such goal, or no usable waypoint; the message names the goal, the map and the bundle file
// and the `reason` flags that would store it), other store errors.
Result<std::vector<executor::GoalCandidate>> CachedWaypointCandidates(
    cache::Bundle& bundle, MapId map, const GoalSpec& goal,
    const CachedLookupOptions& options = {});

// What the reasoner of `spec` sees on `scenes`, for results.md (sim::EvalRunLabel): ground
// truth (oracle, noisy:P), cached decisions (cached), or for builtin:prior "plan labels" /
// "no labels" by the text labels on the scenes' plans (PlanTextLabels), noting scenes served
// from a bundle (`bundle`, else <scene folder>/site.db) instead.
// Errors: those of PlanTextLabels and of opening the bundles.
Result<sim::EvalRunLabel> DescribeReasoner(const ReasonerSpec& spec,
                                           const std::vector<sim::Scene>& scenes,
                                           const std::string& bundle);

}  // namespace reasonnavi::deploy
