# Tests of the `reasonnavi` command: they run the built binary (helper "nodes": preprocess,
# inspect, export; helper "evalcli": eval/navigate detector flags, eval --reasoner cached).
reasonnavi_add_test(cli
  SOURCES
    cmd_preprocess_test.cpp
    cmd_eval_test.cpp
    cmd_export_nav2_test.cpp
    cmd_replay_test.cpp
    cmd_goals_test.cpp  # issue 13: goals keyed by what they are
  LIBS reasonnavi::preprocess ${OpenCV_LIBS} reasonnavi::cache reasonnavi::sim nlohmann_json::nlohmann_json
)
add_dependencies(reasonnavi_cli_tests reasonnavi)
target_compile_definitions(reasonnavi_cli_tests PRIVATE
                           REASONNAVI_CLI_BINARY="$<TARGET_FILE:reasonnavi>")
