#!/usr/bin/env bash
# Quality of the miners on simulated homes: cluttered and sparse levels, max depth
# 0.5 / 0.7 / 1.0 m, each miner with its default options. Prints a Markdown table (the one in
# docs/benchmarks.md).
# Usage: benchmarks/miner_study.sh [BUILD_DIR] [WORK_DIR] [METHODS]   (METHODS: "polygon voxel")
set -euo pipefail
build=${1:-build}
work=${2:-$(mktemp -d)}
methods=${3:-polygon voxel}
voxmatch="$build/bin/voxmatch"
echo "| method | clutter | max depth (m) | pairs | precision | recall | reachable recall | F1 | macro precision | macro recall | B-cubed F1 | AP |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for clutter in cluttered sparse; do
  "$voxmatch" simulate --preset demo --homes 5 --clutter "$clutter" --no-plot --force \
    --out "$work/$clutter" > /dev/null
  for method in $methods; do
    for depth in 0.5 0.7 1.0; do
      mined="$work/$clutter-$method-$depth"
      "$voxmatch" mine "$work/$clutter" --method "$method" --max-depth "$depth" --force \
        --out "$mined" > /dev/null
      "$voxmatch" evaluate "$work/$clutter" --pairs "$mined/pairs.csv" --max-depth "$depth" \
        --csv > "$mined.csv"
      awk -F, -v m="$method" -v c="$clutter" -v d="$depth" '
        {v[$1] = $2}
        END {printf "| %s | %s | %s | %d | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |\n",
             m, c, d, v["pairs"], v["precision"], v["recall"], v["reachable_recall"], v["f1"],
             v["macro_precision"], v["macro_recall"], v["bcubed_f1"], v["average_precision"]}' \
        "$mined.csv"
    done
  done
done
