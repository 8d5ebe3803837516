reasonnavi_add_test(core
  SOURCES
    geometry_test.cpp
    grid_test.cpp
    hash_test.cpp
    result_test.cpp
    text_test.cpp
)
