// Subcommands of the `reasonnavi` command. Each Add*Command registers its flags on `app` and
// returns the function that runs it once parsing has selected it.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <utility>

namespace reasonnavi::cli {

// The subcommand and what to run when the user selected it; `run` returns the exit code.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command AddPreprocessCommand(CLI::App& app);  // cmd_preprocess.cpp
Command AddInspectCommand(CLI::App& app);     // cmd_inspect.cpp
Command AddExportCommand(CLI::App& app);      // cmd_export.cpp
Command AddReasonCommand(CLI::App& app);      // cmd_reason.cpp
Command AddDecisionsCommand(CLI::App& app);   // cmd_decisions.cpp
Command AddReviewCommand(CLI::App& app);      // cmd_review.cpp
Command AddSceneCommand(CLI::App& app);       // cmd_scene.cpp
Command AddEvalCommand(CLI::App& app);        // cmd_eval.cpp
Command AddNavigateCommand(CLI::App& app);    // cmd_navigate.cpp
Command AddReplayCommand(CLI::App& app);      // cmd_replay.cpp

}  // namespace reasonnavi::cli
