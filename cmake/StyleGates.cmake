# Style gates (docs/design.md §9), labelled `style` and run by scripts/test.sh with every other
# test: `style_format` (clang-format 14 --dry-run -Werror over all C++ sources and headers) and
# `style_tidy` (clang-tidy 14 with .clang-tidy, from this build's compile_commands.json, over the
# units changed since the merge base with main or, on main, since HEAD's first parent; the
# whole tree with REASONNAVI_TIDY_SCOPE=all). Both come from Debian (scripts/setup.sh installs clang-format and
# clang-tidy); a missing or different version fails the test with a message saying so.
add_test(NAME style_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/style_format.sh)
set_tests_properties(style_format PROPERTIES LABELS style TIMEOUT 300)

# Two jobs; the scope is explained in scripts/style_tidy.sh. It needs the compile database that
# the top-level CMakeLists.txt exports.
add_test(NAME style_tidy
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/style_tidy.sh -p ${PROJECT_BINARY_DIR} -j 2)
set_tests_properties(style_tidy PROPERTIES LABELS style PROCESSORS 2 TIMEOUT 1800)
