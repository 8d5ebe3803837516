#!/usr/bin/env bash
# Regenerates docs/architecture.svg and docs/architecture.png: the module graph as CMake sees it
# (`cmake --graphviz`), reduced to the reasonnavi modules, the links between them (solid) and the
# third-party libraries each module links PRIVATE (dashed). The module list is read from
# cmake/ReasonnaviOptions.cmake (REASONNAVI_ALLOWED_DEPS_<module>), so a new module appears once
# it is declared there and added to the build. Needs graphviz (`dot`); not part of CI.
#
# Usage: scripts/architecture.sh [build-dir]     (default: $REASONNAVI_BUILD_DIR or build)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build="${1:-${REASONNAVI_BUILD_DIR:-build}}"

if ! command -v dot >/dev/null 2>&1; then
  echo "architecture.sh: graphviz 'dot' is missing (scripts/setup.sh --docs installs it)" >&2
  exit 1
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# Reconfigures the build directory (same options as scripts/test.sh) and writes the graph.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DREASONNAVI_WERROR=ON \
  --graphviz="$tmp/cmake.dot" >/dev/null

modules="$(sed -n 's/^set(REASONNAVI_ALLOWED_DEPS_\([a-z_]*\).*/\1/p' cmake/ReasonnaviOptions.cmake |
  tr '\n' ' ')"

# CMake writes one edge per line with a trailing comment naming both ends:
#   "node5" -> "node6" [ style = dotted ] // reasonnavi_cache -> SQLite::SQLite3
# (dotted = PRIVATE). Keep edges that start at a module library, name third-party targets by
# their library, and drop the executables, test targets and system threads.
# Output lines carry a sort key (section, sequence) so that the file, and the drawing, do not
# depend on awk's hash order.
awk -v modules="$modules" '
  function third_party(name) {
    if (name ~ /^opencv_/) return "OpenCV";
    if (name ~ /libompl\.so$/) return "OMPL";
    if (name ~ /libboost_/) return "Boost (via OMPL)";
    if (name == "PkgConfig::DXFLIB") return "dxflib";
    if (name == "PkgConfig::HTTPLIB") return "cpp-httplib";
    if (name == "CURL::libcurl") return "libcurl";
    if (name == "SQLite::SQLite3") return "SQLite3";
    if (name == "Threads::Threads") return "";
    sub(/::.*/, "", name);
    return name;
  }
  function out(section, text) { printf "%02d\t%04d\t%s\n", section, ++seq, text; }
  function item(section, text) { printf "%02d\t0000\t%s\n", section, text; }
  BEGIN {
    n = split(modules, list, " ");
    for (i = 1; i <= n; i++) is_module["reasonnavi_" list[i]] = list[i];
  }
  /->/ && /\/\// {
    comment = $0; sub(/.*\/\/ /, "", comment);
    split(comment, ends, " -> ");
    from = ends[1]; to = ends[2];
    if (!(from in is_module)) next;
    present[is_module[from]] = 1;
    if (to in is_module) {
      present[is_module[to]] = 1;
      edges[is_module[from] " -> " is_module[to]] = 1;
    } else if ((lib = third_party(to)) != "") {
      libs[lib] = 1;
      private[is_module[from] " -> \"" lib "\""] = 1;
    }
  }
  END {
    out(0, "digraph reasonnavi {");
    out(0, "  rankdir = TB; nodesep = 0.3; ranksep = 0.6; fontname = \"Helvetica\";");
    out(0, "  label = \"reasonnavi modules (cmake --graphviz): solid = module links, dashed = private third-party\";");
    out(0, "  labelloc = t; fontsize = 16;");
    out(0, "  node [ fontname = \"Helvetica\", fontsize = 14 ];");
    out(0, "  edge [ arrowsize = 0.7 ];");
    out(1, "  node [ shape = box, style = \"rounded,filled\", fillcolor = \"#cfe2f3\" ];");
    for (m in present) item(2, "  " m ";");
    for (e in edges) item(3, "  " e ";");
    out(4, "  subgraph third_party {");
    out(4, "    rank = sink;");
    out(4, "    node [ shape = box, style = \"filled\", fillcolor = \"#eeeeee\", fontsize = 12 ];");
    for (l in libs) item(5, "    \"" l "\";");
    out(6, "  }");
    for (p in private) item(7, "  " p " [ style = dashed, color = \"#888888\" ];");
    out(8, "}");
  }
' "$tmp/cmake.dot" | LC_ALL=C sort -t "$(printf '\t')" -k1,1 -k2,2 -k3 | cut -f3- >"$tmp/modules.dot"

dot -Tsvg "$tmp/modules.dot" -o docs/architecture.svg
dot -Tpng -Gdpi=96 "$tmp/modules.dot" -o docs/architecture.png
echo "architecture: wrote docs/architecture.svg and docs/architecture.png ($(
  grep -c -- ' -> ' "$tmp/modules.dot") edges; modules: $modules)"
