reasonnavi_add_test(review
  SOURCES
    server_test.cpp
    concurrency_test.cpp
    connections_test.cpp
    soak_test.cpp
  LIBS reasonnavi::cache reasonnavi::preprocess PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
       Threads::Threads
)

# Writes the fixture bundle that the browser tests (tests/browser) serve, and reads a bundle's
# audit in a process of its own for the concurrency tests.
add_executable(reasonnavi_review_fixture review_fixture_main.cpp)
target_link_libraries(reasonnavi_review_fixture PRIVATE reasonnavi::cache reasonnavi::preprocess)
target_include_directories(reasonnavi_review_fixture PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
reasonnavi_target_options(reasonnavi_review_fixture)

# The concurrency tests run the real `reasonnavi reason` as the writer process beside the server.
add_dependencies(reasonnavi_review_tests reasonnavi reasonnavi_review_fixture)
target_compile_definitions(reasonnavi_review_tests PRIVATE
                           REASONNAVI_CLI_BINARY="$<TARGET_FILE:reasonnavi>"
                           REASONNAVI_REVIEW_FIXTURE="$<TARGET_FILE:reasonnavi_review_fixture>")
