# The online executor (docs/design.md §3.6): depends on core only; OMPL, OpenCV (distance transform)
# and Eigen stay private.
#
# Debian's omplConfig.cmake lists libboost_filesystem.so / libboost_system.so / ode in
# OMPL_LIBRARIES, and those -dev files are not installed here; libompl.so already records its own
# shared dependencies, so only the entries that exist on disk are linked.
set(REASONNAVI_OMPL_LINK "")
foreach(lib IN LISTS OMPL_LIBRARIES)
  if(EXISTS "${lib}")
    list(APPEND REASONNAVI_OMPL_LINK "${lib}")
  endif()
endforeach()

reasonnavi_add_module(executor
  SOURCES
    src/approach.cpp
    src/back_projection.cpp
    src/cost_map.cpp
    src/depth_segmenter.cpp
    src/global_planner.cpp
    src/goal_match.cpp
    src/grid_geodesic.cpp
    src/navigator.cpp
    src/onnx_detector.cpp
    src/path_tracker.cpp
    src/occupancy_map.cpp
    src/path_smoothing.cpp
    src/target_perception.cpp
    src/vfh_star.cpp
  DEPS core
  PRIVATE_LIBS ${REASONNAVI_OMPL_LINK} ${OpenCV_LIBS} Eigen3::Eigen
)
target_include_directories(reasonnavi_executor SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
