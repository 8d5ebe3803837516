# The evaluation world (docs/design.md §3.7): scenes, depth camera, detector model, episodes, metrics.
reasonnavi_add_module(sim
  SOURCES
    src/scene.cpp
    src/shortest_path.cpp
    src/world.cpp
    src/seeded_detector.cpp
    src/velocity_motion.cpp
    src/episodes.cpp
    src/evaluation.cpp
    src/eval_output.cpp
    src/results_table.cpp
    src/reference_agents.cpp
    src/scene_generation.cpp
    src/plan_drawing.cpp
  DEPS core
  PRIVATE_LIBS ${OpenCV_LIBS} nlohmann_json::nlohmann_json Threads::Threads
)
