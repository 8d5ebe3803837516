// Writes the review tests' fixture bundle: `reasonnavi_review_fixture out.db [--floors N]`.
// Used by the browser tests (tests/browser), which serve it with the real `reasonnavi review`.
// `reasonnavi_review_fixture --audit site.db` prints every audit row's new value, one a line:
// the review tests' reader in another process.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "fixture_bundle.hpp"
#include "reasonnavi/cache/review_edits.hpp"

namespace {

int PrintAudit(const char* path) {
  using reasonnavi::cache::Bundle;
  auto bundle = Bundle::Open(path, reasonnavi::cache::OpenMode::kReadOnly);
  if (!bundle) {
    std::fprintf(stderr, "%s\n", reasonnavi::ToString(bundle.error()).c_str());
    return 1;
  }
  auto maps = bundle->ListMaps();
  if (!maps) return 1;
  reasonnavi::cache::ReviewEdits review(*bundle);
  for (const auto& map : *maps) {
    auto audit = review.ListAudit(map.id);
    if (!audit) return 1;
    for (const auto& row : *audit) std::printf("%s\n", row.new_value.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc == 3 && std::string(argv[1]) == "--audit") return PrintAudit(argv[2]);
  if (argc != 2 && !(argc == 4 && std::string(argv[2]) == "--floors")) {
    std::fprintf(stderr, "usage: %s out.db [--floors N] | --audit site.db\n", argv[0]);
    return 2;
  }
  const int floors = argc == 4 ? std::atoi(argv[3]) : 1;
  if (floors < 1 || floors > 8) {
    std::fprintf(stderr, "reasonnavi_review_fixture: --floors must be 1..8\n");
    return 2;
  }
  const reasonnavi::Status written = reasonnavi::testing::WriteFixtureBundle(argv[1], floors);
  if (!written) {
    std::fprintf(stderr, "reasonnavi_review_fixture: %s\n",
                 reasonnavi::ToString(written.error()).c_str());
    return 1;
  }
  std::printf("%s\n", argv[1]);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "reasonnavi_review_fixture: %s\n", e.what());
  return 1;
}
