# Style gates (docs/design.md §9), labelled `style` and run by scripts/test.sh with every other
# test: `style_format` (clang-format 14 --dry-run -Werror over all C++ sources and headers) and
# `style_tidy` (clang-tidy 14 with .clang-tidy over the whole tree, from this build's
# compile_commands.json). Both come from Debian (scripts/setup.sh installs clang-format and
# clang-tidy); a missing or different version fails the test with a message saying so.
add_test(NAME style_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/style_format.sh)
set_tests_properties(style_format PROPERTIES LABELS style TIMEOUT 300)

# The whole tree on 2 jobs (see scripts/style_tidy.sh for the scope); it needs the compile
# database that the top-level CMakeLists.txt exports.
add_test(NAME style_tidy
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/style_tidy.sh -p ${PROJECT_BINARY_DIR} -j 2)
set_tests_properties(style_tidy PROPERTIES LABELS style PROCESSORS 2 TIMEOUT 1800)
