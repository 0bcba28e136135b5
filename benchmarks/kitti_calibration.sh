#!/usr/bin/env bash
# The KITTI calibration check of docs/calibration.md: parked cars as landmarks
# (`import-kitti --static-only`), sequences 0000-0005, the published calibration and the same
# with 1° of yaw (and, for contrast, 1° of pitch) added to the logged extrinsic, with OXTS and
# with ORB-SLAM3 poses. The check covers the rotation only (`--axes rotation`): from landmarks
# 10-30 m away the mounting's translation is not observable to centimetres, and the
# refinement holds it.
# Prints a Markdown table.
# Usage: benchmarks/kitti_calibration.sh [BUILD_DIR] [WORK_DIR] [KITTI_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=${2:-$(mktemp -d)}
root=${3:-../shared/data/kitti_tracking}
voxmatch="$build/bin/voxmatch"
config=configs/kitti_calibration.yaml
mkdir -p "$work"
echo "| poses | sequences | logged extrinsic | objects | roll (deg) | pitch (deg) | yaw (deg) | 1σ roll / pitch / yaw | verdict |"
echo "|---|---|---|---:|---:|---:|---:|---|---|"
for poses in oxts orbslam3; do
  for logged in published "yaw +1" "pitch +1"; do
    case "$logged" in
      published) perturb=() ;;
      "yaw +1") perturb=(--perturb-rotation 0,0,1) ;;
      "pitch +1") perturb=(--perturb-rotation 0,1,0) ;;
    esac
    data="$work/$poses-${logged// /}"
    "$voxmatch" import-kitti "$root" --poses "$poses" --static-only "${perturb[@]}" \
      --out "$data" --force 2> /dev/null
    for sequences in all 0001; do
      target="$data"
      [ "$sequences" = all ] || target=$(ls -d "$data"/kitti_"$sequences"*)
      set +e
      json=$("$voxmatch" calibrate "$target" --config "$config" --max-depth 30 \
        --no-floor-residual --no-drift-model --guided-rounds 0 --check --axes rotation --json)
      set -e
      echo "$json" | awk -v poses="$poses" -v seqs="$([ "$sequences" = all ] && echo 0000-0005 || echo "$sequences")" -v logged="$logged" '
        /"landmarks":/ {gsub(/[^0-9]/, ""); objects = $0}
        /"axis":/ {gsub(/[",]/, ""); axis = $2}
        /"delta":/ {gsub(/,/, ""); delta[axis] = $2}
        /"sigma":/ {gsub(/,/, ""); sigma[axis] = $2}
        /"verdict":/ {gsub(/[",]/, ""); verdict = $2}
        END {
          printf "| %s | %s | %s | %s | %+.2f | %+.2f | %+.2f | %.2f / %.2f / %.2f | %s |\n", poses, seqs,
                 logged, objects, delta["roll"], delta["pitch"], delta["yaw"], sigma["roll"],
                 sigma["pitch"], sigma["yaw"], verdict
        }'
    done
  done
done
