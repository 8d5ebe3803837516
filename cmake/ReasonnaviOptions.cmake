# Shared compile options and the module dependency rule (STYLE.md §2, §9).

# Which reasonnavi modules each module may depend on. Enforced for target links here and for
# #include lines by the `module_dependency_rule` test (cmake/CheckModuleIncludes.cmake).
set(REASONNAVI_ALLOWED_DEPS_core "")
set(REASONNAVI_ALLOWED_DEPS_preprocess core)
set(REASONNAVI_ALLOWED_DEPS_cache core)
set(REASONNAVI_ALLOWED_DEPS_reasoning core cache preprocess)
set(REASONNAVI_ALLOWED_DEPS_executor core)
set(REASONNAVI_ALLOWED_DEPS_sim core)
set(REASONNAVI_ALLOWED_DEPS_review core cache preprocess)
# deploy composes the rest: the one module that sees cache, reasoning, executor and sim together.
set(REASONNAVI_ALLOWED_DEPS_deploy core preprocess cache reasoning executor sim)
set(REASONNAVI_ALLOWED_DEPS_cli core preprocess cache reasoning executor sim review deploy)
# Every module, in dependency order.
set(REASONNAVI_ALL_MODULES core preprocess cache reasoning executor sim review deploy cli)

function(reasonnavi_target_options target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wconversion
                                           -Wno-missing-field-initializers)
  if(REASONNAVI_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# reasonnavi_add_module(<name> [INTERNAL] SOURCES ... [DEPS <reasonnavi modules>]
#                       [PRIVATE_LIBS <targets>])
# Creates reasonnavi_<name> (alias reasonnavi::<name>) with include/ public, static or shared
# after BUILD_SHARED_LIBS, and installs it as the package component <name>
# (cmake/ReasonnaviInstall.cmake). DEPS are linked PUBLIC, must be allowed for <name> and must be
# selected by REASONNAVI_MODULES; third-party PRIVATE_LIBS are linked PRIVATE. An INTERNAL module
# (cli: the command's implementation, no public headers) is always static and not installed.
function(reasonnavi_add_module name)
  cmake_parse_arguments(ARG "INTERNAL" "" "SOURCES;DEPS;PRIVATE_LIBS" ${ARGN})
  if(NOT DEFINED REASONNAVI_ALLOWED_DEPS_${name})
    message(FATAL_ERROR "reasonnavi_add_module: '${name}' is not a module of docs/design.md §2.1")
  endif()
  foreach(dep IN LISTS ARG_DEPS)
    if(NOT dep IN_LIST REASONNAVI_ALLOWED_DEPS_${name})
      message(FATAL_ERROR "module '${name}' may not depend on '${dep}' "
                          "(allowed: ${REASONNAVI_ALLOWED_DEPS_${name}})")
    endif()
    if(NOT dep IN_LIST REASONNAVI_MODULES)
      message(FATAL_ERROR "module '${name}' depends on module '${dep}', which "
                          "REASONNAVI_MODULES (${REASONNAVI_MODULES}) does not select: "
                          "add '${dep}' or remove '${name}'")
    endif()
  endforeach()
  if(ARG_INTERNAL)
    add_library(reasonnavi_${name} STATIC ${ARG_SOURCES})
  else()
    add_library(reasonnavi_${name} ${ARG_SOURCES})
  endif()
  add_library(reasonnavi::${name} ALIAS reasonnavi_${name})
  target_include_directories(reasonnavi_${name} PUBLIC
                             $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_include_directories(reasonnavi_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  foreach(dep IN LISTS ARG_DEPS)
    target_link_libraries(reasonnavi_${name} PUBLIC reasonnavi::${dep})
  endforeach()
  if(ARG_PRIVATE_LIBS)
    target_link_libraries(reasonnavi_${name} PRIVATE ${ARG_PRIVATE_LIBS})
  endif()
  reasonnavi_target_options(reasonnavi_${name})
  if(NOT ARG_INTERNAL)
    reasonnavi_install_module(${name} DEPS ${ARG_DEPS})
  endif()
endfunction()

# reasonnavi_add_test(<module> SOURCES ... [LIBS ...]): one gtest executable per module,
# reasonnavi_<module>_tests, with tests discovered and labelled `unit` (integration tests are
# named *Integration* and get the `integration` label through a second discovery pass).
function(reasonnavi_add_test module)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(target reasonnavi_${module}_tests)
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE reasonnavi::${module} ${ARG_LIBS} GTest::gtest_main
                                          GTest::gmock reasonnavi_test_support)
  reasonnavi_target_options(${target})
  include(GoogleTest)
  gtest_discover_tests(${target} TEST_FILTER "-*Integration*" PROPERTIES LABELS unit
                       DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(${target} TEST_FILTER "*Integration*" PROPERTIES LABELS integration
                       DISCOVERY_TIMEOUT 60)
endfunction()
