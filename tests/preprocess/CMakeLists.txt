reasonnavi_add_test(preprocess
  SOURCES
    # loaders (helper "loaders")
    apartment_sample_test.cpp
    dxf_loader_test.cpp
    image_io_test.cpp
    image_loader_test.cpp
    map_loading_test.cpp
    ros_map_loader_test.cpp
    ros_map_yaml_shapes_test.cpp
    # nodes, renders, pipeline, exports (helper "nodes")
    node_sampling_test.cpp
    render_test.cpp
    export_test.cpp
    nav2_export_test.cpp
    pipeline_test.cpp
    extreme_values_test.cpp  # issue 12: NaN, inf, 1e300, 1e-300 through Preprocess
    map_cleaning_test.cpp
    # rooms, room graph (helper "rooms")
    room_graph_test.cpp
    room_merge_test.cpp
    room_segmentation_test.cpp
  LIBS ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp
)
# loaders: white-box tests of private helpers (thresholds, cell counts).
target_include_directories(reasonnavi_preprocess_tests PRIVATE ${PROJECT_SOURCE_DIR}/preprocess/src)
