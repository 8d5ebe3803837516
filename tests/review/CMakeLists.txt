reasonnavi_add_test(review
  SOURCES
    server_test.cpp
  LIBS reasonnavi::cache reasonnavi::preprocess PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
       Threads::Threads
)

# Writes the fixture bundle that the browser tests (tests/browser) serve.
add_executable(reasonnavi_review_fixture review_fixture_main.cpp)
target_link_libraries(reasonnavi_review_fixture PRIVATE reasonnavi::cache reasonnavi::preprocess)
target_include_directories(reasonnavi_review_fixture PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
reasonnavi_target_options(reasonnavi_review_fixture)
