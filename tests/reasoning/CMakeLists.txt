reasonnavi_add_test(reasoning
  SOURCES
    answer_test.cpp
    batch_test.cpp
    chat_test.cpp
    model_test.cpp
    prior_test.cpp
    prompts_test.cpp
    reasoner_test.cpp
    retry_test.cpp
  LIBS PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
)
target_compile_definitions(reasonnavi_reasoning_tests PRIVATE
  REASONNAVI_PROMPTS_DIR="${PROJECT_SOURCE_DIR}/reasoning/prompts")
