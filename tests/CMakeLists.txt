# Test support shared by every suite: where fixtures and ../shared/data live.
add_library(reasonnavi_test_support INTERFACE)
target_include_directories(reasonnavi_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
get_filename_component(REASONNAVI_DEFAULT_SHARED_DATA ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
target_compile_definitions(reasonnavi_test_support INTERFACE
  REASONNAVI_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_DEFAULT_SHARED_DATA}"
  REASONNAVI_BINARY_DIR="${PROJECT_BINARY_DIR}")

add_test(NAME module_dependency_rule
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${PROJECT_SOURCE_DIR}/cmake/CheckModuleIncludes.cmake)
set_tests_properties(module_dependency_rule PROPERTIES LABELS unit)
include(StyleGates)  # style_format, style_tidy (label style)

# Each suite only for a module that is built (REASONNAVI_MODULES).
foreach(module IN LISTS REASONNAVI_ALL_MODULES)
  if(TARGET reasonnavi_${module} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# The installed package (docs/design.md §10, label `package`): tests/consumer/run.sh installs
# this tree into a temporary prefix, moves it, and builds and runs tests/consumer against it with
# CMake and with pkg-config (about 10 CPU-seconds); package_modules first configures and builds
# only core;cache;executor, static, from this checkout (about 90 CPU-seconds with a cold ccache,
# 15 with a warm one).
if(TARGET reasonnavi AND TARGET reasonnavi_executor AND TARGET reasonnavi_cache)
  add_test(NAME package_consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/package_consumer)
  set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 600)
  add_test(NAME package_modules
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh --modules core,cache,executor
                   ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/package_modules)
  set_tests_properties(package_modules PROPERTIES LABELS package PROCESSORS 2 TIMEOUT 900)
endif()
# Browser tests (label `browser`) need the review fixture writer and the reasonnavi binary.
if(TARGET reasonnavi_review_fixture AND TARGET reasonnavi)
  add_subdirectory(browser)
endif()

# Room-segmentation node check on the user's path (helper "roomscores"): the real CLI on the
# SLAM maps and every shared map; fails naming the map when a room gets no node or a map fails.
# The SolveSpace DXF is a site outline with no wall layer (cad/README.md): the CLI must reject it.
# Without ../shared/data it exits 77 (skipped); REASONNAVI_REQUIRE_DATA=1 (CI) makes it fail.
# 120 maps (the SLAM maps run once): about 2 min on an idle 2-core machine, 5 on a busy one.
if(REASONNAVI_BUILD_BENCH AND TARGET reasonnavi)
  add_test(NAME bench_rooms_check
           COMMAND reasonnavi_bench_rooms --sets slam,all --methods adaptive --check --jobs 2
                   --expect-fail cad/house_site_plan_solvespace.dxf
                   --min-recall 0.82 --min-precision 0.90 --min-worst-precision 0.85)
  set_tests_properties(bench_rooms_check PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                       PROCESSORS 2 TIMEOUT 1200)
  # The IPA benchmark on the same path, with and without furniture (issue 10 targets 97 / 92
  # and 92 / 90); the thresholds sit just under what the adaptive method scores.
  add_test(NAME bench_rooms_ipa_check
           COMMAND reasonnavi_bench_rooms --sets ipa,ipa_furnished --methods adaptive --check
                   --jobs 2 --min-recall 0.92 --min-precision 0.92 --min-worst-precision 0.75)
  set_tests_properties(bench_rooms_ipa_check PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                       PROCESSORS 2 TIMEOUT 1200)
endif()
