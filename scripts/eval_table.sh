#!/usr/bin/env bash
# The three-task results table (Table 1 layout) on generated houses, through the CLI only:
# ObjectNav / ImageNav / TextNav SR and SPL for oracle-path and the reasonnavi agent with the
# oracle, noisy:0.6 and builtin:prior reasoners, builtin:prior with and without plan labels.
#
#   scripts/eval_table.sh [--houses 5] [--rooms 7] [--seed 11] [--episodes 40] [--jobs 2]
#                         [--out eval_table] [--bin build/cli/reasonnavi] [--trajectories]
#
# Houses: seeds SEED..SEED+HOUSES-1, each generated three times with identical layout, objects
# and episodes (same seed, same folder name), differing only in the text on plan.png/plan.dxf:
#   OUT/scenes/mix/      labels cycle none, names, all by seed (the benchmark set)
#   OUT/scenes/labels/   labels alternate names, all
#   OUT/scenes/none/     no text on the plans
# oracle-path, oracle and noisy:0.6 (ground truth: the plan's text does not matter to them) and
# builtin:prior run on mix; builtin:prior also on labels and on none. builtin:prior reasons on
# the site preprocessed from each scene's plan.dxf (no scene.json ground truth).
# Writes OUT/runs/<row>/ (one eval output folder per row, the three tasks in it),
# OUT/table.md and OUT/table_vs_length.png.
set -euo pipefail

houses=5 rooms=7 seed=11 episodes=40 jobs=2 out=eval_table bin=build/cli/reasonnavi traj=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --houses) houses=$2; shift 2 ;;
    --rooms) rooms=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --episodes) episodes=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --trajectories) traj=1; shift ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "eval_table.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for n in "$houses" "$rooms" "$seed" "$episodes" "$jobs"; do
  [[ "$n" =~ ^[0-9]+$ ]] || { echo "eval_table.sh: '$n' is not a whole number" >&2; exit 2; }
done
[[ -x "$bin" ]] || { echo "eval_table.sh: $bin is not an executable (build the reasonnavi target or pass --bin)" >&2; exit 2; }

mix_labels=(none names all)
set_labels=(names all)
rm -rf "$out/scenes" "$out/runs"
for ((i = 0; i < houses; i++)); do
  s=$((seed + i))
  name=$(printf 'house_%03d' "$s")
  "$bin" scene generate --seed "$s" --rooms "$rooms" --labels "${mix_labels[$((i % 3))]}" \
    -o "$out/scenes/mix/$name" >/dev/null
  "$bin" scene generate --seed "$s" --rooms "$rooms" --labels "${set_labels[$((i % 2))]}" \
    -o "$out/scenes/labels/$name" >/dev/null
  "$bin" scene generate --seed "$s" --rooms "$rooms" --labels none \
    -o "$out/scenes/none/$name" >/dev/null
done

extra=()
[[ $traj == 1 ]] || extra+=(--no-trajectories)
runs=()
# run ROW SCENE_SET AGENT_ARGS...: the three tasks of one table row.
run() {
  local row=$1 set=$2
  shift 2
  runs+=("$out/runs/$row")
  for task in objnav imgnav textnav; do
    echo "eval_table.sh: $row $task" >&2
    "$bin" eval --scenes "$out/scenes/$set" --task "$task" --episodes "$episodes" --jobs "$jobs" \
      --out "$out/runs/$row" -q "${extra[@]}" "$@" | head -1
  done
}
run oracle-path mix --agent oracle-path
run oracle mix --agent reasonnavi --reasoner oracle
run noisy-0.6 mix --agent reasonnavi --reasoner noisy:0.6
run prior-mix mix --agent reasonnavi --reasoner builtin:prior
run prior-labels labels --agent reasonnavi --reasoner builtin:prior
run prior-none none --agent reasonnavi --reasoner builtin:prior
"$bin" eval --table "$out/table.md" "${runs[@]}"
cat "$out/table.md"
