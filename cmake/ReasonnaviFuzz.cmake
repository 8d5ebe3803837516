# REASONNAVI_FUZZ: libFuzzer targets for the parsers of user files (tests/fuzz/). Needs clang
# (scripts/fuzz.sh configures a separate build directory with clang++-14); every module compiled
# in that directory gets libFuzzer's coverage instrumentation and AddressSanitizer, so only the
# modules the targets need should be selected there.
option(REASONNAVI_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(REASONNAVI_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "REASONNAVI_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++-14, or run scripts/fuzz.sh")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
endif()
