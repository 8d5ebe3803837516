reasonnavi_add_test(sim
  SOURCES
    shortest_path_test.cpp
    world_test.cpp
    scene_test.cpp
    evaluation_test.cpp
    scene_generation_test.cpp
)
