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

foreach(module IN ITEMS core preprocess cache reasoning executor sim review cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# Browser tests (label `browser`) need the review fixture writer and the reasonnavi binary.
if(TARGET reasonnavi_review_fixture AND TARGET reasonnavi)
  add_subdirectory(browser)
endif()
