// reasonnavi: the command line. `reasonnavi --help` lists the subcommands.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "reasonnavi/core/allocator.hpp"
#include "reasonnavi/core/version.hpp"

namespace {

int Run(int argc, char** argv) {
  CLI::App app{
      "reasonnavi: reason globally over a floor plan with an MLLM, act locally with planners"};
  app.set_version_flag("--version", std::string(reasonnavi::Version()));
  app.require_subcommand(1);

  std::vector<reasonnavi::cli::Command> commands;
  // Registered subcommands (one line each; see commands.hpp).
  commands.push_back(reasonnavi::cli::AddPreprocessCommand(app));
  commands.push_back(reasonnavi::cli::AddInspectCommand(app));
  commands.push_back(reasonnavi::cli::AddExportCommand(app));
  commands.push_back(reasonnavi::cli::AddReasonCommand(app));
  commands.push_back(reasonnavi::cli::AddDecisionsCommand(app));
  commands.push_back(reasonnavi::cli::AddReviewCommand(app));
  commands.push_back(reasonnavi::cli::AddSceneCommand(app));
  commands.push_back(reasonnavi::cli::AddEvalCommand(app));
  commands.push_back(reasonnavi::cli::AddNavigateCommand(app));
  commands.push_back(reasonnavi::cli::AddReplayCommand(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : reasonnavi::cli::kExitBadInput;
  }
  for (auto& command : commands) {
    if (command.app != nullptr && command.app->parsed()) return command.run();
  }
  std::fprintf(stderr, "reasonnavi: no subcommand selected\n");
  return reasonnavi::cli::kExitBadInput;
}

}  // namespace

// The library reports errors as Result values; an exception here is a bug or an allocation
// failure, reported as such instead of a terminate() abort.
int main(int argc, char** argv) {
  reasonnavi::KeepLargeBuffersOnHeap();
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reasonnavi: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "reasonnavi: internal error: unknown exception\n");
  }
  return reasonnavi::cli::kExitFailure;
}
