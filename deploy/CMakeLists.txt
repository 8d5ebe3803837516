# The composition module: scene maps, scene sites and bundles, the candidate providers of the
# eval reasoners, the reasonnavi agent factory and the navigate episode. The one module that
# sees cache, reasoning, executor and sim together; cli and bench use it.
reasonnavi_add_module(deploy
  SOURCES
    src/scene_map.cpp
    src/scene_sites.cpp
    src/scene_bundles.cpp
    src/candidate_providers.cpp
    src/navigator_config.cpp
    src/perception.cpp
    src/agent_factory.cpp
    src/navigate.cpp
    src/nav2_export.cpp
    src/recording.cpp
    src/recording_reader.cpp
    src/replay.cpp
    src/episode_goals.cpp
  DEPS core preprocess cache reasoning executor sim
  PRIVATE_LIBS Threads::Threads nlohmann_json::nlohmann_json
)
