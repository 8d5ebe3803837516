reasonnavi_add_test(executor
  SOURCES
    approach_test.cpp
    cost_map_test.cpp
    depth_segmenter_test.cpp
    global_planner_test.cpp
    goal_match_test.cpp
    grid_geodesic_test.cpp
    navigator_test.cpp
    navigator_perception_test.cpp
    navigator_stop_test.cpp
    onnx_detector_test.cpp
    path_smoothing_test.cpp
    path_tracker_test.cpp
    occupancy_map_test.cpp
    vfh_star_test.cpp
  LIBS ${OpenCV_LIBS}
)
target_include_directories(reasonnavi_executor_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../fakes)
