# libFuzzer targets (REASONNAVI_FUZZ, clang only): one per parser of user input. scripts/fuzz.sh
# builds them in their own build directory and runs each over its seed corpus in
# tests/fuzz/<target>/. A target is added only when the modules it needs are selected.
function(reasonnavi_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "MODULES;LIBS;INCLUDES" ${ARGN})
  foreach(module IN LISTS ARG_MODULES)
    if(NOT module IN_LIST REASONNAVI_MODULES)
      message(STATUS "fuzz target ${name} skipped: module ${module} is not selected")
      return()
    endif()
    list(APPEND ARG_LIBS reasonnavi::${module})
  endforeach()
  add_executable(${name} ${name}.cpp)
  reasonnavi_target_options(${name})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${ARG_INCLUDES})
  set_property(GLOBAL APPEND PROPERTY REASONNAVI_FUZZ_TARGETS ${name})
endfunction()

reasonnavi_add_fuzzer(fuzz_image MODULES preprocess)
reasonnavi_add_fuzzer(fuzz_ros_yaml MODULES preprocess)
reasonnavi_add_fuzzer(fuzz_dxf MODULES preprocess)
reasonnavi_add_fuzzer(fuzz_scene MODULES sim)
reasonnavi_add_fuzzer(fuzz_answer MODULES reasoning)
reasonnavi_add_fuzzer(fuzz_review_body MODULES review LIBS nlohmann_json::nlohmann_json
                      INCLUDES ${PROJECT_SOURCE_DIR}/review/src)

get_property(fuzz_targets GLOBAL PROPERTY REASONNAVI_FUZZ_TARGETS)
add_custom_target(fuzz_all DEPENDS ${fuzz_targets})
