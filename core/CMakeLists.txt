reasonnavi_add_module(core
  SOURCES
    src/allocator.cpp
    src/geometry.cpp
    src/goal_kind.cpp
    src/grid.cpp
    src/grid_traversal.cpp
    src/hash.cpp
    src/progress.cpp
    src/result.cpp
    src/text.cpp
    src/unicycle.cpp
    src/version.cpp
)
target_compile_definitions(reasonnavi_core PRIVATE
                           REASONNAVI_VERSION_STRING="${PROJECT_VERSION}")
