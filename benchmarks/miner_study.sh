#!/usr/bin/env bash
# Quality of the miners on simulated homes: cluttered and sparse levels, ten demo homes each
# (seed 101: not the homes the defaults were chosen on, seed 1), max depth 0.5 / 0.7 / 1.0 m. Each
# miner runs with its default options; five variants of the voxel miner show what its parts
# add (no position factor, at the threshold homes_cv.sh's second stage chose without it, 0.009;
# no position factor and no completion, at its first stage's 0.0075; carving on; the score on
# shared voxels alone, without the agreement factors or completion, at its own threshold 0.3;
# no floor-contact bound). Prints a Markdown table (the one in
# docs/benchmarks.md). "R@P.95" is the recall of the best score threshold whose precision
# reaches 0.95 (0 when none does).
# Usage: benchmarks/miner_study.sh [BUILD_DIR] [WORK_DIR] [DEPTHS]   (DEPTHS: "0.5 0.7 1.0")
set -euo pipefail
build=${1:-build}
work=${2:-$(mktemp -d)}
depths=${3:-0.5 0.7 1.0}
voxmatch="$build/bin/voxmatch"
declare -A variants=(
  [polygon]="--method polygon"
  [voxel]="--method voxel --no-maps"
  [voxel-no-position]="--method voxel --no-maps --position-agreement-sigma 0 --min-score 0.009"
  [voxel-no-completion]="--method voxel --no-maps --position-agreement-sigma 0 --completion-weight 0 --min-score 0.0075"
  [voxel-carve]="--method voxel --no-maps --carve"
  [voxel-no-agreement]="--method voxel --no-maps --height-agreement-power 0 --label-mismatch-factor 1 --frame-exclusivity-power 0 --neighbourhood-agreement-power 0 --position-agreement-sigma 0 --completion-weight 0 --min-score 0.3"
  [voxel-no-contact]="--method voxel --no-maps --no-contact"
)
order=(polygon voxel voxel-no-position voxel-no-completion voxel-carve voxel-no-agreement voxel-no-contact)
echo "| method | clutter | max depth (m) | pairs | precision | recall | R@P.95 | reachable recall | macro precision | B-cubed F1 | AP |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for clutter in cluttered sparse; do
  "$voxmatch" simulate --preset demo --homes 10 --seed 101 --clutter "$clutter" \
    --no-plot --force --out "$work/$clutter" > /dev/null
  for depth in $depths; do
    for variant in "${order[@]}"; do
      mined="$work/$clutter-$variant-$depth"
      # shellcheck disable=SC2086
      "$voxmatch" mine "$work/$clutter" ${variants[$variant]} --max-depth "$depth" --force \
        --out "$mined" > /dev/null
      "$voxmatch" evaluate "$work/$clutter" --pairs "$mined/pairs.csv" --max-depth "$depth" \
        --csv > "$mined.csv"
      awk -F, -v m="$variant" -v c="$clutter" -v d="$depth" '
        {v[$1] = $2}
        END {printf "| %s | %s | %s | %d | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |\n",
             m, c, d, v["pairs"], v["precision"], v["recall"], v["recall_at_precision"],
             v["reachable_recall"], v["macro_precision"], v["bcubed_f1"], v["average_precision"]}' \
        "$mined.csv"
    done
  done
done
