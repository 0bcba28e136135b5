#!/usr/bin/env bash
# The downstream study replicated on several simulated datasets, so that its spread covers the
# homes as well as the training seeds: benchmarks/ssl_study.sh once per SIM_SEED (each in
# WORK_DIR/simSEED, with the settings below and every other setting of ssl_study.sh passed
# through), then the pooled tables over every (dataset, seed) replicate:
# WORK_DIR/ssl_pooled.{md,csv,json} (mean ± standard deviation over the replicates and each
# dataset's own mean), WORK_DIR/ssl_pooled_differences.{md,csv,json} (each kind of positives
# against Standard, paired by replicate, its 95 % interval and each dataset's own mean
# difference) and WORK_DIR/ssl_pooled_top1_LOSS.png. The pooled tables cover the four kinds
# of positives and, with MIXES set, the polygon_pP and voxel_pP rows of each P in MIXES.
#
# Usage: benchmarks/ssl_replicate.sh [WORK_DIR]
# Environment (defaults in brackets): SIM_SEEDS ["101 202"; distinct], LOSSES [triplet],
# SEEDS ["1 2 3"]; RESUME, VOXMATCH, EPOCHS and the rest as in ssl_study.sh. About 4 minutes
# per model on the 2-core machine: the defaults train 24 models (docs/ssl.md).
set -euo pipefail

WORK=${1:-$(mktemp -d)}
SIM_SEEDS=${SIM_SEEDS:-"101 202"}
export LOSSES=${LOSSES:-triplet}
export SEEDS=${SEEDS:-"1 2 3"}
read -r -a sims <<< "$SIM_SEEDS"
if [ "${#sims[@]}" -lt 2 ] ||
  [ "$(printf '%s\n' "${sims[@]}" | sort -u | wc -l)" -ne "${#sims[@]}" ]; then
  echo "ssl_replicate.sh: SIM_SEEDS must name two or more distinct seeds, not \"$SIM_SEEDS\"" >&2
  exit 2
fi
mkdir -p "$WORK"
works=()
for sim in "${sims[@]}"; do
  SIM_SEED=$sim "$(dirname "$0")/ssl_study.sh" "$WORK/sim$sim"
  works+=("$WORK/sim$sim")
done
python3 "$(dirname "$0")/ssl_tables.py" pooled "$WORK" "${works[*]}" "$LOSSES" "$SEEDS" \
  "${MIXES:-}"
VOXMATCH=${VOXMATCH:-./build/bin/voxmatch}
for loss in $LOSSES; do
  "$VOXMATCH" plot "$WORK/ssl_pooled.csv" --x labels_log10 --y top1_mean --series positives \
    --where "loss=$loss" \
    --title "$loss: Top-1 on held-out instances (mean of ${#sims[@]} datasets x seeds)" \
    --x-label "labels (log10 of the percentage)" --y-label "Top-1" \
    --out "$WORK/ssl_pooled_top1_$loss.png" > /dev/null
done
echo "wrote $WORK/ssl_pooled.{md,csv,json}, ssl_pooled_differences.{md,csv,json}, ssl_pooled_top1_*.png"
