// The reasonnavi agent factory: per episode, the provider's candidates and a Navigator in the
// sim's action space.
#include "reasonnavi/deploy/agent_factory.hpp"

#include <algorithm>
#include <memory>
#include <utility>

#include "reasonnavi/deploy/navigator_config.hpp"
#include "reasonnavi/deploy/scene_bundles.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::deploy {
namespace {

// What every episode thread of one factory shares: the options, the scenes' sites and
// bundles, and the provider built on them.
struct FactoryState {
  explicit FactoryState(const ReasonnaviAgentOptions& o)
      : options(o),
        sites(o.sites ? o.sites : std::make_shared<SceneSites>()),
        bundles(std::make_shared<SceneBundles>(SceneBundlesConfig{
            .bundle = o.bundle, .required = o.reasoner.kind == ReasonerKind::kCached})) {
    provider = MakeCandidateProvider(
        options.reasoner, [b = bundles](const sim::Scene& scene) { return b->ForScene(scene); },
        [s = sites](const sim::Scene& scene) { return s->ForScene(scene); });
    perceive =
        WithMasks(o.perception ? o.perception : MakeSeededPerception(), o.masks, o.segmenter);
  }

  bool uses_bundles() const {
    return options.reasoner.kind == ReasonerKind::kCached ||
           options.reasoner.kind == ReasonerKind::kBuiltinPrior;
  }

  ReasonnaviAgentOptions options;
  std::shared_ptr<SceneSites> sites;
  std::shared_ptr<SceneBundles> bundles;
  std::unique_ptr<CandidateProvider> provider;
  PerceptionFactory perceive;
};

// Whether a provider error fails only this episode (its agent's Reset reports it, so it becomes
// EpisodeResult::agent_error) rather than the run: a cached goal without a usable decision.
bool FailsOnlyTheEpisode(const FactoryState& state, const Error& error) {
  return state.options.reasoner.kind == ReasonerKind::kCached && error.code == ErrorCode::kNotFound;
}

// The rooms of the site the episode's reasoner works on, for an instance goal's candidate room
// (image and text goals) and a text goal's room and neighbour checks: ground truth for oracle
// and noisy:P (they read it anyway), the bundle's site for cached and builtin:prior, else
// (builtin:prior) the scene's preprocessed plan. Object goals need none.
Result<std::vector<Room>> SiteRooms(const FactoryState& state, const sim::EpisodeContext& ctx) {
  if (ctx.episode.goal.kind == GoalKind::kObject) return std::vector<Room>{};
  if (!state.uses_bundles()) {
    RN_ASSIGN_OR_RETURN(std::shared_ptr<const SceneSite> site, state.sites->ForScene(ctx.scene()));
    return site->site.rooms;
  }
  RN_ASSIGN_OR_RETURN(std::shared_ptr<SceneBundle> bundle, state.bundles->ForScene(ctx.scene()));
  if (bundle && bundle->site) return bundle->site->site.rooms;
  if (state.options.reasoner.kind != ReasonerKind::kBuiltinPrior) return std::vector<Room>{};
  RN_ASSIGN_OR_RETURN(std::shared_ptr<const SceneSite> plan, state.sites->ForPlan(ctx.scene()));
  return plan->site.rooms;
}

Result<sim::AgentFactory> MakeFactory(const std::shared_ptr<FactoryState>& state) {
  RN_RETURN_IF_ERROR(executor::Validate(state->options.navigator));
  RN_RETURN_IF_ERROR(executor::Validate(state->options.segmenter));
  return sim::AgentFactory(
      [state](const sim::EpisodeContext& ctx) -> Result<std::unique_ptr<Agent>> {
        // A scene without its bundle fails the run, before any per-episode lookup.
        if (state->options.reasoner.kind == ReasonerKind::kCached) {
          RN_RETURN_IF_ERROR(state->bundles->ForScene(ctx.scene()));
        }
        Result<std::vector<executor::GoalCandidate>> candidates = state->provider->Candidates(ctx);
        if (!candidates && !FailsOnlyTheEpisode(*state, candidates.error())) {
          return candidates.error();
        }
        const executor::NavigatorConfig cfg =
            WithSimActions(state->options.navigator, ctx.world.config().agent, ctx.success);
        auto provider = [candidates](const GoalSpec&, const Observation&)
            -> Result<std::vector<executor::GoalCandidate>> { return candidates; };
        RN_ASSIGN_OR_RETURN(executor::Perception perception, state->perceive(ctx));
        RN_ASSIGN_OR_RETURN(perception.rooms, SiteRooms(*state, ctx));
        return std::unique_ptr<Agent>(new ReportingNavigatorAgent(
            ctx.static_map(), provider, cfg, "reasonnavi", std::move(perception)));
      });
}

}  // namespace

Result<sim::AgentFactory> MakeReasonnaviFactory(const ReasonnaviAgentOptions& options) {
  return MakeFactory(std::make_shared<FactoryState>(options));
}

Result<sim::AgentFactory> MakeReasonnaviFactory(const ReasonnaviAgentOptions& options,
                                                const std::vector<sim::Scene>& scenes) {
  auto state = std::make_shared<FactoryState>(options);
  RN_RETURN_IF_ERROR(executor::Validate(options.navigator));
  if (state->uses_bundles()) {
    for (const sim::Scene& scene : scenes) RN_RETURN_IF_ERROR(state->bundles->ForScene(scene));
  }
  return MakeFactory(state);
}

std::optional<Point2> ReportingNavigatorAgent::chosen_waypoint() const {
  const executor::Navigator* nav = navigator();
  // The reasoner's waypoint headed for last, not a candidate the navigator added itself.
  if (nav == nullptr || nav->reasoned_candidates() == 0) return std::nullopt;
  const int i = std::clamp(last_result().debug.candidate_index, 0, nav->reasoned_candidates() - 1);
  return nav->candidates()[static_cast<std::size_t>(i)].position;
}

std::vector<Point2> ReportingNavigatorAgent::candidates() const {
  std::vector<Point2> out;
  if (const executor::Navigator* nav = navigator(); nav != nullptr) {
    for (const executor::GoalCandidate& c : nav->candidates()) out.push_back(c.position);
  }
  return out;
}

std::string ReportingNavigatorAgent::outcome() const {
  const executor::StepResult& r = last_result();
  if (r.status == executor::NavStatus::kRunning) return {};
  const std::string head = r.reason == executor::FailureReason::kNone
                               ? std::string("reached")
                               : std::string(executor::ToString(r.reason));
  return head + ": " + r.message;
}

}  // namespace reasonnavi::deploy
