// `reasonnavi reason site.db --goal bed --model openai/gpt-4o [...]`: global reasoning for goals
// on a map of a site bundle. One or more --model (an ensemble; --judge names the discriminator),
// --jobs concurrent goals, decisions cached in the bundle (--refresh forces new calls).
// Keys come from the SDKs' environment variables or a models file's api_key_file (mode 0600).
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "reasonnavi/core/progress.hpp"
#include "reasonnavi/reasoning/batch.hpp"
#include "reasonnavi/reasoning/bundle_store.hpp"
#include "reasonnavi/reasoning/model.hpp"

namespace reasonnavi::cli {
namespace {

struct ReasonOptions {
  std::string bundle;
  std::string map;
  std::vector<std::string> goals;
  std::string goals_file;
  std::vector<std::string> texts;
  std::vector<std::string> goal_images;
  std::string goal_image_category;
  std::vector<std::string> models;
  std::string judge;
  std::string models_file;
  std::string strategy = "two_stage";
  int jobs = 1;
  bool refresh = false;
  bool quiet = false;
  reasoning::ReasonConfig defaults;
};

int Run(const ReasonOptions& o) {
  using namespace reasoning;
  ModelCatalog catalog;
  if (!o.models_file.empty()) {
    auto loaded = LoadModelsFile(o.models_file);
    if (!loaded) return ReportError(loaded.error());
    catalog = std::move(*loaded);
  }
  BatchConfig config;
  config.reason = o.defaults;
  config.jobs = o.jobs;
  config.reason.refresh = o.refresh;
  auto strategy = ParseStrategy(o.strategy);
  if (!strategy) return ReportError(WithContext(strategy.error(), "--strategy"));
  config.reason.strategy = *strategy;
  std::vector<std::string> secrets;
  auto resolve = [&](const std::string& spec) -> Result<ModelConfig> {
    RN_ASSIGN_OR_RETURN(ModelConfig m, ResolveModel(spec, catalog));
    RN_ASSIGN_OR_RETURN(std::string key, ResolveApiKey(m));
    if (!key.empty()) secrets.push_back(key);
    return m;
  };
  for (const std::string& spec : o.models) {
    auto m = resolve(spec);
    if (!m) return ReportError(WithContext(m.error(), "--model"));
    config.reason.reasoners.push_back(*m);
  }
  if (!o.judge.empty()) {
    auto m = resolve(o.judge);
    if (!m) return ReportError(WithContext(m.error(), "--judge"));
    config.reason.judge = *m;
  }
  if (Status valid = Validate(config); !valid) return ReportError(valid.error());

  std::vector<GoalSpec> goals;
  for (const std::string& g : o.goals)
    goals.push_back(GoalSpec{.kind = GoalKind::kObject, .category = g});
  for (const std::string& t : o.texts)
    goals.push_back(GoalSpec{.kind = GoalKind::kText, .text = t});
  for (const std::string& path : o.goal_images) {
    auto png = LoadGoalImage(path);
    if (!png) return ReportError(WithContext(png.error(), "--goal-image"));
    GoalSpec g{.kind = GoalKind::kImage, .category = o.goal_image_category};
    g.image_png = std::move(*png);
    goals.push_back(std::move(g));
  }
  if (!o.goals_file.empty()) {
    auto loaded = LoadGoalsFile(o.goals_file);
    if (!loaded) return ReportError(loaded.error());
    goals.insert(goals.end(), loaded->begin(), loaded->end());
  }
  if (goals.empty()) {
    return ReportError(MakeError(ErrorCode::kInvalidArgument,
                                 "no goals: give --goal, --goals FILE, --text or --goal-image"));
  }

  auto store = BundleDecisionStore::Open(o.bundle, o.map);
  if (!store) return ReportError(store.error());
  for (std::string& s : secrets) (*store)->AddKnownSecret(std::move(s));
  const bool any_mllm = std::any_of(config.reason.reasoners.begin(), config.reason.reasoners.end(),
                                    [](const ModelConfig& m) { return !m.is_builtin(); });
  std::unique_ptr<HttpTransport> http = MakeCurlTransport();
  MllmClient client(*http, SystemClock());
  Progress progress("reasoning", goals.size(), !o.quiet);
  auto report = ReasonBatch(goals, (*store)->site(), (*store)->map_hash(), config, client, **store,
                            &progress);
  if (!report) return ReportError(report.error());
  std::string models;
  for (const auto& m : config.reason.reasoners) models += (models.empty() ? "" : " + ") + m.name;
  if (config.reason.judge) models += " (judge " + config.reason.judge->name + ")";
  std::fprintf(
      stdout,
      "reasoned %d goal(s) on map '%s' with %s%s: %d new, %d cached, %d failed; "
      "%lld call(s) (%lld from cache, %lld HTTP request(s)), tokens in %lld / out %lld\n",
      report->goals, (*store)->site().name.c_str(), models.c_str(),
      any_mllm ? "" : " (built-in baseline, no MLLM)", report->decided, report->cached,
      report->failed, static_cast<long long>(report->calls),
      static_cast<long long>(report->cached_calls), static_cast<long long>(client.requests_sent()),
      static_cast<long long>(report->tokens_in), static_cast<long long>(report->tokens_out));
  if (config.reason.reasoners.size() > 1) {
    std::fprintf(stdout, "ensemble: %d agreed (discriminator skipped), %d judged\n", report->agreed,
                 report->discriminator_used);
  }
  for (const std::string& f : report->failures)
    std::fprintf(stderr, "reasonnavi: failed: %s\n", f.c_str());
  std::fprintf(stdout, "see them with: reasonnavi decisions %s\n", o.bundle.c_str());
  return report->failed > 0 ? kExitFailure : kExitOk;
}

}  // namespace

Command AddReasonCommand(CLI::App& app) {
  auto options = std::make_shared<ReasonOptions>();
  CLI::App* sub = app.add_subcommand(
      "reason", "Ask MLLMs (or builtin:prior) which room and node hold each goal; cache decisions");
  sub->add_option("bundle", options->bundle, "Site bundle (site.db)")->required();
  sub->add_option("--goal", options->goals, "Object goal category, e.g. bed (repeatable)");
  sub->add_option(
      "--goals", options->goals_file,
      "Goals file: one per line; 'text: ...', 'image: file.png [category]', else a category");
  sub->add_option("--text", options->texts, "Free-text goal description (repeatable)");
  sub->add_option("--goal-image", options->goal_images, "Goal image file (repeatable)");
  sub->add_option("--goal-image-category", options->goal_image_category,
                  "Optional category hint for --goal-image goals");
  sub->add_option(
         "--model", options->models,
         "provider/model (openai/..., gemini/..., anthropic/..., ollama/...), builtin:prior, "
         "or a models-file name; several form an ensemble")
      ->required();
  sub->add_option("--judge", options->judge, "Discriminator model for disagreeing ensembles");
  sub->add_option("--models", options->models_file, "Models YAML file with per-model options");
  sub->add_option("--jobs", options->jobs, "Goals reasoned concurrently (1..64)")
      ->capture_default_str();
  sub->add_option("--strategy", options->strategy, "two_stage, single_stage or direct")
      ->capture_default_str();
  sub->add_option("--agree-radius", options->defaults.agree_radius_m,
                  "Ensemble candidates this close agree [m]")
      ->capture_default_str();
  sub->add_option("--corrective-turns", options->defaults.corrective_turns,
                  "Follow-ups after an unusable answer")
      ->capture_default_str();
  sub->add_option("--map", options->map, "Map (floor) name when the bundle holds several");
  sub->add_flag("--refresh", options->refresh, "Ignore cached decisions and calls; call again");
  sub->add_flag("--quiet", options->quiet, "No progress output");
  return Command{.app = sub, .run = [options] { return Run(*options); }};
}

}  // namespace reasonnavi::cli
