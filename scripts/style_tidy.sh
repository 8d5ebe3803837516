#!/usr/bin/env bash
# Tidy gate: Debian's clang-tidy 14 with the repo's .clang-tidy (naming per STYLE.md §6,
# bugprone-*, performance-*) over translation units of the project in the build's
# compile_commands.json (modules, tests, bench, samples; generated sources in the build tree are
# left out): the ones changed since a base by default, every one on request (Usage). Project
# headers are checked through the sources that include them (HeaderFilterRegex); a header
# finding is reported once. Exit 0: no finding; 1: findings (listed,
# then counted per check and per file); 2: clang-tidy 14 or compile_commands.json missing.
#
# Usage: scripts/style_tidy.sh [-p BUILD_DIR] [-j JOBS] [FILE...]
#   no FILE: the units changed since a base (see tidy_base; REASONNAVI_TIDY_BASE=<ref> picks
#   it), or the whole tree with REASONNAVI_TIDY_SCOPE=all (about 20 CPU-minutes: too slow for
#   every CI run on 2 cores). Run by the ctest test `style_tidy`, label style.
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

# Every project translation unit; CMake writes one `"file": "<absolute path>"` line per entry.
mapfile -t all_units < <(sed -n 's/^ *"file": "\(.*\)",\{0,1\}$/\1/p' \
  "$build/compile_commands.json" | grep "^$here/" | grep -v "^$build/" | sort -u)

# The base that "changed" is measured from: $REASONNAVI_TIDY_BASE, else the merge base with
# main (origin/main) when HEAD is not on it, else HEAD's first parent: on CI's fresh clone of
# main that is the last commit, and for a merge commit everything the merged branch changed.
# Empty (no git, a shallow clone without the parent): the whole tree.
tidy_base() {
  git rev-parse --is-inside-work-tree >/dev/null 2>&1 || return 0
  local ref
  for ref in "${REASONNAVI_TIDY_BASE:-}" origin/main main; do
    [[ -n "$ref" ]] || continue
    local base
    base="$(git merge-base "$ref" HEAD 2>/dev/null)" || continue
    if [[ -n "${REASONNAVI_TIDY_BASE:-}" || "$base" != "$(git rev-parse HEAD)" ]]; then
      echo "$base"
      return 0
    fi
  done
  git rev-parse --verify -q HEAD^1 || true
}

# Units to check for the changed files: changed sources, and every unit whose own text
# includes a changed header by name (headers are checked through the units that include them).
changed_units() {
  local base="$1" f unit
  mapfile -t changed < <({ git diff --name-only "$base" -- ; git ls-files --others --exclude-standard; } |
    grep -E '\.(cpp|hpp|h)$' | sort -u)
  for f in "${changed[@]}"; do
    [[ -f "$f" ]] || continue
    case "$f" in
      *.cpp) printf '%s\n' "$here/$f" ;;
      *) for unit in "${all_units[@]}"; do
           grep -qE "#include [<\"]([^>\"]*/)?$(basename "$f")[>\"]" "$unit" && printf '%s\n' "$unit"
         done ;;
    esac
  done | sort -u | grep -Fx -f <(printf '%s\n' "${all_units[@]}") || true
}

scope="all"
if [[ $# -gt 0 ]]; then
  files=("$@")
  scope="given"
elif [[ "${REASONNAVI_TIDY_SCOPE:-changed}" == "all" ]]; then
  files=("${all_units[@]}")
else
  base="$(tidy_base)"
  if [[ -z "$base" ]]; then
    files=("${all_units[@]}")
  else
    if git diff --name-only "$base" -- | grep -qxE '\.clang-tidy|scripts/style_tidy\.sh'; then
      files=("${all_units[@]}")  # the rules changed: everything is checked again
    else
      mapfile -t files < <(changed_units "$base")
    fi
    scope="changed since $(git rev-parse --short "$base")"
    if [[ ${#files[@]} -eq 0 ]]; then
      echo "style_tidy: no C++ file changed since $(git rev-parse --short "$base"); nothing to check"
      exit 0
    fi
  fi
fi
if [[ ${#files[@]} -eq 0 ]]; then
  echo "style_tidy: no translation units to check" >&2
  exit 2
fi
echo "style_tidy: ${#files[@]} translation units ($scope)"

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
