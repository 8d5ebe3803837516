// Agents that `reasonnavi eval --agent NAME` can run. Each entry may add its own flags to the
// eval subcommand (before parsing) and builds a sim::AgentFactory after parsing. To plug an
// agent in, write a function returning an EvalAgent in your own cli/src file and add one line
// to EvalAgents() in cmd_eval.cpp.
//
// Example:
//   EvalAgent MyAgent() {
//     auto flags = std::make_shared<MyFlags>();
//     return {.name = "mine", .description = "...",
//             .add_flags = [flags](CLI::App& eval) { eval.add_option("--my-flag", flags->x); },
//             .make = [flags](const EvalAgentContext& ctx) -> Result<sim::AgentFactory> {...}};
//   }
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "detector_flags.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/sim/eval_output.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace reasonnavi::cli {

// What an agent's `make` sees once the flags are parsed and the scenes are loaded.
struct EvalAgentContext {
  const std::vector<sim::Scene>& scenes;
  const sim::EvalConfig& config;
  std::string scenes_dir;
  std::string out_dir;
  const DetectorFlags* detector = nullptr;  // --detector and its settings (never nullptr in eval).
  bool quiet = false;                       // --quiet: no progress output.
};

struct EvalAgent {
  std::string name;
  std::string description;
  std::function<void(CLI::App& eval)> add_flags;  // May be empty.
  // The returned factory is called concurrently from the episode threads.
  std::function<Result<sim::AgentFactory>(const EvalAgentContext&)> make;
  // Its reasoner and what that saw, for results.md; may be empty (no reasoner, input unknown).
  std::function<Result<sim::EvalRunLabel>(const EvalAgentContext&)> describe;
};

// Every registered agent (cmd_eval.cpp).
std::vector<EvalAgent> EvalAgents();

}  // namespace reasonnavi::cli
