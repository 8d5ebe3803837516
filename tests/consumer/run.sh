#!/usr/bin/env bash
# Installs reasonnavi into a temporary prefix and builds a project of its own against it, the way
# a robot's workspace would (README "Use it from your robot"; ctest package_consumer and
# package_modules, label package).
#
#   tests/consumer/run.sh BUILD WORK
#       installs the build tree BUILD (every module, as configured) into WORK.
#   tests/consumer/run.sh --modules core,cache,executor BUILD WORK
#       configures this checkout with only those modules, static, into WORK/build (and fails if
#       CGAL, libcurl, OpenSSL, yaml-cpp, nlohmann_json, CLI11 or pkg-config were looked for),
#       builds the module libraries and installs them into WORK; a selection that leaves out a
#       module's dependency (core;cache;deploy) must stop the configure naming both.
#
# Then both: move the installed prefix (the package must be relocatable), check its layout,
# configure and build tests/consumer with find_package(reasonnavi COMPONENTS executor cache),
# build the same robot_step.cpp again with pkg-config, and run both on a bundle made from
# samples/apartment by the installed `reasonnavi` (by BUILD's with --modules). A component that
# is not installed must be refused by name. Exit 0 means every step passed; WORK is recreated.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"

modules=""
if [[ "${1:-}" == "--modules" ]]; then
  modules="$2"
  shift 2
fi
if [[ $# -ne 2 ]]; then
  echo "usage: $0 [--modules m1,m2,...] BUILD WORK" >&2
  exit 2
fi
build="$(cd "$1" && pwd)"
work="$2"
rm -rf "$work"
mkdir -p "$work"
work="$(cd "$work" && pwd)"

fail() {
  echo "run.sh: $*" >&2
  exit 1
}
step() { echo "== $*"; }
# Runs a command with its output in WORK/<log>; on failure shows the log's tail and stops.
logged() {
  local log="$work/$1"
  shift
  if ! "$@" >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    fail "failed: $* (log: $log)"
  fi
}
# Fails unless the log (CMake wraps messages) says the text.
said() {
  tr -s ' \n' ' ' <"$1" | grep -qF "$2" || fail "$1 does not say \"$2\": $(tail -n 8 "$1")"
}
cxx="$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt")"
[[ -n "$cxx" ]] || fail "$build is not a configured reasonnavi build tree"

if [[ -z "$modules" ]]; then
  step "install $build into a temporary prefix"
  logged install.log cmake --install "$build" --prefix "$work/stage"
  rn="$work/prefix/bin/reasonnavi"  # The installed binary, after the move.
else
  step "configure only ${modules} (static) from $here"
  logged configure.log cmake -S "$here" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_COMPILER="$cxx" -DREASONNAVI_WERROR=ON -DBUILD_SHARED_LIBS=OFF \
    "-DREASONNAVI_MODULES=${modules//,/;}"
  searched="$(grep -E '^(CGAL_DIR|CURL_INCLUDE_DIR|OPENSSL_INCLUDE_DIR|yaml-cpp_DIR|nlohmann_json_DIR|CLI11_DIR|PKG_CONFIG_EXECUTABLE)[:=]' \
    "$work/build/CMakeCache.txt" || true)"
  [[ -z "$searched" ]] || fail "configuring ${modules} looked for packages it does not need:
$searched"
  step "a module whose dependency module is not selected stops the configure, naming both"
  if cmake -S "$here" -B "$work/bad" -G Ninja -DREASONNAVI_BUILD_TESTS=OFF \
    -DREASONNAVI_BUILD_BENCH=OFF "-DREASONNAVI_MODULES=core;cache;deploy" >"$work/bad.log" 2>&1; then
    fail "-DREASONNAVI_MODULES=core;cache;deploy configured"
  fi
  said "$work/bad.log" "module 'deploy' depends on module 'preprocess'"
  targets=()
  for m in ${modules//,/ }; do targets+=("reasonnavi_$m"); done
  step "build ${targets[*]}"
  logged build.log cmake --build "$work/build" --parallel 2 --target "${targets[@]}"
  logged install.log cmake --install "$work/build" --prefix "$work/stage"
  rn="$build/cli/reasonnavi"
fi

step "move the prefix (relocatable) and check its layout"
mv "$work/stage" "$work/prefix"
prefix="$work/prefix"
libdir="$(dirname "$(find "$prefix" -name reasonnaviConfig.cmake -path '*/cmake/reasonnavi/*')")"
libdir="${libdir%/cmake/reasonnavi}"
[[ -d "$libdir" ]] || fail "no lib*/cmake/reasonnavi/reasonnaviConfig.cmake under $prefix"
for f in "$libdir/cmake/reasonnavi/reasonnaviConfigVersion.cmake" \
  "$libdir/pkgconfig/reasonnavi.pc" "$libdir/pkgconfig/reasonnavi-executor.pc" \
  "$prefix/include/reasonnavi/core/result.hpp" "$prefix/include/reasonnavi/executor/navigator.hpp" \
  "$prefix/include/reasonnavi/cache/bundle.hpp"; do
  [[ -f "$f" ]] || fail "not installed: ${f#"$prefix"/}"
done
if [[ -z "$modules" ]]; then
  [[ -x "$prefix/bin/reasonnavi" ]] || fail "not installed: bin/reasonnavi"
  want="$(find "$here/reasoning/prompts" -name '*.txt' | wc -l)"
  got="$(find "$prefix/share/reasonnavi/prompts" -name '*.txt' 2>/dev/null | wc -l)"
  [[ "$got" -eq "$want" ]] || fail "share/reasonnavi/prompts holds $got of $want templates"
fi
if grep -rIl -e "$work" -e "$here" -e "$build" "$libdir/cmake/reasonnavi" "$libdir/pkgconfig"; then
  fail "the package files above name the source, build or install tree (not relocatable)"
fi

step "make a bundle with a cached decision: $rn preprocess, reason --model builtin:prior"
logged preprocess.log "$rn" preprocess "$here/samples/apartment/apartment.dxf" \
  --map-name apartment -o "$work/site.db"
logged reason.log "$rn" reason "$work/site.db" --goal bed --model builtin:prior --quiet

step "consumer with CMake: find_package(reasonnavi COMPONENTS executor cache)"
logged consumer-configure.log cmake -S "$here/tests/consumer" -B "$work/consumer" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
found="$(sed -n 's/^reasonnavi_DIR:PATH=//p' "$work/consumer/CMakeCache.txt")"
[[ "$found" == "$libdir/cmake/reasonnavi" ]] || fail "the consumer found reasonnavi in '$found'"
logged consumer-build.log cmake --build "$work/consumer"
"$work/consumer/robot_step" "$work/site.db" bed | tee "$work/cmake_consumer.out"

step "consumer with pkg-config: reasonnavi-executor reasonnavi-cache"
pc_flags=()
[[ -z "$modules" ]] || pc_flags+=(--static)
flags="$(PKG_CONFIG_PATH="$libdir/pkgconfig" pkg-config "${pc_flags[@]}" --cflags --libs \
  reasonnavi-executor reasonnavi-cache)" || fail "pkg-config cannot resolve reasonnavi-executor"
# shellcheck disable=SC2086  # the flags are words
logged pkgconfig-build.log "$cxx" -std=c++20 -O1 -Wall -Wextra -Werror \
  "$here/tests/consumer/robot_step.cpp" -o "$work/robot_step_pc" $flags "-Wl,-rpath,$libdir"
"$work/robot_step_pc" "$work/site.db" bed >"$work/pkgconfig_consumer.out"
cmp -s "$work/cmake_consumer.out" "$work/pkgconfig_consumer.out" ||
  fail "the pkg-config build printed something else: $(cat "$work/pkgconfig_consumer.out")"

step "a component that is not installed is refused by name"
missing=review
[[ -n "$modules" ]] || missing=nosuchmodule
mkdir -p "$work/probe"
cat >"$work/probe/CMakeLists.txt" <<EOF
cmake_minimum_required(VERSION 3.22)
project(probe LANGUAGES NONE)
find_package(reasonnavi REQUIRED COMPONENTS cache $missing)
EOF
if cmake -S "$work/probe" -B "$work/probe/build" -DCMAKE_PREFIX_PATH="$prefix" \
  >"$work/probe.log" 2>&1; then
  fail "find_package(reasonnavi COMPONENTS $missing) succeeded"
fi
said "$work/probe.log" "reasonnavi component '$missing' is not installed"
echo "package test passed (${modules:-every module})"
