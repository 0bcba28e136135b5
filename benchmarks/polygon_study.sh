#!/usr/bin/env bash
# Quality of polygon matching on simulated homes: cluttered and sparse levels, max depth
# 0.5 / 0.7 / 1.0 m. Prints a Markdown table (the one in docs/benchmarks.md).
# Usage: benchmarks/polygon_study.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
build=${1:-build}
work=${2:-$(mktemp -d)}
voxmatch="$build/bin/voxmatch"
echo "| clutter | max depth (m) | pairs | precision | recall | reachable recall | F1 | macro precision | macro recall | B-cubed F1 | AP |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for clutter in cluttered sparse; do
  "$voxmatch" simulate --preset demo --homes 5 --clutter "$clutter" --no-plot --force \
    --out "$work/$clutter" > /dev/null
  for depth in 0.5 0.7 1.0; do
    "$voxmatch" mine "$work/$clutter" --method polygon --max-depth "$depth" --force \
      --out "$work/$clutter-mined-$depth" > /dev/null
    "$voxmatch" evaluate "$work/$clutter" --pairs "$work/$clutter-mined-$depth/pairs.csv" \
      --max-depth "$depth" --csv > "$work/$clutter-eval-$depth.csv"
    awk -F, -v c="$clutter" -v d="$depth" '
      {v[$1] = $2}
      END {printf "| %s | %s | %d | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |\n",
           c, d, v["pairs"], v["precision"], v["recall"], v["reachable_recall"], v["f1"],
           v["macro_precision"], v["macro_recall"], v["bcubed_f1"], v["average_precision"]}' \
      "$work/$clutter-eval-$depth.csv"
  done
done
