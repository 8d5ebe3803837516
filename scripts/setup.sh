#!/usr/bin/env bash
# Installs what reasonnavi needs on Debian 12, idempotently: Debian packages only when missing,
# and the npm packages of the browser tests only when absent. Safe to run again and again.
#
# Usage: scripts/setup.sh [--browser] [--docs]
#   --browser also installs chromium + playwright-core; --docs installs graphviz (only
#   scripts/architecture.sh needs it).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libopencv-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev libeigen3-dev libompl-dev
  libcurl4-openssl-dev libsqlite3-dev sqlite3
  python3-onnx  # tests/data/yolo/make_models.py (the ONNX detector's test models)
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libyaml-cpp-dev libdxflib-dev libcli11-dev libcpp-httplib-dev
  clang-format clang-tidy  # the style gates (style_format, style_tidy): Debian's version 14
  clang-14 libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer and AddressSanitizer
  python3-dev python3-pybind11 pybind11-dev python3-numpy python3-pytest  # the Python module
  gdal-bin  # test only: ogrinfo checks that GDAL reads the GeoJSON exports' local CRS
  iproute2  # test only: ss reads the review server's listen backlog
)
want_browser=0
want_docs=0
for arg in "$@"; do
  case "$arg" in
    --browser) want_browser=1 ;;
    --docs) want_docs=1 ;;
    *) echo "setup.sh: unknown argument '$arg'" >&2; exit 2 ;;
  esac
done
if [[ $want_docs == 1 ]]; then packages+=(graphviz); fi
if [[ $want_browser == 1 ]]; then
  packages+=(chromium fonts-dejavu-core)
  # Node.js may come from outside Debian (its npm then conflicts with Debian's npm package).
  command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -gt 0 ]]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
else
  echo "setup: all Debian packages present"
fi

if [[ $want_browser == 1 ]]; then
  web="$here/tests/browser"
  if [[ -f "$web/package.json" && ! -d "$web/node_modules/playwright-core" ]]; then
    echo "setup: installing npm packages for the browser tests"
    (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
  fi
fi
