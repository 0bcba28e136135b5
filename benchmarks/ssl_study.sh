#!/usr/bin/env bash
# The downstream study: what mined positives are worth to a self-supervised learner.
#
# Simulates cluttered homes with ETH-80 appearance (instances 1-7 in the training homes,
# 8-10 in the held-out ones), mines them with both miners, trains one model per
# {positives: none (Standard), polygon, voxel, truth} x seed, and scores every model by
# linear evaluation at 1, 10 and 100 % of the training labels on the held-out homes
# (instances never seen in training). Writes WORK_DIR/ssl_study.md, .csv and .json: Top-1
# and balanced Top-1 as mean ± standard deviation over the seeds, the pair precision and
# recall of each positives file beside its rows, the features' effective rank, and the
# supervised baseline from random initialisation; ssl_study_differences.md, .csv, .json: each
# kind of positives against Standard, paired by seed, with its 95 % interval and whether it
# exceeds the seed-to-seed spread; and charts of Top-1 against the label fraction, one per loss
# (ssl_top1_LOSS.png, drawn with `voxmatch plot`). With DEPTHS set (e.g. "0.5 0.6 0.7 0.8 0.9
# 1.0"), also the paper's max-depth study for the first loss: both miners at each depth, one
# model per miner, depth and seed, Top-1 at 1, 10 and 100 % of the labels (ssl_depth.md, .csv,
# .json and ssl_top1_vs_depth_10.png, _100.png); at a depth whose positives are the study's own
# (the miners' default, 0.7 m) the study's models are linked, not trained again. With
# PLATEAU_EPOCHS set (e.g. "10 20 40 80"), first the accuracy-against-epochs curve that sizes
# EPOCHS: the first loss trained on the training homes alone for each epoch count, kind of
# positives (PLATEAU_KINDS) and seed, and scored on the last training home (ssl_epochs.md,
# .csv, .json, ssl_top1_vs_epochs_10.png, _100.png); PLATEAU_ONLY=1 stops after it.
# EPOCHS=auto then trains each kind of positives (and the supervised baseline, as none) for
# the epoch count of the curve with the best mean Top-1 over the three label fractions
# (ssl_epochs_choice.json); it needs PLATEAU_EPOCHS and every kind in PLATEAU_KINDS.
# With MIXES set (e.g. "0.5"), each loss also trains polygon and voxel positives at each of
# those `--positive-probability` values (kinds polygon_pP, voxel_pP: a mined view with
# probability P, else the augmented crop itself), in the tables beside the others.
#
# Usage: benchmarks/ssl_study.sh [WORK_DIR]
# Environment (defaults in brackets): VOXMATCH [./build/bin/voxmatch], HOMES [6],
# TEST_HOMES [2], SEEDS ["1 2 3"], LOSSES [simsiam], EPOCHS [20], WIDTH [0.125],
# IMAGE_SIZE [32], BATCH [128], LR [0.05], THREADS [0], ETH80 [../shared/data/eth80],
# SIM_SEED [101], DEPTHS ["": no depth study], PLATEAU_EPOCHS ["": no curve],
# PLATEAU_KINDS ["none voxel"; with EPOCHS=auto "none polygon voxel truth"], PLATEAU_ONLY [""],
# MIXES ["": none],
# RESUME ["": train every model; set, keep each model that already has its linear evaluation,
# so a study cut short, or one given DEPTHS afterwards, goes on where it stopped; only with
# unchanged settings].
# The defaults (EPOCHS 20) are sized for the 2-core machine: the default study takes about 55
# minutes there, SimCLR and the triplet loss added (LOSSES="simsiam simclr triplet") about 100
# minutes more, the depth study about 4 minutes per model (docs/ssl.md).
set -euo pipefail

VOXMATCH=${VOXMATCH:-./build/bin/voxmatch}
WORK=${1:-$(mktemp -d)}
HOMES=${HOMES:-6}
TEST_HOMES=${TEST_HOMES:-2}
SEEDS=${SEEDS:-"1 2 3"}
LOSSES=${LOSSES:-simsiam}
EPOCHS=${EPOCHS:-20}
WIDTH=${WIDTH:-0.125}
IMAGE_SIZE=${IMAGE_SIZE:-32}
BATCH=${BATCH:-128}
LR=${LR:-0.05}
THREADS=${THREADS:-0}
DEPTHS=${DEPTHS:-}
PLATEAU_EPOCHS=${PLATEAU_EPOCHS:-}
if [ "$EPOCHS" = auto ]; then
  PLATEAU_KINDS=${PLATEAU_KINDS:-"none polygon voxel truth"}
  for kind in none polygon voxel truth; do
    case " $PLATEAU_KINDS " in
      *" $kind "*) ;;
      *) echo "ssl_study.sh: EPOCHS=auto needs $kind in PLATEAU_KINDS" >&2; exit 2 ;;
    esac
  done
  [ -n "$PLATEAU_EPOCHS" ] || { echo "ssl_study.sh: EPOCHS=auto needs PLATEAU_EPOCHS" >&2; exit 2; }
fi
PLATEAU_KINDS=${PLATEAU_KINDS:-"none voxel"}
PLATEAU_ONLY=${PLATEAU_ONLY:-}
MIXES=${MIXES:-}
for mix in $MIXES; do
  python3 -c "import sys; p = float(sys.argv[1]); sys.exit(0 if 0 < p < 1 else 1)" "$mix" ||
    { echo "ssl_study.sh: MIXES holds $mix; each must be a probability strictly between 0 and 1" >&2; exit 2; }
done
RESUME=${RESUME:-}
ETH80=${ETH80:-../shared/data/eth80}
SIM_SEED=${SIM_SEED:-101}
TRAIN_HOMES=$((HOMES - TEST_HOMES))
FRACTION=$(python3 -c "print(${TEST_HOMES} / ${HOMES})")
mkdir -p "$WORK"
# The epochs to train a kind of positives for: EPOCHS, or with EPOCHS=auto the curve's choice.
epochs_for() {
  if [ "$EPOCHS" = auto ]; then
    python3 -c "import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" \
      "$WORK/ssl_epochs_choice.json" "$1"
  else
    echo "$EPOCHS"
  fi
}
# Runs COMMAND... with its standard output to FILE, written whole or not at all (a run killed
# part way leaves no truncated FILE for RESUME to trust).
written_whole() {
  local file=$1
  shift
  "$@" > "$file.partial"
  mv "$file.partial" "$file"
}
# Trains MODEL on DATASET (LOSS, POSITIVES: none, truth or a positives file, SEED, EPOCHS,
# the held-out FRACTION, then any further `train` options) and writes its linear evaluation at
# LABELS to MODEL/linear_eval.json (written whole); with RESUME set, a MODEL that has one is
# kept as it is.
train_and_score() {
  local dataset=$1 loss=$2 positives=$3 seed=$4 epochs=$5 fraction=$6 labels=$7 model=$8
  shift 8
  if [ -n "$RESUME" ] && [ -s "$model/linear_eval.json" ]; then return 0; fi
  "$VOXMATCH" train "$dataset" --loss "$loss" --positives "$positives" --seed "$seed" \
    --epochs "$epochs" --width "$WIDTH" --image-size "$IMAGE_SIZE" --batch-size "$BATCH" \
    --lr "$LR" --test-fraction "$fraction" --threads "$THREADS" --out "$model" --force "$@"
  written_whole "$model/linear_eval.json" "$VOXMATCH" linear-eval "$model" "$dataset" \
    --labels "$labels" --seed "$seed" --threads "$THREADS" --json
}
echo "ssl study in $WORK: $HOMES homes ($TEST_HOMES held out), seeds $SEEDS, losses $LOSSES, $EPOCHS epochs"

"$VOXMATCH" simulate --preset demo --homes "$HOMES" --clutter cluttered --seed "$SIM_SEED" \
  --appearance eth80 --appearance-root "$ETH80" --instance-split "7:$TRAIN_HOMES" \
  --crop-size "$IMAGE_SIZE" --no-plot --out "$WORK/data" --force
for method in polygon voxel; do
  "$VOXMATCH" mine "$WORK/data" --method "$method" --no-maps --out "$WORK/mined_$method" --force
  "$VOXMATCH" evaluate "$WORK/data" --pairs "$WORK/mined_$method/pairs.csv" --json \
    > "$WORK/mined_$method/evaluation.json"
done

# The epochs curve (PLATEAU_EPOCHS): accuracy against the training length, on the training
# homes alone (the last of them for validation), so the study's EPOCHS are chosen without
# looking at the held-out homes.
if [ -n "$PLATEAU_EPOCHS" ]; then
  tune="$WORK/epochs/data"
  rm -rf "$WORK/epochs" && mkdir -p "$tune"
  for entry in "$WORK"/data/*; do
    [ -d "$entry" ] || ln -s "$(cd "$(dirname "$entry")" && pwd)/$(basename "$entry")" "$tune/"
  done
  find "$WORK/data" -mindepth 1 -maxdepth 1 -type d | sort | head -n "$TRAIN_HOMES" |
    while read -r session; do ln -s "$(cd "$session" && pwd)" "$tune/"; done
  tune_fraction=$(python3 -c "print(1 / ${TRAIN_HOMES})")
  for method in polygon voxel; do
    case " $PLATEAU_KINDS " in
      *" $method "*)
        "$VOXMATCH" mine "$tune" --method "$method" --no-maps --out "$WORK/epochs/mined_$method" \
          --force
        ;;
    esac
  done
  loss=${LOSSES%% *}
  for positives in $PLATEAU_KINDS; do
    case $positives in
      polygon | voxel) source="$WORK/epochs/mined_$positives/positives.jsonl" ;;
      *) source=$positives ;;
    esac
    for epochs in $PLATEAU_EPOCHS; do
      for seed in $SEEDS; do
        train_and_score "$tune" "$loss" "$source" "$seed" "$epochs" "$tune_fraction" 1,10,100 \
          "$WORK/epochs/models/${loss}_${positives}_e${epochs}_s${seed}"
      done
    done
  done
  python3 "$(dirname "$0")/ssl_tables.py" epochs "$WORK" "$loss" "$SEEDS" "$PLATEAU_EPOCHS" \
    "$PLATEAU_KINDS"
  for labels in 10 100; do
    "$VOXMATCH" plot "$WORK/ssl_epochs.csv" --x epochs --y top1_mean --series positives \
      --where "labels_percent=$labels" \
      --title "$loss: Top-1 at $labels % of the labels on a training home" \
      --x-label "epochs" --y-label "Top-1" --out "$WORK/ssl_top1_vs_epochs_$labels.png" > /dev/null
  done
  echo "wrote $WORK/ssl_epochs.md, ssl_epochs.csv, ssl_epochs.json, ssl_top1_vs_epochs_*.png"
  if [ -n "$PLATEAU_ONLY" ]; then exit 0; fi
fi

for loss in $LOSSES; do
  for positives in none polygon voxel truth; do
    case $positives in
      polygon | voxel) source="$WORK/mined_$positives/positives.jsonl" ;;
      *) source=$positives ;;
    esac
    for seed in $SEEDS; do
      train_and_score "$WORK/data" "$loss" "$source" "$seed" "$(epochs_for "$positives")" \
        "$FRACTION" 1,10,100 "$WORK/models/${loss}_${positives}_s${seed}"
    done
  done
  for mix in $MIXES; do
    for method in polygon voxel; do
      for seed in $SEEDS; do
        train_and_score "$WORK/data" "$loss" "$WORK/mined_$method/positives.jsonl" "$seed" \
          "$(epochs_for "$method")" "$FRACTION" 1,10,100 \
          "$WORK/models/${loss}_${method}_p${mix}_s${seed}" --positive-probability "$mix"
      done
    done
  done
done
# The supervised baseline from random initialisation, on the same label subsets.
for seed in $SEEDS; do
  model="$WORK/models/${LOSSES%% *}_none_s${seed}"
  if [ -n "$RESUME" ] && [ -s "$model/supervised.json" ]; then continue; fi
  written_whole "$model/supervised.json" "$VOXMATCH" linear-eval "$model" "$WORK/data" \
    --labels 1,10,100 --seed "$seed" --supervised --supervised-epochs "$(epochs_for none)" \
    --threads "$THREADS" --json
done

python3 "$(dirname "$0")/ssl_tables.py" study "$WORK" "$LOSSES" "$SEEDS" "$MIXES"
for loss in $LOSSES; do
  "$VOXMATCH" plot "$WORK/ssl_study.csv" --x labels_log10 --y top1_mean --series positives \
    --where "loss=$loss" --where "loss=supervised (random init)" \
    --title "$loss: Top-1 on held-out instances (mean of the seeds)" \
    --x-label "labels (log10 of the percentage)" --y-label "Top-1" \
    --out "$WORK/ssl_top1_$loss.png" > /dev/null
done
echo "wrote $WORK/ssl_study.{md,csv,json}, ssl_study_differences.{md,csv,json}, ssl_top1_*.png"

# The max-depth study: what the miners' max depth does to the learnt representation.
[ -n "$DEPTHS" ] || exit 0
loss=${LOSSES%% *}
for depth in $DEPTHS; do
  for method in polygon voxel; do
    run="$WORK/depth/mined_${method}_d$depth"
    "$VOXMATCH" mine "$WORK/data" --method "$method" --max-depth "$depth" --no-maps --out "$run" \
      --force
    "$VOXMATCH" evaluate "$WORK/data" --pairs "$run/pairs.csv" --max-depth "$depth" --json \
      > "$run/evaluation.json"
    for seed in $SEEDS; do
      model="$WORK/depth/models/${loss}_${method}_d${depth}_s$seed"
      # At the study's own max depth the positives are the study's, and so is the model
      # (training and evaluation are deterministic): link it rather than train it again.
      if cmp -s "$run/positives.jsonl" "$WORK/mined_$method/positives.jsonl"; then
        mkdir -p "$(dirname "$model")" && rm -rf "$model"
        ln -s "../../models/${loss}_${method}_s$seed" "$model"
        continue
      fi
      train_and_score "$WORK/data" "$loss" "$run/positives.jsonl" "$seed" \
        "$(epochs_for "$method")" "$FRACTION" 1,10,100 "$model"
    done
  done
done
python3 "$(dirname "$0")/ssl_tables.py" depth "$WORK" "$loss" "$SEEDS" "$DEPTHS"
for labels in 10 100; do
  "$VOXMATCH" plot "$WORK/ssl_depth.csv" --x max_depth_m --y top1_mean --series positives \
    --where "labels_percent=$labels" --title "$loss: Top-1 at $labels % of the labels" \
    --x-label "max depth (m)" --y-label "Top-1" --out "$WORK/ssl_top1_vs_depth_$labels.png" \
    > /dev/null
done
echo "wrote $WORK/ssl_depth.md, ssl_depth.csv, ssl_depth.json, ssl_top1_vs_depth_*.png"
