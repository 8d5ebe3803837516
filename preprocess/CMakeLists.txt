reasonnavi_add_module(preprocess
  SOURCES
    # loaders (helper "loaders")
    src/dxf_layers.cpp
    src/dxf_loader.cpp
    src/dxf_reader.cpp
    src/dxf_render.cpp
    src/image_io.cpp
    src/image_loader.cpp
    src/loader_common.cpp
    src/map_loading.cpp
    src/ros_map_loader.cpp
    # nodes, renders, pipeline, exports (helper "nodes")
    src/node_sampling.cpp
    src/render.cpp
    src/export.cpp
    src/nav2_export.cpp
    src/nav2_grid.cpp
    src/nav2_route_graph.cpp
    src/pipeline.cpp
    # rooms, room graph (helper "rooms")
    src/map_cleaning.cpp
    src/obstacle_pieces.cpp
    src/room_graph.cpp
    src/room_merge.cpp
    src/room_segmentation.cpp
  DEPS core
  PRIVATE_LIBS ${OpenCV_LIBS} CGAL::CGAL yaml-cpp PkgConfig::DXFLIB
)
