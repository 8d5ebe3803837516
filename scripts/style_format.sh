#!/usr/bin/env bash
# Format gate: every C++ source and header of the project (modules, tests, bench, samples) must
# be formatted as the repo's .clang-format says, with Debian's clang-format 14 (other versions
# format differently). Exit 0: all formatted; 1: the files that are not, with clang-format's
# first diagnostics; 2: clang-format 14 missing. Fix with: clang-format -i <file>...
#
# Usage: scripts/style_format.sh            (run by the ctest test `style_format`, label style)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

source "$here/scripts/clang14.sh"
format="$(clang14 clang-format "${CLANG_FORMAT:-}")"

# Tracked files when this is a git checkout (nothing generated or vendored), else a find.
dirs=(core preprocess cache reasoning executor sim review deploy cli bench tests samples)
existing=()
for d in "${dirs[@]}"; do [[ -d "$d" ]] && existing+=("$d"); done
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard -- "${existing[@]}" |
    grep -E '\.(cpp|hpp|h|cc)$' | grep -v '/node_modules/' | sort -u)
else
  mapfile -t files < <(find "${existing[@]}" -path '*/node_modules' -prune -o \
    -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' \) -print | sort)
fi
existing_files=()
for f in "${files[@]}"; do [[ -f "$f" ]] && existing_files+=("$f"); done  # git lists deletions
files=("${existing_files[@]}")

# One clang-format process per batch of files; each unformatted spot is reported as
# "<file>:<line>:<col>: error: code should be clang-formatted".
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
printf '%s\0' "${files[@]}" | xargs -0 -r "$format" --dry-run -Werror 2>"$log" || status=$?
mapfile -t bad < <(sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' \
  "$log" | sort -u)
if [[ $status -ne 0 || ${#bad[@]} -gt 0 ]]; then
  head -n 40 "$log" >&2
  echo "style_format: ${#bad[@]} of ${#files[@]} files are not clang-format 14 clean:" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "fix: clang-format -i <file>... (clang-format 14)" >&2
  exit 1
fi
echo "style_format: ${#files[@]} files clean ($("$format" --version | head -n 1))"
