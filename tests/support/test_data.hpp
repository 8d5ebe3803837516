// test_data.hpp: where tests find their fixtures and the third-party data of ../shared/data.
//
// Project fixtures live in tests/data (REASONNAVI_TEST_DATA_DIR). Third-party data is found
// through $REASONNAVI_DATA_DIR, else ../shared/data beside the checkout. A test that needs it
// calls RN_REQUIRE_SHARED_DATA("room_segmentation"): when the folder is absent the test is
// SKIPPED with a message saying so, or FAILS when $REASONNAVI_REQUIRE_DATA=1 (as in CI), so a
// missing data set never passes silently.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace reasonnavi::testing {

inline std::filesystem::path TestDataDir() { return REASONNAVI_TEST_DATA_DIR; }

inline std::filesystem::path SharedDataDir() {
  if (const char* env = std::getenv("REASONNAVI_DATA_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return REASONNAVI_DEFAULT_SHARED_DATA_DIR;
}

inline bool SharedDataRequired() {
  const char* env = std::getenv("REASONNAVI_REQUIRE_DATA");
  return env != nullptr && std::string(env) == "1";
}

// A fresh, empty directory for one test, under the build tree.
inline std::filesystem::path ScratchDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir =
      std::filesystem::path(REASONNAVI_BINARY_DIR) / "test_scratch" /
      (std::string(info->test_suite_name()) + "." + info->name() + "." + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace reasonnavi::testing

#define RN_REQUIRE_SHARED_DATA(subdir)                                                         \
  do {                                                                                         \
    const auto rn_dir_ = ::reasonnavi::testing::SharedDataDir() / (subdir);                    \
    if (!std::filesystem::is_directory(rn_dir_)) {                                             \
      if (::reasonnavi::testing::SharedDataRequired()) {                                       \
        FAIL() << "shared data missing: " << rn_dir_ << " (set REASONNAVI_DATA_DIR)";          \
      }                                                                                        \
      GTEST_SKIP() << "shared data missing: " << rn_dir_                                       \
                   << " (set REASONNAVI_DATA_DIR; REASONNAVI_REQUIRE_DATA=1 makes this fail)"; \
    }                                                                                          \
  } while (false)
