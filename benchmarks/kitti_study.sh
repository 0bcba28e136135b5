#!/usr/bin/env bash
# The KITTI tracking study of docs/benchmarks.md: both miners on sequences 0000-0005 of
# ../shared/data/kitti_tracking (real, recorded data), with OXTS poses and with ORB-SLAM3
# poses (the noisy "VSLAM" case), on static objects only (parked vehicles; see
# `import-kitti --static-only`) and on all objects. Two `voxmatch compare` studies:
#   1. the voxel size and max depth sweep on static objects with OXTS poses, which chose the
#      0.25 m voxels of configs/kitti_road.yaml;
#   2. the four datasets at max depths 20, 30 and 40 m with those voxels.
# Both run the voxel miner without tracks (the road options of configs/kitti_road.yaml with
# `track` and its `min_score` left out): the miner's 3D stages alone. benchmarks/kitti_cv.sh
# gives the cross-validated figures with tracks.
# Each study writes comparison.md/.csv/.json and its charts under WORK_DIR/study-*; this script
# prints both Markdown tables.
#
# Usage: benchmarks/kitti_study.sh [BUILD_DIR] [WORK_DIR] [KITTI_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=${2:-$(mktemp -d)}
root=${3:-../shared/data/kitti_tracking}
voxmatch="$build/bin/voxmatch"
mkdir -p "$work"
work=$(cd "$work" && pwd)
for poses in oxts orbslam3; do
  "$voxmatch" import-kitti "$root" --poses "$poses" --out "$work/all-$poses" --force 2> /dev/null
  "$voxmatch" import-kitti "$root" --poses "$poses" --static-only --out "$work/static-$poses" \
    --force 2> /dev/null
done
road="$work/kitti_road_no_track.yaml"
grep -v '^\s*track\|^\s*min_score' configs/kitti_road.yaml > "$road"
cat > "$work/sweep.yaml" << EOF
# Which voxel size, at which max depth: static objects, OXTS poses.
datasets:
  - {name: static-oxts, path: static-oxts, mine_config: $road}
methods: [polygon, voxel]
max_depth_m: "10:50:10"
voxel_size_m: [0.2, 0.25, 0.3, 0.5]
EOF
cat > "$work/study.yaml" << EOF
# Static and all objects, OXTS and ORB-SLAM3 poses.
datasets:
  - {name: static-oxts, path: static-oxts, mine_config: $road}
  - {name: static-orbslam3, path: static-orbslam3, mine_config: $road}
  - {name: all-oxts, path: all-oxts, mine_config: $road}
  - {name: all-orbslam3, path: all-orbslam3, mine_config: $road}
methods: [polygon, voxel]
max_depth_m: [20, 30, 40]
voxel_size_m: [0.25]
EOF
for study in sweep study; do
  "$voxmatch" compare --config "$work/$study.yaml" --out "$work/study-$study" --force \
    2> "$work/study-$study.log" | sed -n '/^## /,/^wrote /p' | sed '$d'
done
echo "Outputs: $work/study-sweep/ and $work/study-study/"
