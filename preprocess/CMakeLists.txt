reasonnavi_add_module(preprocess
  SOURCES
    # loaders (helper "loaders")
    src/image_io.cpp
  DEPS core
  PRIVATE_LIBS ${OpenCV_LIBS} CGAL::CGAL yaml-cpp PkgConfig::DXFLIB
)
