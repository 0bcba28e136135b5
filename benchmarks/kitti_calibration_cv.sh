#!/usr/bin/env bash
# The cross-validated KITTI calibration check of docs/calibration.md. Imports sequences
# 0000-0005 with `--static-only`, with the published calibration and with 1° added to the
# logged extrinsic on roll, pitch or yaw, with OXTS and with ORB-SLAM3 poses; runs
# `voxmatch calibrate --check --axes rotation --json` on each sequence alone and on each half
# (A: 0000-0002, B: 0003-0005, calibrated together) for every verification gate in GATES
# (environment, default "0 2 3") with no model-error term; then
# benchmarks/kitti_calibration_cv.py chooses the gate and the model-error term on one half and
# reports the other (both ways) and prints Markdown tables.
# Usage: benchmarks/kitti_calibration_cv.sh [BUILD_DIR] [WORK_DIR] [KITTI_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=${2:-$(mktemp -d)}
root=${3:-../shared/data/kitti_tracking}
gates=${GATES:-0 2 3}
voxmatch="$build/bin/voxmatch"
config=configs/kitti_calibration.yaml
mkdir -p "$work"
for poses in oxts orbslam3; do
  for logged in pub roll pitch yaw; do
    case "$logged" in
      pub) perturb=() ;;
      roll) perturb=(--perturb-rotation 1,0,0) ;;
      pitch) perturb=(--perturb-rotation 0,1,0) ;;
      yaw) perturb=(--perturb-rotation 0,0,1) ;;
    esac
    data="$work/data/$poses-$logged"
    "$voxmatch" import-kitti "$root" --poses "$poses" --static-only "${perturb[@]}" \
      --out "$data" --force 2> /dev/null
    # The halves: folders of links to their sequences.
    for half in A B; do
      rm -rf "$data-$half" && mkdir -p "$data-$half"
    done
    for sequence in 0000 0001 0002; do ln -s "$(ls -d "$data"/kitti_"$sequence"*)" "$data-A/"; done
    for sequence in 0003 0004 0005; do ln -s "$(ls -d "$data"/kitti_"$sequence"*)" "$data-B/"; done
    for gate in $gates; do
      out="$work/gate-$gate"
      mkdir -p "$out"
      for target in 0000 0001 0002 0003 0004 0005 A B; do
        case "$target" in
          A | B) dataset="$data-$target" ;;
          *) dataset=$(ls -d "$data"/kitti_"$target"*) ;;
        esac
        # calibrate's exit code is its verdict, not an error here.
        "$voxmatch" calibrate "$dataset" --config "$config" --max-depth 30 --no-floor-residual \
          --no-drift-model --guided-rounds 0 --check --axes rotation --json \
          --verify-gate "$gate" --model-sigma-deg 0 \
          > "$out/$poses-$logged-$target.json" 2> /dev/null || true
      done
    done
  done
done
python3 benchmarks/kitti_calibration_cv.py "$work"
