reasonnavi_add_module(preprocess
  SOURCES
    # loaders (helper "loaders")
    src/image_io.cpp
    # nodes, renders, pipeline, exports (helper "nodes")
    src/node_sampling.cpp
    src/render.cpp
    src/export.cpp
    src/pipeline.cpp
    # rooms, room graph (helper "rooms")
    src/room_graph.cpp
    src/room_segmentation.cpp
  DEPS core
  PRIVATE_LIBS ${OpenCV_LIBS} CGAL::CGAL yaml-cpp PkgConfig::DXFLIB
)
