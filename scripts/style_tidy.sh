#!/usr/bin/env bash
# Tidy gate: Debian's clang-tidy 14 with the repo's .clang-tidy (naming per STYLE.md §6,
# bugprone-*, performance-*) over every translation unit of the project in the build's
# compile_commands.json (modules, tests, bench, samples; generated sources in the build tree are
# left out). Project headers are checked through the sources that include them
# (HeaderFilterRegex); a header finding is reported once. Exit 0: no finding; 1: findings (listed,
# then counted per check and per file); 2: clang-tidy 14 or compile_commands.json missing.
#
# Usage: scripts/style_tidy.sh [-p BUILD_DIR] [-j JOBS] [FILE...]
#   (no FILE: the whole tree; run by the ctest test `style_tidy`, label style)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

build="${REASONNAVI_BUILD_DIR:-build}"
jobs="$(nproc)"
while getopts "p:j:" opt; do
  case "$opt" in
    p) build="$OPTARG" ;;
    j) jobs="$OPTARG" ;;
    *) echo "usage: $0 [-p BUILD_DIR] [-j JOBS] [FILE...]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))

source "$here/scripts/clang14.sh"
tidy="$(clang14 clang-tidy "${CLANG_TIDY:-}")"
build="$(cd "$build" 2>/dev/null && pwd)" || build=""
if [[ -z "$build" || ! -f "$build/compile_commands.json" ]]; then
  echo "style_tidy: no compile_commands.json; configure first (cmake -S . -B build ...)" >&2
  exit 2
fi

if [[ $# -gt 0 ]]; then
  files=("$@")
else
  # CMake writes one `"file": "<absolute path>"` line per entry.
  mapfile -t files < <(sed -n 's/^ *"file": "\(.*\)",\{0,1\}$/\1/p' "$build/compile_commands.json" |
    grep "^$here/" | grep -v "^$build/" | sort -u)
fi
if [[ ${#files[@]} -eq 0 ]]; then
  echo "style_tidy: no translation units to check" >&2
  exit 2
fi

log="$(mktemp)"
trap 'rm -f "$log"' EXIT
start=$SECONDS
status=0
# clang-tidy prints its "N warnings generated" noise on stderr; findings go to stdout. `-w`
# silences compiler warnings (g++ -Werror is the warning gate; clang's -Wconversion adds sign
# conversions the project does not enforce); the checks of .clang-tidy are not affected.
printf '%s\0' "${files[@]}" |
  xargs -0 -r -n 1 -P "$jobs" "$tidy" -p "$build" --quiet --extra-arg=-w >"$log" 2>/dev/null ||
  status=$?
elapsed=$((SECONDS - start))

# One line per distinct finding: "<file>:<line>:<col>: <check>" (a header is seen once per TU).
findings="$(sed -n 's/^\(\/[^:]*:[0-9]*:[0-9]*\): \(error\|warning\): .* \[\([^],]*\).*\]$/\1: \3/p' \
  "$log" | sed "s|^$here/||" | sort -u)"
if [[ $status -ne 0 || -n "$findings" ]]; then
  # The full diagnostics, each distinct one once (the first time it was printed).
  awk '/^\/[^:]*:[0-9]+:[0-9]+: (error|warning): / { key = $1; show = !(key in seen); seen[key] = 1 }
       show' "$log" | sed "s|^$here/||"
  count="$(printf '%s\n' "$findings" | grep -c . || true)"
  echo
  echo "style_tidy: $count findings in ${#files[@]} translation units (${elapsed} s). Per check:"
  printf '%s\n' "$findings" | sed 's/.*: //' | sort | uniq -c | sort -rn
  echo "Per file:"
  printf '%s\n' "$findings" | sed 's/:.*//' | sort | uniq -c | sort -rn
  [[ "$count" -eq 0 ]] && echo "(clang-tidy failed without a finding: see the diagnostics above)"
  exit 1
fi
echo "style_tidy: ${#files[@]} translation units clean (${elapsed} s, $("$tidy" --version |
  grep -o 'version [0-9.]*'))"
