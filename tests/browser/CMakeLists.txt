# Browser tests of `reasonnavi review`: node's built-in test runner drives Debian's Chromium
# through playwright-core (scripts/setup.sh --browser installs both). Label: browser.
find_program(REASONNAVI_NODE node)
if(NOT REASONNAVI_NODE)
  message(WARNING "node not found: the browser tests are not registered "
                  "(run scripts/setup.sh --browser)")
  return()
endif()
add_test(NAME browser_review
         COMMAND ${REASONNAVI_NODE} --test --test-reporter=spec
                 ${CMAKE_CURRENT_SOURCE_DIR}/review.test.mjs
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(browser_review PROPERTIES
  LABELS browser
  TIMEOUT 600
  ENVIRONMENT "REASONNAVI_BIN=$<TARGET_FILE:reasonnavi>;REVIEW_FIXTURE_BIN=$<TARGET_FILE:reasonnavi_review_fixture>")
