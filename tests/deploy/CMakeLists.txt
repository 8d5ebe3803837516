# Tests of the composition module: scene maps, sites, bundles, the candidate providers, the
# navigator's action settings and the agent factory, on scenes built in the tests.
reasonnavi_add_test(deploy
  SOURCES
    scene_map_test.cpp
    scene_sites_test.cpp
    candidate_providers_test.cpp
    navigator_config_test.cpp
    agent_factory_test.cpp
    recording_test.cpp
)
target_include_directories(reasonnavi_deploy_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
