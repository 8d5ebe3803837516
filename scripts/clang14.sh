# Sourced by the style gates. clang14 TOOL OVERRIDE: prints the path of Debian's TOOL 14
# (clang-format, clang-tidy), or OVERRIDE if set; exits 2 with a message if there is none, since
# other versions format and check differently.
clang14() {
  local tool="$1" path="${2:-}"
  [[ -n "$path" ]] || path="$(command -v "$tool-14" || command -v "$tool" || true)"
  if [[ -z "$path" ]] || ! "$path" --version | grep -q "version 14\."; then
    echo "$tool 14 not found (scripts/setup.sh installs Debian's $tool)" >&2
    exit 2
  fi
  printf '%s\n' "$path"
}
