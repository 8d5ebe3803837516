// `reasonnavi eval --scenes scenes/ --task objnav|imgnav|textnav --episodes 200 --agent oracle-path
//  --out results/ [--jobs N] [--seed S] [--max-steps N] [--success habitat-viewpoints]
//  [--detector perfect|noisy|default] [--miss-rate R] [--false-positive-rate R] [--confusion-rate
//  R]`:
// runs seeded episodes in the built-in simulator and writes summary.json, episodes.csv,
// results.md and trajectories/*.png. Agents are registered in EvalAgents() below.
// `reasonnavi eval --table OUT.md RUN_DIRS...`: the results table of several runs.
#pragma GCC diagnostic ignored "-Wrestrict"  // GCC PR 105329 false positive in std::string.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "detector_flags.hpp"
#include "eval_agents.hpp"
#include "reasonnavi/core/progress.hpp"
#include "reasonnavi/deploy/scene_map.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/reference_agents.hpp"
#include "reasonnavi_eval_agent.hpp"

namespace reasonnavi::cli {

namespace {

EvalAgent OraclePathEvalAgent() {
  return {
      .name = "oracle-path",
      .description = "follows the ground-truth geodesic path with discrete actions (upper bound)",
      .add_flags = {},
      .make = [](const EvalAgentContext&) -> Result<sim::AgentFactory> {
        return sim::AgentFactory(
            [](const sim::EpisodeContext& c) -> Result<std::unique_ptr<Agent>> {
              return sim::MakeOraclePathAgent(c);
            });
      },
      .describe = [](const EvalAgentContext&) -> Result<sim::EvalRunLabel> {
        return sim::EvalRunLabel{.reasoner = "", .input = "ground truth: the geodesic path"};
      }};
}

EvalAgent RandomEvalAgent() {
  return {.name = "random",
          .description = "random forward/turn actions, stops when at the goal (floor)",
          .add_flags = {},
          .make = [](const EvalAgentContext&) -> Result<sim::AgentFactory> {
            return sim::AgentFactory(
                [](const sim::EpisodeContext& c) -> Result<std::unique_ptr<Agent>> {
                  return sim::MakeRandomAgent(c);
                });
          },
          .describe = [](const EvalAgentContext&) -> Result<sim::EvalRunLabel> {
            return sim::EvalRunLabel{.reasoner = "", .input = "nothing: random actions"};
          }};
}

}  // namespace

std::vector<EvalAgent> EvalAgents() {
  std::vector<EvalAgent> agents;
  agents.push_back(OraclePathEvalAgent());
  agents.push_back(RandomEvalAgent());
  agents.push_back(ReasonNaviEvalAgent());  // reasonnavi_agent.cpp
  // Further agents: one line each, e.g. agents.push_back(ReasonNaviEvalAgent());
  return agents;
}

namespace {

struct EvalOptions {
  std::string scenes;
  std::string task = "objnav";
  int episodes = 200;
  std::string agent = "oracle-path";
  std::string out = "results";
  int jobs = 1;
  std::uint64_t seed = 1;
  int max_steps = sim::AgentConfig{}.max_steps;
  std::string success = "object-distance";
  bool no_trajectories = false;
  bool quiet = false;
  DetectorFlags detector;  // Default preset: the simulator's default detector.
  std::string control = "discrete";
  std::string table;  // --table OUT.md: merge the runs below instead of evaluating.
  std::vector<std::string> table_runs;
};

// `eval --table OUT.md RUN_DIRS...`: the results table of finished runs.
int RunTable(const EvalOptions& o) {
  const std::vector<std::filesystem::path> dirs(o.table_runs.begin(), o.table_runs.end());
  if (auto s = sim::WriteResultsTable(dirs, o.table); !s) return ReportError(s.error());
  std::printf("wrote %s from %zu runs\n", o.table.c_str(), dirs.size());
  return kExitOk;
}

int RunEval(const EvalOptions& o, const std::vector<EvalAgent>& agents) {
  if (!o.table.empty()) return RunTable(o);
  if (!o.table_runs.empty()) {
    return ReportError(MakeError(ErrorCode::kInvalidArgument, "eval: unexpected argument '",
                                 o.table_runs.front(), "' (run folders go with --table OUT.md)"));
  }
  if (o.scenes.empty()) {
    return ReportError(MakeError(ErrorCode::kInvalidArgument, "--scenes is required"));
  }
  const EvalAgent* agent = nullptr;
  std::string names;
  for (const auto& a : agents) {
    names += (names.empty() ? "" : ", ") + a.name;
    if (a.name == o.agent) agent = &a;
  }
  if (agent == nullptr) {
    return ReportError(MakeError(ErrorCode::kInvalidArgument, "--agent: unknown agent '", o.agent,
                                 "' (known: ", names, ")"));
  }
  auto task = sim::ParseTaskName(o.task);
  if (!task) return ReportError(WithContext(task.error(), "--task"));
  sim::EvalConfig config;
  config.task = *task;
  config.episodes = o.episodes;
  config.random_seed = o.seed;
  config.jobs = o.jobs;
  config.sim.agent.max_steps = o.max_steps;
  auto control = sim::ParseControlMode(o.control);
  if (!control) return ReportError(WithContext(control.error(), "--control"));
  config.control = *control;
  auto detector = ResolveDetector(o.detector, config.sim.detector);
  if (!detector) return ReportError(detector.error());
  config.sim.detector = *detector;
  if (o.success == "habitat-viewpoints") {
    config.success.mode = sim::SuccessMode::kHabitatViewpoints;
  } else if (o.success != "object-distance") {
    return ReportError(MakeError(ErrorCode::kInvalidArgument, "--success: unknown rule '",
                                 o.success, "' (object-distance or habitat-viewpoints)"));
  }
  if (auto s = sim::Validate(config); !s) return ReportError(s.error());
  auto scenes = sim::LoadScenes(o.scenes, deploy::SceneMapLoader());
  if (!scenes) return ReportError(scenes.error());
  const EvalAgentContext ctx{*scenes, config, o.scenes, o.out, &o.detector, o.quiet};
  auto factory = agent->make(ctx);
  if (!factory) return ReportError(factory.error());
  Progress progress("eval " + o.task + " (" + o.agent + ")", static_cast<std::size_t>(o.episodes),
                    !o.quiet);
  auto results = sim::RunEvaluation(*scenes, config, *factory, &progress);
  if (!results) return ReportError(results.error());
  if (results->agent.empty()) results->agent = o.agent;
  auto label = agent->describe ? agent->describe(ctx) : sim::EvalRunLabel{};
  if (!label) return ReportError(label.error());
  if (auto s = sim::WriteEvalOutputs(*results, *scenes, config, o.out, *label, !o.no_trajectories);
      !s) {
    return ReportError(s.error());
  }
  const auto& m = results->summary;
  std::printf(
      "%s %s: %d episodes in %zu scenes  SR %.1f%%  SPL %.1f%%  SoftSPL %.1f%%  DTG %.2f m  steps "
      "%.1f  collisions %.2f\n",
      o.task.c_str(), results->agent.c_str(), m.episodes, scenes->size(), 100 * m.success_rate,
      100 * m.spl, 100 * m.soft_spl, m.dtg_m, m.mean_steps, m.mean_collisions);
  std::printf("detector: %s\n", DescribeDetector(o.detector, config.sim.detector).c_str());
  std::printf("wrote %s/summary.json, episodes.csv, results.md%s\n", o.out.c_str(),
              o.no_trajectories ? "" : ", trajectories/");
  return kExitOk;
}

}  // namespace

Command AddEvalCommand(CLI::App& app) {
  auto opts = std::make_shared<EvalOptions>();
  auto agents = std::make_shared<std::vector<EvalAgent>>(EvalAgents());
  CLI::App* eval = app.add_subcommand(
      "eval", "Evaluate an agent on object/image/text-goal episodes in the simulator");
  eval->add_option("--scenes", opts->scenes,
                   "A scene folder or a folder of scene folders (required unless --table)");
  eval->add_option("--table", opts->table,
                   "Write the results table (Table 1 layout) of finished runs to this .md, with "
                   "its SR/SPL-by-length plot beside it; the runs' --out folders follow");
  eval->add_option("runs", opts->table_runs, "With --table: eval output folders to merge");
  eval->add_option("--task", opts->task, "objnav, imgnav or textnav")->default_val("objnav");
  eval->add_option("--episodes", opts->episodes, "Episodes in total (spread over the scenes)")
      ->default_val(200);
  std::string agent_help = "Agent:";
  for (const auto& a : *agents) agent_help += " " + a.name + " (" + a.description + ");";
  eval->add_option("--agent", opts->agent, agent_help)->default_val("oracle-path");
  eval->add_option("--out", opts->out, "Output folder")->default_val("results");
  eval->add_option("--jobs", opts->jobs, "Parallel episodes (results do not depend on it)")
      ->default_val(1);
  eval->add_option("--seed", opts->seed, "Episode seed")->default_val(1);
  eval->add_option("--max-steps", opts->max_steps, "Step budget per episode")
      ->default_val(opts->max_steps);
  eval->add_option("--success", opts->success,
                   "object-distance (STOP within 1.0 m of a target, in view) or habitat-viewpoints "
                   "(0.1 m to view points)")
      ->default_val("object-distance");
  AddDetectorFlags(*eval, opts->detector, "default");
  eval->add_option("--control", opts->control,
                   "discrete (actions) or continuous (velocity commands held for 0.5 s; the "
                   "reasonnavi agent tracks its path with regulated pure pursuit)")
      ->default_val("discrete");
  eval->add_flag("--no-trajectories", opts->no_trajectories, "Do not write trajectories/*.png");
  eval->add_flag("-q,--quiet", opts->quiet, "No progress bar");
  for (auto& a : *agents) {
    if (a.add_flags) a.add_flags(*eval);
  }
  return {eval, [opts, agents] { return RunEval(*opts, *agents); }};
}

}  // namespace reasonnavi::cli
