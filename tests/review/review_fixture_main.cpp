// Writes the review tests' fixture bundle: `reasonnavi_review_fixture out.db [--floors N]`.
// Used by the browser tests (tests/browser), which serve it with the real `reasonnavi review`.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fixture_bundle.hpp"

int main(int argc, char** argv) {
  if (argc != 2 && !(argc == 4 && std::string(argv[2]) == "--floors")) {
    std::fprintf(stderr, "usage: %s out.db [--floors N]\n", argv[0]);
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
}
