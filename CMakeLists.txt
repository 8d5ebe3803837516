cmake_minimum_required(VERSION 3.25)
project(reasonnavi VERSION 0.1.0 DESCRIPTION "Global map reasoning with MLLMs, local navigation with planners"
        LANGUAGES CXX)

option(REASONNAVI_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(REASONNAVI_BUILD_TESTS "Build the GoogleTest suites" ON)
option(REASONNAVI_BUILD_BENCH "Build the benchmarks in bench/" ON)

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

# Every dependency comes from Debian's packages (scripts/setup.sh installs them).
find_package(Threads REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(CGAL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ompl REQUIRED)
find_package(CURL REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

find_package(PkgConfig REQUIRED)
pkg_check_modules(DXFLIB REQUIRED IMPORTED_TARGET dxflib)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
if(REASONNAVI_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(REASONNAVI_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

enable_testing()

# Modules, in dependency order (docs/design.md §2.1; the rule is checked in reasonnavi_add_module).
foreach(module IN ITEMS core preprocess cache reasoning executor sim review deploy cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(REASONNAVI_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(REASONNAVI_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
