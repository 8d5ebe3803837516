#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs what is missing, builds with
# warnings as errors, runs every test (unit, integration, browser). Exit code 0 means all passed.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

bash scripts/setup.sh --browser
build="${REASONNAVI_BUILD_DIR:-build}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DREASONNAVI_WERROR=ON >/dev/null
cmake --build "$build" --parallel "$(nproc)"

# Tests that need ../shared/data skip with a message when it is absent; in CI they fail instead.
if [[ "${CI:-}" == "true" ]]; then export REASONNAVI_REQUIRE_DATA=1; fi
ctest --test-dir "$build" --output-on-failure --parallel "$(nproc)" --timeout 1200

# The parsers of user files under libFuzzer (clang build of their modules in build-fuzz/): a
# short fixed-time run per target for the CI budget (longer runs: scripts/fuzz.sh 600).
bash scripts/fuzz.sh "${REASONNAVI_FUZZ_SECONDS:-10}"
