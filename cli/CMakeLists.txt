# The `reasonnavi` command. Each subcommand lives in src/cmd_<name>.cpp and is registered in
# src/main.cpp through the Add<Name>Command functions declared in src/commands.hpp.
reasonnavi_add_module(cli INTERNAL
  SOURCES
    src/cli_common.cpp
    src/cmd_navigate.cpp
    src/cmd_replay.cpp
    src/reasonnavi_eval_agent.cpp
    src/detector_flags.cpp
    src/executor_flags.cpp
    src/cmd_decisions.cpp
    src/cmd_reason.cpp
    src/reason_runner.cpp
    src/cmd_scene.cpp
    src/cmd_eval.cpp
    src/cmd_export.cpp
    src/cmd_inspect.cpp
    src/cmd_preprocess.cpp
    src/cmd_review.cpp
  DEPS core review preprocess cache reasoning sim executor deploy
)
add_executable(reasonnavi src/main.cpp)
target_link_libraries(reasonnavi PRIVATE reasonnavi::cli CLI11::CLI11)
target_link_libraries(reasonnavi_cli PRIVATE CLI11::CLI11 Threads::Threads nlohmann_json::nlohmann_json)
reasonnavi_target_options(reasonnavi)
reasonnavi_install_program(reasonnavi)
