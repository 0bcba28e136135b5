#!/usr/bin/env bash
# Held-out figures of the voxel miner's home defaults (docs/benchmarks.md): the scoring settings
# are chosen on twenty cluttered demo-sized homes of seed 1 and reported on ten homes of each of
# seeds 101, 202, 303, 404 and 505 at both clutter levels, at the paper's 0.7 m, beside polygon
# matching (its defaults).
#
# The grid, in two stages: first carving on or off, contact_margin_m, height_agreement_power,
# label_mismatch_factor, frame_exclusivity_power and neighbourhood_agreement_power without
# completion; then completion_weight 0.03 / 0.1 / 0.3 / 1 on top of the best of those. Each
# setting is mined once with min_score 0; its operating point is the score threshold of highest
# recall whose precision on seed 1 reaches 0.95 (from evaluate's precision-recall curve),
# rounded up to two significant digits. The setting with the highest recall there is chosen,
# with that threshold as its min_score (a completion weight only when it beats the first
# stage's best). The held-out homes are mined with the chosen setting, with the first stage's
# best alone (no completion, its own threshold), and with the chosen setting plus tracks (gap
# 10, support 0.5). About 10 minutes on 2 cores.
#
# Usage: benchmarks/homes_cv.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=${2:-$(mktemp -d)}
voxmatch="$build/bin/voxmatch"
mkdir -p "$work"
work=$(cd "$work" && pwd)
depth=0.7
seeds=(101 202 303 404 505)
tracks="--track --track-max-frame-gap 10 --track-support 0.5"
grid=()
for carve in --carve --no-carve; do
  for margin in 0.05 0.1 0.15; do
    for power in 0 4; do
      for label in 1 0.1; do
        for exclusivity in 0 4; do
          for neighbourhood in 0 2; do
            grid+=("$carve --contact-margin $margin --height-agreement-power $power --label-mismatch-factor $label --frame-exclusivity-power $exclusivity --neighbourhood-agreement-power $neighbourhood --completion-weight 0")
          done
        done
      done
    done
  done
done
simulate() {  # seed, clutter[, homes]
  local data="$work/homes-$1-$2"
  [ -d "$data" ] || "$voxmatch" simulate --homes "${3:-10}" --seed "$1" --clutter "$2" --no-plot \
    --out "$data" --force > /dev/null 2>&1
  echo "$data"
}
score() {  # dataset, run folder: precision recall recall_at_precision average_precision
  "$voxmatch" evaluate "$1" --pairs "$2/pairs.csv" --max-depth "$depth" --csv |
    awk -F, '{v[$1] = $2} END {printf "%.3f %.3f %.3f %.3f\n", v["precision"], v["recall"],
              v["recall_at_precision"], v["average_precision"]}'
}
operating_point() {  # dataset, run folder: threshold (rounded up to 2 digits) and its recall
  "$voxmatch" evaluate "$1" --pairs "$2/pairs.csv" --max-depth "$depth" --json |
    python3 -c '
import json, math, sys
curve = json.load(sys.stdin)["pr_curve"]
best = max((p for p in curve if p["precision"] >= 0.95), key=lambda p: p["recall"], default=None)
if best is None:
    print("1.00 0.000")
else:
    t = best["threshold"]
    step = 10.0 ** (math.floor(math.log10(t)) - 1) if t > 0 else 1.0
    print("%.2g %.3f" % (math.ceil(t / step - 1e-9) * step, best["recall"]))'
}
train=$(simulate 1 cluttered 20)
best=-1
best_recall=-1
best_threshold=""
: > "$work/grid.log"
for i in "${!grid[@]}"; do
  # shellcheck disable=SC2086
  "$voxmatch" mine "$train" --method voxel ${grid[$i]} --min-score 0 --no-maps \
    --out "$work/run-$i" --force > /dev/null 2>&1
  read -r threshold recall < <(operating_point "$train" "$work/run-$i")
  echo "seed 1 setting $i (${grid[$i]}): threshold $threshold, recall $recall at precision 0.95" \
    >> "$work/grid.log"
  if awk -v r="$recall" -v b="$best_recall" 'BEGIN {exit !(r > b)}'; then
    best=$i
    best_recall=$recall
    best_threshold=$threshold
  fi
  rm -rf "$work/run-$i"
done
factors="${grid[$best]} --min-score $best_threshold"
factors_recall=$best_recall
# Second stage: completion on top of the first stage's best.
base=${grid[$best]% --completion-weight 0}
chosen=$factors
for weight in 0.03 0.1 0.3 1; do
  # shellcheck disable=SC2086
  "$voxmatch" mine "$train" --method voxel $base --completion-weight $weight --min-score 0 \
    --no-maps --out "$work/run-completion" --force > /dev/null 2>&1
  read -r threshold recall < <(operating_point "$train" "$work/run-completion")
  echo "seed 1 completion $weight ($base): threshold $threshold, recall $recall at precision 0.95" \
    >> "$work/grid.log"
  if awk -v r="$recall" -v b="$best_recall" 'BEGIN {exit !(r > b)}'; then
    best_recall=$recall
    chosen="$base --completion-weight $weight --min-score $threshold"
  fi
  rm -rf "$work/run-completion"
done
echo "First stage's best on seed 1 (cluttered): \`$factors\` (recall $factors_recall at precision 0.95 there)"
echo "Chosen on seed 1 (cluttered): \`$chosen\` (recall $best_recall at precision 0.95 there)"
echo
echo "| seed | clutter | polygon P / R | polygon R@P0.95 | first stage P / R | chosen voxel P / R | chosen R@P0.95 | chosen + tracks P / R |"
echo "|---:|---|---|---:|---|---|---:|---|"
for seed in "${seeds[@]}"; do
  for clutter in cluttered sparse; do
    data=$(simulate "$seed" "$clutter")
    out="$work/test-$seed-$clutter"
    "$voxmatch" mine "$data" --method polygon --out "$out-polygon" --force > /dev/null 2>&1
    # shellcheck disable=SC2086
    "$voxmatch" mine "$data" --method voxel $factors --no-track --no-maps --out "$out-factors" \
      --force > /dev/null 2>&1
    # shellcheck disable=SC2086
    "$voxmatch" mine "$data" --method voxel $chosen --no-track --no-maps --out "$out-voxel" \
      --force > /dev/null 2>&1
    # shellcheck disable=SC2086
    "$voxmatch" mine "$data" --method voxel $chosen $tracks --no-maps --out "$out-tracks" \
      --force > /dev/null 2>&1
    read -r pp pr prp _ < <(score "$data" "$out-polygon")
    read -r fp fr _ _ < <(score "$data" "$out-factors")
    read -r vp vr vrp _ < <(score "$data" "$out-voxel")
    read -r tp tr _ _ < <(score "$data" "$out-tracks")
    echo "| $seed | $clutter | $pp / $pr | $prp | $fp / $fr | $vp / $vr | $vrp | $tp / $tr |"
  done
done
echo
echo "Every setting's seed-1 operating point: $work/grid.log"
