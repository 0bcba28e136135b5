#!/usr/bin/env bash
# Cross-validated KITTI figures of docs/benchmarks.md: the voxel miner's settings are chosen on
# some sequences of ../shared/data/kitti_tracking and reported on the others, rotating.
#
# Folds: the six sequences 0000-0005 in three folds of two held-out sequences each. In each
# fold every setting of the grid below mines the four training sequences (static objects, OXTS
# poses); the setting chosen is the one with the highest recall at precision 0.95 among those
# whose precision at the default threshold reaches 0.90 on the training sequences (the highest
# precision when none does). That setting then mines the two held-out sequences: static objects
# and all objects, OXTS and ORB-SLAM3 poses; polygon matching (the paper's method, with the
# road options and its own defaults) is scored on the same held-out data. Finally the grid is run on all six sequences,
# the choice configs/kitti_road.yaml ships.
#
# Prints Markdown tables: the choice per fold, the held-out figures per fold, and the choice on
# all six. Max depth 30 m throughout (mining and evaluation).
#
# Usage: benchmarks/kitti_cv.sh [BUILD_DIR] [WORK_DIR] [KITTI_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=${2:-$(mktemp -d)}
root=${3:-../shared/data/kitti_tracking}
voxmatch="$build/bin/voxmatch"
mkdir -p "$work"
work=$(cd "$work" && pwd)
depth=30
# The road options without the tracking settings the grid varies.
base="$work/base.yaml"
grep -v '^\s*track\|^\s*min_score' configs/kitti_road.yaml > "$base"

folds=("0000,0001" "0002,0003" "0004,0005")
all="0000,0001,0002,0003,0004,0005"
complement() {  # the sequences of $all not in $1
  local out=() s
  for s in ${all//,/ }; do [[ ",$1," == *",$s,"* ]] || out+=("$s"); done
  (IFS=,; echo "${out[*]}")
}

# Grid: no tracking (the former defaults), then tracking with its IoU and support, and the voxel
# score a pair across tracks needs (a frame gap of 3; 2 and 5 gave the same figures).
grid=("track=false min_score=0.3")
for iou in 0.3 0.5; do
  for support in 0.5 0.8; do
    for score in 0.3 0.6; do
      grid+=("track=true track_min_iou=$iou track_max_frame_gap=3 track_support=$support min_score=$score")
    done
  done
done

import() {  # sequences, pose source, static|all, folder
  local extra=()
  [ "$3" = static ] && extra=(--static-only)
  [ -d "$4" ] || "$voxmatch" import-kitti "$root" --sequence "$1" --poses "$2" "${extra[@]}" \
    --out "$4" --force > /dev/null 2>&1
}
config() {  # setting, file
  cp "$base" "$2"
  echo "voxel:" >> "$2.tmp"
  local kv
  for kv in $1; do echo "  ${kv%%=*}: ${kv#*=}" >> "$2.tmp"; done
  # The base file ends with its voxel: section; append the keys under it.
  sed -n '2,$p' "$2.tmp" >> "$2"
  rm "$2.tmp"
}
# precision recall recall_at_precision average_precision of a pairs file on a dataset.
score() {
  "$voxmatch" evaluate "$1" --pairs "$2/pairs.csv" --max-depth "$depth" --csv |
    awk -F, '{v[$1] = $2} END {printf "%.3f %.3f %.3f %.3f\n", v["precision"], v["recall"],
              v["recall_at_precision"], v["average_precision"]}'
}
mine() {  # dataset, method, config, out
  "$voxmatch" mine "$1" --method "$2" --config "$3" --max-depth "$depth" --no-maps --out "$4" --force \
    > /dev/null
}
choose() {  # training dataset, tag: prints the index of the chosen setting
  local best=-1 best_key="" i p r rp ap key
  for i in "${!grid[@]}"; do
    config "${grid[$i]}" "$work/cfg-$2-$i.yaml"
    mine "$1" voxel "$work/cfg-$2-$i.yaml" "$work/run-$2-$i"
    read -r p r rp ap < <(score "$1" "$work/run-$2-$i")
    echo "$2 setting $i (${grid[$i]}): P $p R $r R@P0.95 $rp AP $ap" >> "$work/grid.log"
    # Feasible (P >= 0.90) first, then recall at precision 0.95, then precision.
    key=$(awk -v p="$p" -v rp="$rp" 'BEGIN {printf "%d %.3f %.3f", (p >= 0.9), rp, p}')
    if [ "$best" -lt 0 ] || { [ "$key" != "$best_key" ] &&
      [ "$(printf '%s\n%s\n' "$key" "$best_key" | sort -k1,1n -k2,2n -k3,3n | tail -1)" = "$key" ]; }; then
      best=$i
      best_key=$key
    fi
  done
  echo "$best"
}

: > "$work/grid.log"
echo "| fold | held out | setting chosen on the other four (static, OXTS) |"
echo "|---|---|---|"
rows=()
for f in "${!folds[@]}"; do
  test=${folds[$f]}
  train=$(complement "$test")
  import "$train" oxts static "$work/train$f"
  chosen=$(choose "$work/train$f" "fold$f")
  echo "| $((f + 1)) | ${test//,/, } | \`${grid[$chosen]}\` |"
  for poses in oxts orbslam3; do
    for objects in static all; do
      data="$work/test$f-$objects-$poses"
      import "$test" "$poses" "$objects" "$data"
      mine "$data" voxel "$work/cfg-fold$f-$chosen.yaml" "$work/test$f-$objects-$poses-voxel"
      mine "$data" polygon "$base" "$work/test$f-$objects-$poses-polygon"
      read -r vp vr vrp vap < <(score "$data" "$work/test$f-$objects-$poses-voxel")
      read -r pp pr prp pap < <(score "$data" "$work/test$f-$objects-$poses-polygon")
      rows+=("| $((f + 1)) | ${test//,/, } | $objects, $poses | $vp / $vr | $vrp | $vap | $pp / $pr | $prp | $pap |")
    done
  done
done
echo
echo "Held out (max depth $depth m):"
echo
echo "| fold | sequences | objects, poses | voxel P / R | voxel R@P0.95 | voxel AP | polygon P / R | polygon R@P0.95 | polygon AP |"
echo "|---|---|---|---|---:|---:|---|---:|---:|"
printf '%s\n' "${rows[@]}"
import "$all" oxts static "$work/all6"
chosen=$(choose "$work/all6" all6)
echo
echo "Chosen on all six (what configs/kitti_road.yaml ships): \`${grid[$chosen]}\`"
echo "Every setting's training figures: $work/grid.log"
