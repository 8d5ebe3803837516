# 3.22 (Ubuntu 22.04, ROS 2 Humble): file(COPY_FILE ... ONLY_IF_DIFFERENT) needs 3.21; nothing
# newer is used (docs/design.md §10).
cmake_minimum_required(VERSION 3.22)
project(reasonnavi VERSION 0.1.0 DESCRIPTION "Global map reasoning with MLLMs, local navigation with planners"
        LANGUAGES CXX)

option(REASONNAVI_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(REASONNAVI_BUILD_TESTS "Build the GoogleTest suites" ON)
option(REASONNAVI_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(BUILD_SHARED_LIBS "Build the module libraries shared (OFF: static)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2 rather than CMake's -O3: faster builds on the 2-core CI, and g++ 12's -O3 raises false
# -Wrestrict errors inside libstdc++ string code under -Werror.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "Release flags" FORCE)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
find_program(REASONNAVI_CCACHE ccache)
if(REASONNAVI_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${REASONNAVI_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ReasonnaviOptions)
include(ReasonnaviFuzz)  # REASONNAVI_FUZZ: libFuzzer targets, clang only (scripts/fuzz.sh)

include(ReasonnaviModules)  # REASONNAVI_MODULES: which modules to build (default all)
include(ReasonnaviInstall)

# Every dependency comes from Debian's packages (scripts/setup.sh installs them), and only those
# of the selected modules are looked for.
include(ReasonnaviDependencies)
if(REASONNAVI_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(REASONNAVI_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

enable_testing()

# Modules, in dependency order (docs/design.md §2.1; the rule is checked in reasonnavi_add_module).
foreach(module IN LISTS REASONNAVI_ALL_MODULES)
  if(module IN_LIST REASONNAVI_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()
reasonnavi_install_package()

add_subdirectory(python)  # The Python module; it returns early without pybind11 or deploy.
if(REASONNAVI_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(REASONNAVI_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(REASONNAVI_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
