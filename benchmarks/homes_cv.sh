#!/usr/bin/env bash
# Held-out figures of the voxel miner's home defaults (docs/benchmarks.md): the scoring settings
# are chosen on twenty cluttered demo-sized homes of seed 1 and reported on ten homes of each of
# seeds 101, 202, 303, 404 and 505 at both clutter levels, at the paper's 0.7 m, beside polygon
# matching (its defaults).
#
# The grid, in three stages: first carving on or off, contact_margin_m, height_agreement_power,
# label_mismatch_factor, frame_exclusivity_power and neighbourhood_agreement_power, with neither
# completion nor the position factor; then completion_weight 0.03 / 0.1 / 0.3 / 1 on top of the
# best of those; then position_agreement_sigma_m 0.05 / 0.1 / 0.15 / 0.2 / 0.3 on top of the best
# so far. Each setting is mined once with min_score 0; its operating point is the threshold that
# benchmarks/operating_point.py finds on seed 1 — the lowest at which nine in ten draws of ten
# seed-1 homes reach precision 0.95 — and the recall it keeps there. The setting with the highest
# recall is chosen, with that threshold as its min_score (a later stage's setting only when it
# beats the best before it). The held-out homes are mined with the chosen setting, with the best
# of each earlier stage (its own threshold), and with the chosen setting plus tracks (gap 10,
# support 0.5). About 20 minutes on 2 cores.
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
            grid+=("$carve --contact-margin $margin --height-agreement-power $power --label-mismatch-factor $label --frame-exclusivity-power $exclusivity --neighbourhood-agreement-power $neighbourhood --completion-weight 0 --position-agreement-sigma 0")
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
operating_point() {  # dataset, run folder: threshold and the recall it keeps there
  benchmarks/operating_point.py "$1" "$2" 0.95 0.9 10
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
  echo "seed 1 setting $i (${grid[$i]}): threshold $threshold, recall $recall" \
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
# A later stage's values on top of the best so far (settings without --min-score): its best
# replaces `chosen` only when it beats the recall so far.
base=${grid[$best]% --completion-weight 0 --position-agreement-sigma 0}
stage() {  # label, settings: mines seed 1 and keeps the setting if it beats the best so far
  # shellcheck disable=SC2086
  "$voxmatch" mine "$train" --method voxel $2 --min-score 0 --no-maps --out "$work/run-stage" \
    --force > /dev/null 2>&1
  read -r threshold recall < <(operating_point "$train" "$work/run-stage")
  echo "seed 1 $1 ($2): threshold $threshold, recall $recall" >> "$work/grid.log"
  if awk -v r="$recall" -v b="$best_recall" 'BEGIN {exit !(r > b)}'; then
    best_recall=$recall
    best_setting=$2
    best_threshold=$threshold
  fi
  rm -rf "$work/run-stage"
}
best_setting="$base --completion-weight 0 --position-agreement-sigma 0"
for weight in 0.03 0.1 0.3 1; do
  stage "completion $weight" "$base --completion-weight $weight --position-agreement-sigma 0"
done
completed="$best_setting --min-score $best_threshold"
completed_recall=$best_recall
base=${best_setting% --position-agreement-sigma 0}
for sigma in 0.05 0.1 0.15 0.2 0.3; do
  stage "position $sigma" "$base --position-agreement-sigma $sigma"
done
chosen="$best_setting --min-score $best_threshold"
echo "First stage's best on seed 1 (cluttered): \`$factors\` (recall $factors_recall at its threshold there)"
echo "Second stage's best on seed 1 (cluttered): \`$completed\` (recall $completed_recall there)"
echo "Chosen on seed 1 (cluttered): \`$chosen\` (recall $best_recall there)"
echo
echo "| seed | clutter | polygon P / R | polygon R@P0.95 | first stage P / R | second stage P / R | chosen voxel P / R | chosen R@P0.95 | chosen + tracks P / R |"
echo "|---:|---|---|---:|---|---|---|---:|---|"
for seed in "${seeds[@]}"; do
  for clutter in cluttered sparse; do
    data=$(simulate "$seed" "$clutter")
    out="$work/test-$seed-$clutter"
    "$voxmatch" mine "$data" --method polygon --out "$out-polygon" --force > /dev/null 2>&1
    # shellcheck disable=SC2086
    "$voxmatch" mine "$data" --method voxel $factors --no-track --no-maps --out "$out-factors" \
      --force > /dev/null 2>&1
    # shellcheck disable=SC2086
    "$voxmatch" mine "$data" --method voxel $completed --no-track --no-maps --out "$out-completed" \
      --force > /dev/null 2>&1
    # shellcheck disable=SC2086
    "$voxmatch" mine "$data" --method voxel $chosen --no-track --no-maps --out "$out-voxel" \
      --force > /dev/null 2>&1
    # shellcheck disable=SC2086
    "$voxmatch" mine "$data" --method voxel $chosen $tracks --no-maps --out "$out-tracks" \
      --force > /dev/null 2>&1
    read -r pp pr prp _ < <(score "$data" "$out-polygon")
    read -r fp fr _ _ < <(score "$data" "$out-factors")
    read -r cp cr _ _ < <(score "$data" "$out-completed")
    read -r vp vr vrp _ < <(score "$data" "$out-voxel")
    read -r tp tr _ _ < <(score "$data" "$out-tracks")
    echo "| $seed | $clutter | $pp / $pr | $prp | $fp / $fr | $cp / $cr | $vp / $vr | $vrp | $tp / $tr |"
  done
done
echo
echo "Every setting's seed-1 operating point: $work/grid.log"
