// `reasonnavi reason site.db --goal bed --model openai/gpt-4o [...]`: global reasoning for goals
// on a map of a site bundle. One or more --model (an ensemble; --judge names the discriminator),
// --jobs concurrent goals, decisions cached in the bundle (--refresh forces new calls).
// `reasonnavi reason [bundle] --scenes DIR --task textnav --episodes N --model ...`: the goals
// of the episodes `eval` runs with the same flags (each TextNav description, each ImageNav
// image), into each scene's bundle (or the one bundle given, map named like the scene).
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
#include "reason_runner.hpp"
#include "reasonnavi/deploy/scene_map.hpp"
#include "reasonnavi/reasoning/batch.hpp"
#include "reasonnavi/sim/evaluation.hpp"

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
  ModelFlags models;
  int jobs = 1;
  bool quiet = false;
  // Episodes mode: the goals of eval's episodes.
  std::string scenes;
  std::string task = "objnav";
  int episodes = sim::EvalConfig{}.episodes;
  std::uint64_t seed = sim::EvalConfig{}.random_seed;
};

// The goals of --goal, --text, --goal-image and --goals. Errors: kInvalidArgument (none), those
// of LoadGoalImage and LoadGoalsFile (naming the flag or file:line).
Result<std::vector<GoalSpec>> CollectGoals(const ReasonOptions& o) {
  std::vector<GoalSpec> goals;
  for (const std::string& g : o.goals) {
    goals.push_back(GoalSpec{.kind = GoalKind::kObject, .category = g});
  }
  for (const std::string& t : o.texts)
    goals.push_back(GoalSpec{.kind = GoalKind::kText, .text = t});
  for (const std::string& path : o.goal_images) {
    Result<EncodedImage> png = reasoning::LoadGoalImage(path);
    if (!png) return WithContext(png.error(), "--goal-image");
    GoalSpec g{.kind = GoalKind::kImage, .category = o.goal_image_category};
    g.image_png = std::move(*png);
    goals.push_back(std::move(g));
  }
  if (!o.goals_file.empty()) {
    RN_ASSIGN_OR_RETURN(std::vector<GoalSpec> loaded, reasoning::LoadGoalsFile(o.goals_file));
    goals.insert(goals.end(), loaded.begin(), loaded.end());
  }
  if (goals.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "no goals: give --goal, --goals FILE, --text, --goal-image or --scenes");
  }
  return goals;
}

// Episodes mode: eval's episodes for --task/--episodes/--seed on --scenes.
int RunForEpisodes(const ReasonOptions& o, const ResolvedModels& models) {
  if (!o.goals.empty() || !o.texts.empty() || !o.goal_images.empty() || !o.goals_file.empty() ||
      !o.map.empty()) {
    return ReportError(MakeError(ErrorCode::kInvalidArgument,
                                 "--scenes reasons about eval's episodes: it takes no --goal, "
                                 "--text, --goal-image, --goals or --map"));
  }
  auto task = sim::ParseTaskName(o.task);
  if (!task) return ReportError(WithContext(task.error(), "--task"));
  sim::EvalConfig config;
  config.task = *task;
  config.episodes = o.episodes;
  config.random_seed = o.seed;
  auto scenes = sim::LoadScenes(o.scenes, deploy::SceneMapLoader());
  if (!scenes) return ReportError(scenes.error());
  auto failed = ReasonForEpisodes(*scenes, config, o.bundle, models, o.quiet);
  if (!failed) return ReportError(failed.error());
  std::fprintf(stdout,
               "evaluate them with: reasonnavi eval --scenes %s --task %s --episodes %d "
               "--seed %llu --agent reasonnavi --reasoner cached%s%s\n",
               o.scenes.c_str(), o.task.c_str(), o.episodes,
               static_cast<unsigned long long>(o.seed), o.bundle.empty() ? "" : " --bundle ",
               o.bundle.c_str());
  return *failed > 0 ? kExitFailure : kExitOk;
}

int Run(const ReasonOptions& o) {
  auto models = ResolveModels(o.models, o.jobs);
  if (!models) return ReportError(models.error());
  if (!o.scenes.empty()) return RunForEpisodes(o, *models);
  if (o.bundle.empty()) {
    return ReportError(
        MakeError(ErrorCode::kInvalidArgument, "reason needs a bundle (site.db) or --scenes"));
  }
  auto goals = CollectGoals(o);
  if (!goals) return ReportError(goals.error());
  auto report = ReasonIntoBundle(o.bundle, o.map, *goals, *models, o.quiet);
  if (!report) return ReportError(report.error());
  std::fprintf(stdout, "see them with: reasonnavi decisions %s\n", o.bundle.c_str());
  return report->failed > 0 ? kExitFailure : kExitOk;
}

}  // namespace

Command AddReasonCommand(CLI::App& app) {
  auto options = std::make_shared<ReasonOptions>();
  CLI::App* sub = app.add_subcommand(
      "reason", "Ask MLLMs (or builtin:prior) which room and node hold each goal; cache decisions");
  sub->add_option("bundle", options->bundle,
                  "Site bundle (site.db); with --scenes, optional: one bundle with a map per "
                  "scene (default: each scene's <scene folder>/site.db)");
  sub->add_option("--goal", options->goals, "Object goal category, e.g. bed (repeatable)");
  sub->add_option(
      "--goals", options->goals_file,
      "Goals file: one per line; 'text: ...', 'image: file.png [category]', else a category");
  sub->add_option("--text", options->texts, "Free-text goal description (repeatable)");
  sub->add_option("--goal-image", options->goal_images, "Goal image file (repeatable)");
  sub->add_option("--goal-image-category", options->goal_image_category,
                  "Optional category hint for --goal-image goals");
  AddModelFlags(*sub, options->models, "");
  sub->get_option("--model")->required();
  sub->add_option("--jobs", options->jobs, "Goals reasoned concurrently (1..64)")
      ->capture_default_str();
  sub->add_option("--map", options->map, "Map (floor) name when the bundle holds several");
  sub->add_option("--scenes", options->scenes,
                  "Reason about the goals of eval's episodes on these scenes (a scene folder or "
                  "a folder of them): each TextNav text and ImageNav image is its own goal");
  sub->add_option("--task", options->task, "With --scenes: objnav, imgnav or textnav")
      ->capture_default_str();
  sub->add_option("--episodes", options->episodes, "With --scenes: episodes, as eval counts them")
      ->capture_default_str();
  sub->add_option("--seed", options->seed, "With --scenes: episode seed, as eval's")
      ->capture_default_str();
  sub->add_flag("--quiet", options->quiet, "No progress output");
  return Command{.app = sub, .run = [options] { return Run(*options); }};
}

}  // namespace reasonnavi::cli
