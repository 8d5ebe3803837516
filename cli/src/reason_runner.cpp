// Goals to cached decisions: model flags, their resolution, ReasonBatch into a bundle.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "reason_runner.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <utility>

#include "reasonnavi/core/progress.hpp"
#include "reasonnavi/deploy/episode_goals.hpp"
#include "reasonnavi/deploy/scene_bundles.hpp"
#include "reasonnavi/reasoning/bundle_store.hpp"
#include "reasonnavi/reasoning/model.hpp"

namespace reasonnavi::cli {

void AddModelFlags(CLI::App& app, ModelFlags& flags, const std::string& prefix) {
  app.add_option("--model", flags.models,
                 prefix +
                     "provider/model (openai/..., gemini/..., anthropic/..., ollama/...), "
                     "builtin:prior, or a models-file name; several form an ensemble");
  app.add_option("--judge", flags.judge, prefix + "Discriminator model for disagreeing ensembles");
  app.add_option("--models", flags.models_file, prefix + "Models YAML file with per-model options");
  app.add_option("--strategy", flags.strategy, prefix + "two_stage, single_stage or direct")
      ->capture_default_str();
  app.add_option("--agree-radius", flags.defaults.agree_radius_m,
                 prefix + "Ensemble candidates this close agree [m]")
      ->capture_default_str();
  app.add_option("--corrective-turns", flags.defaults.corrective_turns,
                 prefix + "Follow-ups after an unusable answer")
      ->capture_default_str();
  app.add_flag("--refresh", flags.refresh,
               prefix + "Ignore cached decisions and calls; call again");
}

Result<ResolvedModels> ResolveModels(const ModelFlags& flags, int jobs) {
  using namespace reasoning;
  ModelCatalog catalog;
  if (!flags.models_file.empty()) {
    RN_ASSIGN_OR_RETURN(catalog, LoadModelsFile(flags.models_file));
  }
  ResolvedModels out;
  out.config.reason = flags.defaults;
  out.config.jobs = jobs;
  out.config.reason.refresh = flags.refresh;
  Result<Strategy> strategy = ParseStrategy(flags.strategy);
  if (!strategy) return WithContext(strategy.error(), "--strategy");
  out.config.reason.strategy = *strategy;
  auto resolve = [&](const std::string& spec, const char* flag) -> Result<ModelConfig> {
    Result<ModelConfig> m = ResolveModel(spec, catalog);
    if (!m) return WithContext(m.error(), flag);
    Result<std::string> key = ResolveApiKey(*m);
    if (!key) return WithContext(key.error(), flag);
    if (!key->empty()) out.secrets.push_back(*key);
    return m;
  };
  for (const std::string& spec : flags.models) {
    RN_ASSIGN_OR_RETURN(ModelConfig m, resolve(spec, "--model"));
    out.config.reason.reasoners.push_back(std::move(m));
  }
  if (!flags.judge.empty()) {
    RN_ASSIGN_OR_RETURN(out.config.reason.judge, resolve(flags.judge, "--judge"));
  }
  RN_RETURN_IF_ERROR(Validate(out.config));
  for (const auto& m : out.config.reason.reasoners) {
    out.description += (out.description.empty() ? "" : " + ") + m.name;
    out.any_mllm = out.any_mllm || !m.is_builtin();
  }
  if (out.config.reason.judge) out.description += " (judge " + out.config.reason.judge->name + ")";
  return out;
}

Result<reasoning::BatchReport> ReasonIntoBundle(const std::filesystem::path& path,
                                                const std::string& map,
                                                const std::vector<GoalSpec>& goals,
                                                const ResolvedModels& models, bool quiet) {
  using namespace reasoning;
  RN_ASSIGN_OR_RETURN(std::unique_ptr<BundleDecisionStore> store,
                      BundleDecisionStore::Open(path, map));
  for (const std::string& s : models.secrets) store->AddKnownSecret(s);
  std::unique_ptr<HttpTransport> http = MakeCurlTransport();
  MllmClient client(*http, SystemClock());
  Progress progress("reasoning", goals.size(), !quiet);
  RN_ASSIGN_OR_RETURN(BatchReport report, ReasonBatch(goals, store->site(), store->map_hash(),
                                                      models.config, client, *store, &progress));
  std::fprintf(stdout,
               "reasoned %d goal(s) on map '%s' with %s%s: %d new, %d cached, %d failed; "
               "%lld call(s) (%lld from cache, %lld HTTP request(s)), tokens in %lld / out %lld\n",
               report.goals, store->site().name.c_str(), models.description.c_str(),
               models.any_mllm ? "" : " (built-in baseline, no MLLM)", report.decided,
               report.cached, report.failed, static_cast<long long>(report.calls),
               static_cast<long long>(report.cached_calls),
               static_cast<long long>(client.requests_sent()),
               static_cast<long long>(report.tokens_in), static_cast<long long>(report.tokens_out));
  if (models.config.reason.reasoners.size() > 1) {
    std::fprintf(stdout, "ensemble: %d agreed (discriminator skipped), %d judged\n", report.agreed,
                 report.discriminator_used);
  }
  for (const std::string& f : report.failures) {
    std::fprintf(stderr, "reasonnavi: failed: %s\n", f.c_str());
  }
  return report;
}

Result<int> ReasonForEpisodes(const std::vector<sim::Scene>& scenes, const sim::EvalConfig& config,
                              const std::string& bundle, const ResolvedModels& models, bool quiet) {
  RN_ASSIGN_OR_RETURN(std::vector<deploy::SceneGoals> per_scene,
                      deploy::EvaluationGoals(scenes, config));
  int failed = 0;
  for (const deploy::SceneGoals& g : per_scene) {
    const sim::Scene& scene = scenes[static_cast<std::size_t>(g.scene)];
    Result<deploy::SceneBundleLocation> where =
        deploy::LocateSceneBundle({.bundle = bundle, .required = true}, scene);
    if (!where) return WithContext(where.error(), "reasoning for scene '" + scene.name + "'");
    RN_ASSIGN_OR_RETURN(reasoning::BatchReport report,
                        ReasonIntoBundle(where->path, where->map, g.goals, models, quiet));
    failed += report.failed;
  }
  return failed;
}

}  // namespace reasonnavi::cli
