// The `reasonnavi` eval agent: flags --reasoner, --bundle, --paper-mode and --segmenter, then
// the factory.
#include "reasonnavi_eval_agent.hpp"

#include <memory>
#include <string>

#include "detector_flags.hpp"
#include "reasonnavi/deploy/agent_factory.hpp"

namespace reasonnavi::cli {

EvalAgent ReasonNaviEvalAgent() {
  struct Flags {
    std::string reasoner = "oracle";
    std::string bundle;
    bool paper_mode = false;
    std::string segmenter = "gt";
  };
  auto flags = std::make_shared<Flags>();
  return {.name = "reasonnavi",
          .description =
              "the executor (OMPL + VFH* + verification) with --reasoner "
              "cached|builtin:prior|oracle|noisy:P",
          .add_flags =
              [flags](CLI::App& eval) {
                eval.add_option("--reasoner", flags->reasoner,
                                "reasonnavi agent: cached (the bundle's override or decision per "
                                "goal), builtin:prior (on the bundle's site if there is one, else "
                                "on the scene's preprocessed plan), oracle, noisy:P")
                    ->default_val("oracle");
                eval.add_option("--bundle", flags->bundle,
                                "reasonnavi agent, cached/builtin:prior: one bundle with a map "
                                "per scene (map name = scene name); default: each scene's "
                                "<scene folder>/site.db");
                eval.add_flag("--paper-mode", flags->paper_mode,
                              "reasonnavi agent: no next-candidate fall-back after a failed check");
                eval.add_option("--segmenter", flags->segmenter,
                                "reasonnavi agent: detection masks, gt (the simulator's; depth "
                                "fills missing ones) or depth (the depth-mode segmenter for all)")
                    ->default_val("gt");
              },
          .make = [flags](const EvalAgentContext& ctx) -> Result<sim::AgentFactory> {
            deploy::ReasonnaviAgentOptions options;
            RN_ASSIGN_OR_RETURN(options.reasoner, deploy::ParseReasonerSpec(flags->reasoner));
            options.navigator.paper_mode = flags->paper_mode;
            RN_ASSIGN_OR_RETURN(options.masks, executor::ParseMaskSource(flags->segmenter));
            options.bundle = flags->bundle;
            if (ctx.detector != nullptr) {
              RN_ASSIGN_OR_RETURN(options.perception, ResolvePerception(*ctx.detector));
              options.navigator.verification.box_mask_fallback = ctx.detector->box_masks;
            }
            return deploy::MakeReasonnaviFactory(options, ctx.scenes);
          },
          .describe = [flags](const EvalAgentContext& ctx) -> Result<sim::EvalRunLabel> {
            RN_ASSIGN_OR_RETURN(deploy::ReasonerSpec spec,
                                deploy::ParseReasonerSpec(flags->reasoner));
            return deploy::DescribeReasoner(spec, ctx.scenes, flags->bundle);
          }};
}

}  // namespace reasonnavi::cli
