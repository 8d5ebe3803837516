#!/usr/bin/env bash
# The main job on the bundled sample apartment, with the embedded defaults and no network:
#   1. preprocess the CAD drawing into a site bundle (rooms, room graph, nodes, MLLM renders),
#   2. inspect and export it (rooms PNG, GeoJSON, nodes CSV, renders),
#   3. reason about the sample's goals with the network-free baseline `builtin:prior`,
#   4. navigate to them in the evaluation world and write a report with trajectory PNGs.
# Everything lands in out/demo/ (override with REASONNAVI_DEMO_OUT).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

bash scripts/setup.sh
build="${REASONNAVI_BUILD_DIR:-build}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --parallel "$(nproc)" --target reasonnavi
rn="$build/cli/reasonnavi"
out="${REASONNAVI_DEMO_OUT:-out/demo}"
rm -rf "$out"
mkdir -p "$out"
sample=samples/apartment

echo "== 1. preprocess $sample/apartment.dxf"
"$rn" preprocess "$sample/apartment.dxf" --map-name apartment -o "$out/site.db"

echo "== 2. inspect and export"
"$rn" inspect "$out/site.db"
"$rn" export "$out/site.db" --rooms-png "$out/rooms.png" --geojson "$out/site.geojson" \
  --nodes-csv "$out/nodes.csv" --renders "$out/renders"

echo "== 3. reason about the goals with builtin:prior (no network; a baseline, not an MLLM)"
"$rn" reason "$out/site.db" --goal bed --goal toilet --goal tv --goal couch --goal chair \
  --model builtin:prior --quiet
"$rn" decisions "$out/site.db"
echo "   (the same with a real model: export OPENAI_API_KEY=...; $rn reason $out/site.db --goal bed --model openai/gpt-4o)"

echo "== 4. navigate to each cached waypoint in the evaluation world ($sample/scene.json)"
for goal in bed toilet tv couch chair; do
  "$rn" navigate "$out/site.db" --goal "$goal" --scene "$sample/scene.json" --out "$out/navigate/$goal" \
    || echo "   (navigate $goal exited with $?)"
done

echo "== 5. report: the scene's episodes with the reasonnavi agent (builtin:prior) and oracle-path"
"$rn" eval --scenes "$sample" --task objnav --episodes 5 --agent reasonnavi --reasoner builtin:prior \
  --jobs "$(nproc)" --out "$out/eval_reasonnavi"
"$rn" eval --scenes "$sample" --task objnav --episodes 5 --agent oracle-path \
  --jobs "$(nproc)" --out "$out/eval_oracle_path"

echo
echo "Done. In $out/:"
echo "  renders/overview.png, renders/room_*_nodes.png   what an MLLM is shown"
echo "  rooms.png, site.geojson, nodes.csv               exports (16-bit room ids, GeoJSON in metres)"
echo "  navigate/<goal>/trajectory.png                   one episode per goal"
echo "  eval_*/results.md, summary.json, trajectories/   the report"
