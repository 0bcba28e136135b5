#!/usr/bin/env bash
# Held-out figures of the tracking option on simulated homes (docs/benchmarks.md): settings are
# chosen on ten cluttered demo-sized homes of seed 1 and reported on ten homes of seeds 101 and
# 202 at each clutter level, at the paper's 0.7 m, beside polygon matching (its defaults).
#
# The choice: the highest recall among settings whose precision reaches 0.95 on the seed-1
# homes (the highest precision when none does).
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
grid=("--no-track")
for gap in 3 10; do
  for support in 0.5 0.8; do
    for score in 0.2 0.3; do
      grid+=("--track --track-max-frame-gap $gap --track-support $support --min-score $score")
    done
  done
done
simulate() {  # seed, clutter
  local data="$work/homes-$1-$2"
  [ -d "$data" ] || "$voxmatch" simulate --homes 10 --seed "$1" --clutter "$2" --no-plot \
    --out "$data" --force > /dev/null 2>&1
  echo "$data"
}
score() {  # dataset, run folder: precision recall recall_at_precision average_precision
  "$voxmatch" evaluate "$1" --pairs "$2/pairs.csv" --max-depth "$depth" --csv |
    awk -F, '{v[$1] = $2} END {printf "%.3f %.3f %.3f %.3f\n", v["precision"], v["recall"],
              v["recall_at_precision"], v["average_precision"]}'
}
train=$(simulate 1 cluttered)
best=-1
best_key=""
: > "$work/grid.log"
for i in "${!grid[@]}"; do
  # shellcheck disable=SC2086
  "$voxmatch" mine "$train" --method voxel ${grid[$i]} --no-maps --out "$work/run-$i" --force \
    > /dev/null
  read -r p r rp ap < <(score "$train" "$work/run-$i")
  echo "seed 1 setting $i (${grid[$i]}): P $p R $r R@P0.95 $rp AP $ap" >> "$work/grid.log"
  key=$(awk -v p="$p" -v r="$r" 'BEGIN {printf "%d %.3f %.3f", (p >= 0.95), ((p >= 0.95) ? r : p), p}')
  if [ "$best" -lt 0 ] || { [ "$key" != "$best_key" ] &&
    [ "$(printf '%s\n%s\n' "$key" "$best_key" | sort -k1,1n -k2,2n -k3,3n | tail -1)" = "$key" ]; }; then
    best=$i
    best_key=$key
  fi
done
echo "Chosen on seed 1 (cluttered): \`${grid[$best]}\`"
echo
echo "| seed | clutter | polygon P / R | polygon R@P0.95 | voxel P / R | voxel R@P0.95 | voxel + tracks P / R | voxel + tracks R@P0.95 |"
echo "|---:|---|---|---:|---|---:|---|---:|"
for seed in 101 202; do
  for clutter in cluttered sparse; do
    data=$(simulate "$seed" "$clutter")
    out="$work/test-$seed-$clutter"
    "$voxmatch" mine "$data" --method polygon --out "$out-polygon" --force > /dev/null
    "$voxmatch" mine "$data" --method voxel --no-track --no-maps --out "$out-voxel" --force > /dev/null
    # shellcheck disable=SC2086
    "$voxmatch" mine "$data" --method voxel ${grid[$best]} --no-maps --out "$out-tracks" --force \
      > /dev/null
    read -r pp pr prp _ < <(score "$data" "$out-polygon")
    read -r vp vr vrp _ < <(score "$data" "$out-voxel")
    read -r tp tr trp _ < <(score "$data" "$out-tracks")
    echo "| $seed | $clutter | $pp / $pr | $prp | $vp / $vr | $vrp | $tp / $tr | $trp |"
  done
done
echo
echo "Every setting's seed-1 figures: $work/grid.log"
