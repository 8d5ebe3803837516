reasonnavi_add_test(sim
  SOURCES
    shortest_path_test.cpp
)
