reasonnavi_add_test(preprocess
  SOURCES
    # loaders (helper "loaders")
    image_io_test.cpp
)
