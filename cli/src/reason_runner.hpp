// The one path from goals to cached decisions, shared by `reasonnavi reason` and
// `reasonnavi eval --reasoner reason`: the model flags, their resolution (models file, api
// keys), then reasoning::ReasonBatch into a bundle's map through reasoning::BundleDecisionStore,
// with the summary line `reason` prints.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/reasoning/batch.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace reasonnavi::cli {

struct ModelFlags {
  std::vector<std::string> models;
  std::string judge;
  std::string models_file;
  std::string strategy = "two_stage";
  bool refresh = false;
  reasoning::ReasonConfig defaults;
};

// --model, --judge, --models, --strategy, --agree-radius, --corrective-turns and --refresh,
// with `prefix` before each help text (e.g. "--reasoner reason: ").
void AddModelFlags(CLI::App& app, ModelFlags& flags, const std::string& prefix);

// The flags resolved: the batch configuration and the api keys in use (never stored).
struct ResolvedModels {
  reasoning::BatchConfig config;
  std::vector<std::string> secrets;
  std::string description;  // "builtin:prior", "a + b (judge c)".
  bool any_mllm = false;
};

// Errors: kInvalidArgument naming the flag (--model, --judge, --strategy, --jobs), those of
// reasoning::LoadModelsFile, ResolveModel and ResolveApiKey.
Result<ResolvedModels> ResolveModels(const ModelFlags& flags, int jobs);

// Reasons about `goals` on map `map` (empty: the only map) of the bundle at `path`, prints
// `reason`'s summary line and each failure. Errors: those of BundleDecisionStore::Open and
// ReasonBatch; a goal that cannot be decided is a failure in the report, not an error.
Result<reasoning::BatchReport> ReasonIntoBundle(const std::filesystem::path& path,
                                                const std::string& map,
                                                const std::vector<GoalSpec>& goals,
                                                const ResolvedModels& models, bool quiet);

// Reasons about the distinct goals of the episodes that `eval` runs for `config` on `scenes`
// (deploy::EvaluationGoals), each scene's into its bundle (`bundle`: one file with a map per
// scene, empty: <scene folder>/site.db). Returns the number of failed goals. Errors: those of
// EvaluationGoals, deploy::LocateSceneBundle (naming the scene) and ReasonIntoBundle.
Result<int> ReasonForEpisodes(const std::vector<sim::Scene>& scenes, const sim::EvalConfig& config,
                              const std::string& bundle, const ResolvedModels& models, bool quiet);

}  // namespace reasonnavi::cli
