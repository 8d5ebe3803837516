#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang++-14 (AddressSanitizer, libFuzzer
# coverage) in a build directory of their own, and runs each for SECONDS (default 25) over its
# seed corpus in tests/fuzz/<target>/. New inputs go to <build>/corpus/<target> (the seeds in
# the repository are not touched); a crash, leak or timeout leaves its input in <build>/crashes
# and makes the script fail. Prints the executions of each target.
#
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
#   REASONNAVI_FUZZ_BUILD_DIR  build directory (default build-fuzz)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

seconds="${1:-25}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || (( seconds < 1 )); then
  echo "fuzz.sh: SECONDS must be a whole number >= 1, got '$seconds'" >&2
  exit 2
fi
shift || true
targets=("$@")
if (( ${#targets[@]} == 0 )); then
  targets=(fuzz_image fuzz_ros_yaml fuzz_dxf fuzz_scene fuzz_answer fuzz_review_body)
fi
build="${REASONNAVI_FUZZ_BUILD_DIR:-build-fuzz}"
command -v clang++-14 >/dev/null || { echo "fuzz.sh: clang++-14 missing (scripts/setup.sh)" >&2; exit 2; }

mkdir -p "$build"
# Only the modules the targets need, static, without tests or benchmarks.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-14 \
  -DREASONNAVI_FUZZ=ON -DREASONNAVI_BUILD_TESTS=OFF -DREASONNAVI_BUILD_BENCH=OFF \
  -DBUILD_SHARED_LIBS=OFF "-DREASONNAVI_MODULES=core;preprocess;cache;reasoning;sim;review" \
  >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
start=$SECONDS
if ! cmake --build "$build" --target "${targets[@]}" >"$build/build.log" 2>&1; then
  grep -B2 -A10 'error' "$build/build.log" | head -80
  echo "fuzz.sh: build failed, see $build/build.log" >&2
  exit 1
fi
echo "fuzz.sh: built ${#targets[@]} targets in $((SECONDS - start)) s"

mkdir -p "$build/crashes"
failed=0
printf '%-18s %8s %12s %10s %8s  %s\n' target seconds executions exec/s corpus result
for target in "${targets[@]}"; do
  corpus="$build/corpus/$target"
  mkdir -p "$corpus"
  log="$build/$target.log"
  status=0
  # detect_leaks: every parser must free what it allocates; -timeout: one input over 10 s is
  # a hang; -rss_limit_mb: one over 2 GB a memory bomb.
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" "$build/tests/fuzz/$target" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/crashes/$target-" "$corpus" "tests/fuzz/$target" \
    >"$log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  units=$(find "$corpus" -type f | wc -l)
  result=ok
  if (( status != 0 )); then
    result="FAILED (exit $status, see $log)"
    failed=1
  fi
  printf '%-18s %8s %12s %10s %8s  %s\n' "$target" "$seconds" "${execs:-?}" "${rate:-?}" \
    "$units" "$result"
done
if (( failed )); then
  for log in "$build"/*.log; do
    grep -q -E 'ERROR: (AddressSanitizer|libFuzzer|LeakSanitizer)' "$log" 2>/dev/null || continue
    echo "== $log"
    grep -A30 -E 'ERROR: (AddressSanitizer|libFuzzer|LeakSanitizer)' "$log" | head -40
  done
  exit 1
fi
