# Tests of the composition module: scene maps, sites, bundles, the candidate providers, the
# navigator's action settings and the agent factory, on scenes built in the tests.
reasonnavi_add_test(deploy
  SOURCES
    scene_map_test.cpp
    scene_sites_test.cpp
    candidate_providers_test.cpp
    navigator_config_test.cpp
    agent_factory_test.cpp
    nav2_export_test.cpp  # issue 14: export --nav2
    recording_test.cpp
    sim_detector_model_test.cpp  # issue 15: the shipped ONNX model on rendered views
  LIBS nlohmann_json::nlohmann_json yaml-cpp
)
target_include_directories(reasonnavi_deploy_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
