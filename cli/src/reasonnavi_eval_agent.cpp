// The `reasonnavi` eval agent: flags --reasoner, --bundle, --paper-mode, --segmenter and the
// model flags of --reasoner reason, then the factory.
#include "reasonnavi_eval_agent.hpp"

#include <cstdio>
#include <memory>
#include <string>

#include "detector_flags.hpp"
#include "executor_flags.hpp"
#include "reason_runner.hpp"
#include "reasonnavi/deploy/agent_factory.hpp"

namespace reasonnavi::cli {
namespace {

struct Flags {
  std::string reasoner = "oracle";
  std::string bundle;
  ExecutorFlags executor_flags;  // --paper-mode, --category-fallback, --segmenter.
  ModelFlags models;             // --reasoner reason.
};

void AddFlags(CLI::App& eval, Flags& flags) {
  eval.add_option(
          "--reasoner", flags.reasoner,
          "reasonnavi agent: cached (the bundle's override or decision per goal: an "
          "object goal's category, a text goal's text, an image goal's image), reason "
          "(first `reason --model ...` for the episodes' goals into the bundles, then "
          "cached), builtin:prior (on the bundle's site if there is one, else on the scene's "
          "preprocessed plan), oracle, noisy:P")
      ->default_val("oracle");
  eval.add_option("--bundle", flags.bundle,
                  "reasonnavi agent, cached/reason/builtin:prior: one bundle with a map per "
                  "scene (map name = scene name); default: each scene's <scene folder>/site.db");
  AddExecutorFlags(eval, flags.executor_flags, "reasonnavi agent: ");
  AddModelFlags(eval, flags.models, "reasonnavi agent, --reasoner reason: ");
}

// --reasoner reason: reasons about the episodes' goals (the same calls as `reasonnavi reason`),
// then the agent reads them as `cached`. Errors: kInvalidArgument (--model without --reasoner
// reason, or the reverse), those of ResolveModels and ReasonForEpisodes.
Result<deploy::ReasonerSpec> ReasonFirst(const Flags& flags, const EvalAgentContext& ctx) {
  const bool reason = flags.reasoner == "reason";
  if (reason != !flags.models.models.empty()) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        reason ? "--reasoner reason needs --model (e.g. --model builtin:prior)"
               : "--model is for --reasoner reason (got --reasoner " + flags.reasoner + ")");
  }
  if (!reason) return deploy::ParseReasonerSpec(flags.reasoner);
  RN_ASSIGN_OR_RETURN(ResolvedModels models, ResolveModels(flags.models, ctx.config.jobs));
  RN_ASSIGN_OR_RETURN(int failed,
                      ReasonForEpisodes(ctx.scenes, ctx.config, flags.bundle, models, ctx.quiet));
  if (failed > 0) {
    std::fprintf(stderr,
                 "reasonnavi: warning: %d goal(s) could not be decided; their episodes fail "
                 "with the reason in episodes.csv\n",
                 failed);
  }
  return deploy::ParseReasonerSpec("cached");
}

}  // namespace

EvalAgent ReasonNaviEvalAgent() {
  auto flags = std::make_shared<Flags>();
  return {.name = "reasonnavi",
          .description =
              "the executor (OMPL + VFH* + verification) with --reasoner "
              "cached|reason|builtin:prior|oracle|noisy:P",
          .add_flags = [flags](CLI::App& eval) { AddFlags(eval, *flags); },
          .make = [flags](const EvalAgentContext& ctx) -> Result<sim::AgentFactory> {
            deploy::ReasonnaviAgentOptions options;
            RN_ASSIGN_OR_RETURN(options.reasoner, ReasonFirst(*flags, ctx));
            options.reasoner.category_fallback = flags->executor_flags.category_fallback;
            options.navigator.paper_mode = flags->executor_flags.paper_mode;
            options.navigator.control = ctx.config.control;  // --control
            options.navigator.tracker.control_period_s = ctx.config.velocity.period_s;
            RN_ASSIGN_OR_RETURN(options.masks,
                                executor::ParseMaskSource(flags->executor_flags.segmenter));
            options.bundle = flags->bundle;
            if (ctx.detector != nullptr) {
              RN_ASSIGN_OR_RETURN(options.perception, ResolvePerception(*ctx.detector));
              options.navigator.verification.box_mask_fallback = ctx.detector->box_masks;
            }
            return deploy::MakeReasonnaviFactory(options, ctx.scenes);
          },
          .describe = [flags](const EvalAgentContext& ctx) -> Result<sim::EvalRunLabel> {
            if (flags->reasoner == "reason") {
              std::string models;
              for (const std::string& m : flags->models.models) {
                models += (models.empty() ? "" : ",") + m;
              }
              return sim::EvalRunLabel{
                  .reasoner = "reason:" + models,
                  .input = "the bundles' preprocessed plans (reasoned first with --model " +
                           models + ", then served as cached decisions)"};
            }
            RN_ASSIGN_OR_RETURN(deploy::ReasonerSpec spec,
                                deploy::ParseReasonerSpec(flags->reasoner));
            return deploy::DescribeReasoner(spec, ctx.scenes, flags->bundle);
          }};
}

}  // namespace reasonnavi::cli
