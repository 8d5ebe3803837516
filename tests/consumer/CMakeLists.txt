# A project outside reasonnavi that uses its installed CMake package: the deployment half only
# (open a bundle, look a goal up, drive the executor). Built by tests/consumer/run.sh.
cmake_minimum_required(VERSION 3.22)
project(reasonnavi_consumer LANGUAGES CXX)

find_package(reasonnavi 0.1 REQUIRED COMPONENTS executor cache)

add_executable(robot_step robot_step.cpp)
target_link_libraries(robot_step PRIVATE reasonnavi::executor reasonnavi::cache)
# The public headers must compile cleanly in a consumer's strict build.
target_compile_options(robot_step PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Werror)
