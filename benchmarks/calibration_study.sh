#!/usr/bin/env bash
# The calibration check on simulated demo homes, seeds 1–10: each home once with its camera
# mounted as logged ("true") and once bumped by 1° roll, 2° pitch, 1.5° yaw and 3 cm forward
# ("bumped"; camera.yaml still logs the nominal mounting). Prints a Markdown table of the
# verdict and of the error of the refined estimate on each axis (estimate − truth: degrees,
# cm), then re-mines three bumped homes with the logged, the refined and the true extrinsic.
# With HOMES > 1 each seed's dataset holds that many homes, calibrated together as one
# robot's sessions would be (same camera, same mounting), and the re-mining is left out.
# SIMULATE_ARGS and CALIBRATE_ARGS (environment) are added to every `voxmatch simulate` and
# `voxmatch calibrate` call, for instance SIMULATE_ARGS="--drift 0.005" for a trajectory that
# drifts less and CALIBRATE_ARGS="--drift-position-fraction 0.007 --drift-heading-deg-per-m
# 0.33" for a drift prior to match (docs/calibration.md).
# JOBS (environment, default 1) runs that many simulate-and-calibrate runs at a time; the
# tables do not depend on it.
# Usage: benchmarks/calibration_study.sh [BUILD_DIR] [WORK_DIR] [HOMES]
set -euo pipefail
simulate_args=${SIMULATE_ARGS:-}
calibrate_args=${CALIBRATE_ARGS:-}
jobs=${JOBS:-1}
build=${1:-build}
work=${2:-$(mktemp -d)}
homes=${3:-1}
voxmatch="$build/bin/voxmatch"
mkdir -p "$work"
rm -f "$work/errors.txt"
# One run: simulate seed $1 with camera $2 ("true" or "bumped"), then calibrate --check it.
# calibrate's exit code is its verdict, so it is not an error here.
run_one() {
  local seed=$1 camera=$2 data="$work/$2$1" bump=""
  [ "$camera" = bumped ] && bump="--perturb-rotation 1,2,1.5 --perturb-translation 0.03,0,0"
  # shellcheck disable=SC2086
  "$voxmatch" simulate --preset demo --homes "$homes" --seed "$seed" $bump $simulate_args \
    --no-plot --force --out "$data" > /dev/null || exit 1
  # shellcheck disable=SC2086
  "$voxmatch" calibrate "$data" --check $calibrate_args --out "$data.yaml" --force \
    > "$data.txt" || true
}
export -f run_one
export work homes voxmatch simulate_args calibrate_args
for seed in 1 2 3 4 5 6 7 8 9 10; do
  for camera in true bumped; do
    echo "$seed $camera"
  done
done | xargs -P "$jobs" -n 2 bash -c 'run_one "$0" "$1"'
echo "| seed | camera | verdict | objects | roll | pitch | yaw | x (cm) | y (cm) | z (cm) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for seed in 1 2 3 4 5 6 7 8 9 10; do
  for camera in true bumped; do
    data="$work/$camera$seed"
    awk -v seed="$seed" -v camera="$camera" '
      # The bump is Rz(1.5°) Ry(2°) Rx(1°) (simulate composes roll, pitch, yaw so); the report
      # gives the rotation vector about the body axes, which for it is (0.974, 2.013, 1.482)°.
      BEGIN { split("0.974 2.013 1.482 3 0 0", bumped, " ") }
      /^calibration of/ { objects = $7 }
      /^  (roll|pitch|yaw|x|y|z) / {
        i++; value = $2 + 0
        if ($2 == "held") { cell[i] = "held"; next }
        truth = (camera == "bumped") ? bumped[i] : 0
        cell[i] = sprintf("%+.2f", value - truth); sigma[i] = $4 + 0
      }
      /^check/ { verdict = $(NF - 0) ; for (k = 1; k <= NF; k++) if ($k ~ /^(PASS|FAIL|INCONCLUSIVE)$/) verdict = $k }
      END { printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", seed, camera, verdict,
            objects, cell[1], cell[2], cell[3], cell[4], cell[5], cell[6]
            printf "%s %s %s %s %s %s %s\n", cell[1], cell[2], cell[3], cell[4], cell[5], cell[6],
            sigma[3] >> stats }' stats="$work/errors.txt" "$data.txt"
  done
done
# One line over the runs: yaw's error and 1σ, and how many runs have every axis within 0.2°
# and 1 cm of the truth (a held axis counts as outside).
awk 'function abs(v) { return v < 0 ? -v : v }
  { n++; yaw += abs($3); if (abs($3) > 0.2) over++; sigma += $7
    ok = 1; for (k = 1; k <= 6; k++) if ($k == "held" || abs($k) > (k <= 3 ? 0.2 : 1)) ok = 0
    good += ok }
  END { printf "\nyaw: mean |error| %.3f deg, over 0.2 deg on %d of %d runs, mean 1 sigma %.3f deg; every axis within 0.2 deg and 1 cm on %d of %d\n",
        yaw / n, over, n, sigma / n, good, n }' "$work/errors.txt"
[ "$homes" = 1 ] || exit 0
echo
echo "| seed | extrinsic used for mining | pair precision | pair recall | B-cubed F1 |"
echo "|---|---|---|---|---|"
for seed in 1 2 3; do
  for used in logged refined true; do
    data="$work/remine-$seed-$used"
    rm -rf "$data"
    cp -r "$work/bumped$seed" "$data"
    [ "$used" = refined ] && cp "$work/bumped$seed.yaml" "$data/home_0001/camera.yaml"
    [ "$used" = true ] && cp "$data/home_0001/camera_true.yaml" "$data/home_0001/camera.yaml"
    "$voxmatch" mine "$data" --method voxel --no-maps --force --out "$data-mined" > /dev/null
    "$voxmatch" evaluate "$data" --pairs "$data-mined/pairs.csv" --csv |
      awk -F, -v seed="$seed" -v used="$used" '{v[$1] = $2}
        END {printf "| %s | %s | %.3f | %.3f | %.3f |\n", seed, used, v["precision"], v["recall"],
             v["bcubed_f1"]}'
  done
done
