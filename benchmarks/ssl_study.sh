#!/usr/bin/env bash
# The downstream study: what mined positives are worth to a self-supervised learner.
#
# Simulates cluttered homes with ETH-80 appearance (instances 1-7 in the training homes,
# 8-10 in the held-out ones), mines them with both miners, trains one model per
# {positives: none (Standard), polygon, voxel, truth} x seed, and scores every model by
# linear evaluation at 1, 10 and 100 % of the training labels on the held-out homes
# (instances never seen in training). Writes WORK_DIR/ssl_study.md, .csv and .json: Top-1
# and balanced Top-1 as mean ± standard deviation over the seeds, the pair precision and
# recall of each positives file beside its rows, and the supervised baseline from random
# initialisation; and charts of Top-1 against the label fraction, one per loss
# (ssl_top1_LOSS.png, drawn with `voxmatch plot`). With DEPTHS set (e.g. "0.5 0.6 0.7 0.8 0.9
# 1.0"), also the paper's max-depth study for the first loss: both miners at each depth, one
# model per miner, depth and seed, Top-1 at 10 and 100 % of the labels (ssl_depth.md, .csv,
# .json and ssl_top1_vs_depth.png).
#
# Usage: benchmarks/ssl_study.sh [WORK_DIR]
# Environment (defaults in brackets): VOXMATCH [./build/bin/voxmatch], HOMES [6],
# TEST_HOMES [2], SEEDS ["1 2 3"], LOSSES [simsiam], EPOCHS [20], WIDTH [0.125],
# IMAGE_SIZE [32], BATCH [128], LR [0.05], THREADS [0], ETH80 [../shared/data/eth80],
# SIM_SEED [101], DEPTHS ["": no depth study].
# The defaults are sized to the 2-core machine from the pilot (docs/studies/ssl-pilot.md):
# about 65 minutes, but 20 epochs are short of the plateau there.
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
ETH80=${ETH80:-../shared/data/eth80}
SIM_SEED=${SIM_SEED:-101}
TRAIN_HOMES=$((HOMES - TEST_HOMES))
FRACTION=$(python3 -c "print(${TEST_HOMES} / ${HOMES})")
mkdir -p "$WORK"
echo "ssl study in $WORK: $HOMES homes ($TEST_HOMES held out), seeds $SEEDS, losses $LOSSES, $EPOCHS epochs"

"$VOXMATCH" simulate --preset demo --homes "$HOMES" --clutter cluttered --seed "$SIM_SEED" \
  --appearance eth80 --appearance-root "$ETH80" --instance-split "7:$TRAIN_HOMES" \
  --crop-size "$IMAGE_SIZE" --no-plot --out "$WORK/data" --force
for method in polygon voxel; do
  "$VOXMATCH" mine "$WORK/data" --method "$method" --no-maps --out "$WORK/mined_$method" --force
  "$VOXMATCH" evaluate "$WORK/data" --pairs "$WORK/mined_$method/pairs.csv" --json \
    > "$WORK/mined_$method/evaluation.json"
done

for loss in $LOSSES; do
  for positives in none polygon voxel truth; do
    case $positives in
      polygon | voxel) source="$WORK/mined_$positives/positives.jsonl" ;;
      *) source=$positives ;;
    esac
    for seed in $SEEDS; do
      model="$WORK/models/${loss}_${positives}_s${seed}"
      "$VOXMATCH" train "$WORK/data" --loss "$loss" --positives "$source" --seed "$seed" \
        --epochs "$EPOCHS" --width "$WIDTH" --image-size "$IMAGE_SIZE" --batch-size "$BATCH" \
        --lr "$LR" --test-fraction "$FRACTION" --threads "$THREADS" --out "$model" --force
      "$VOXMATCH" linear-eval "$model" "$WORK/data" --labels 1,10,100 --seed "$seed" \
        --threads "$THREADS" --json > "$model/linear_eval.json"
    done
  done
done
# The supervised baseline from random initialisation, on the same label subsets.
for seed in $SEEDS; do
  model="$WORK/models/${LOSSES%% *}_none_s${seed}"
  "$VOXMATCH" linear-eval "$model" "$WORK/data" --labels 1,10,100 --seed "$seed" \
    --supervised --supervised-epochs "$EPOCHS" --threads "$THREADS" --json \
    > "$model/supervised.json"
done

python3 - "$WORK" "$LOSSES" "$SEEDS" <<'PY'
import json, math, os, sys
work, losses, seeds = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
def mean_sd(values):
    m = sum(values) / len(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0.0
    return m, sd
pairs = {}
for method in ("polygon", "voxel"):
    with open(os.path.join(work, f"mined_{method}", "evaluation.json")) as f:
        e = json.load(f)
    pairs[method] = (e["precision"], e["recall"])
pairs["truth"] = (1.0, 1.0)
rows = []
for loss in losses:
    for positives in ("none", "polygon", "voxel", "truth"):
        per_label = {}
        for seed in seeds:
            with open(os.path.join(work, "models", f"{loss}_{positives}_s{seed}", "linear_eval.json")) as f:
                for r in json.load(f)["results"]:
                    per_label.setdefault(r["labels_percent"], []).append((r["top1"], r["balanced_top1"]))
        for label, values in sorted(per_label.items()):
            t, b = mean_sd([v[0] for v in values]), mean_sd([v[1] for v in values])
            rows.append({"loss": loss, "positives": positives, "labels_percent": label,
                         "labels_log10": math.log10(label),
                         "top1_mean": t[0], "top1_sd": t[1], "balanced_mean": b[0], "balanced_sd": b[1],
                         "pair_precision": pairs.get(positives, (None, None))[0],
                         "pair_recall": pairs.get(positives, (None, None))[1], "seeds": len(values)})
per_label = {}
for seed in seeds:
    with open(os.path.join(work, "models", f"{losses[0]}_none_s{seed}", "supervised.json")) as f:
        for r in json.load(f)["results"]:
            if r["method"].startswith("supervised"):
                per_label.setdefault(r["labels_percent"], []).append((r["top1"], r["balanced_top1"]))
for label, values in sorted(per_label.items()):
    t, b = mean_sd([v[0] for v in values]), mean_sd([v[1] for v in values])
    rows.append({"loss": "supervised (random init)", "positives": "labels only", "labels_percent": label,
                 "labels_log10": math.log10(label),
                 "top1_mean": t[0], "top1_sd": t[1], "balanced_mean": b[0], "balanced_sd": b[1],
                 "pair_precision": None, "pair_recall": None, "seeds": len(values)})
with open(os.path.join(work, "ssl_study.json"), "w") as f:
    json.dump(rows, f, indent=1)
keys = list(rows[0].keys())
with open(os.path.join(work, "ssl_study.csv"), "w") as f:
    f.write(",".join(keys) + "\n")
    for r in rows:
        f.write(",".join("" if r[k] is None else str(r[k]) for k in keys) + "\n")
fmt = lambda m, s: f"{100 * m:.1f} ± {100 * s:.1f}"
with open(os.path.join(work, "ssl_study.md"), "w") as f:
    f.write("| loss | positives | pair precision | labels | Top-1 (%) | balanced Top-1 (%) |\n|---|---|---:|---:|---:|---:|\n")
    for r in rows:
        p = "" if r["pair_precision"] is None else f"{r['pair_precision']:.3f}"
        f.write(f"| {r['loss']} | {r['positives']} | {p} | {r['labels_percent']:g} % | "
                f"{fmt(r['top1_mean'], r['top1_sd'])} | {fmt(r['balanced_mean'], r['balanced_sd'])} |\n")
print(open(os.path.join(work, "ssl_study.md")).read())
PY
for loss in $LOSSES; do
  "$VOXMATCH" plot "$WORK/ssl_study.csv" --x labels_log10 --y top1_mean --series positives \
    --where "loss=$loss" --where "loss=supervised (random init)" \
    --title "$loss: Top-1 on held-out instances (mean of the seeds)" \
    --x-label "labels (log10 of the percentage)" --y-label "Top-1" \
    --out "$WORK/ssl_top1_$loss.png" > /dev/null
done
echo "wrote $WORK/ssl_study.md, ssl_study.csv, ssl_study.json, ssl_top1_*.png"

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
      "$VOXMATCH" train "$WORK/data" --loss "$loss" --positives "$run/positives.jsonl" \
        --seed "$seed" --epochs "$EPOCHS" --width "$WIDTH" --image-size "$IMAGE_SIZE" \
        --batch-size "$BATCH" --lr "$LR" --test-fraction "$FRACTION" --threads "$THREADS" \
        --out "$model" --force
      "$VOXMATCH" linear-eval "$model" "$WORK/data" --labels 10,100 --seed "$seed" \
        --threads "$THREADS" --json > "$model/linear_eval.json"
    done
  done
done
python3 - "$WORK" "$loss" "$SEEDS" "$DEPTHS" <<'PY'
import json, math, os, sys
work, loss, seeds, depths = sys.argv[1], sys.argv[2], sys.argv[3].split(), sys.argv[4].split()
def mean_sd(values):
    m = sum(values) / len(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0.0
    return m, sd
rows = []
for depth in depths:
    for method in ("polygon", "voxel"):
        with open(os.path.join(work, "depth", f"mined_{method}_d{depth}", "evaluation.json")) as f:
            e = json.load(f)
        per_label = {}
        for seed in seeds:
            path = os.path.join(work, "depth", "models", f"{loss}_{method}_d{depth}_s{seed}",
                                "linear_eval.json")
            with open(path) as f:
                for r in json.load(f)["results"]:
                    per_label.setdefault(r["labels_percent"], []).append((r["top1"], r["balanced_top1"]))
        for label, values in sorted(per_label.items()):
            t, b = mean_sd([v[0] for v in values]), mean_sd([v[1] for v in values])
            rows.append({"loss": loss, "positives": method, "max_depth_m": float(depth),
                         "labels_percent": label, "top1_mean": t[0], "top1_sd": t[1],
                         "balanced_mean": b[0], "balanced_sd": b[1],
                         "pair_precision": e["precision"], "pair_recall": e["recall"],
                         "seeds": len(values)})
with open(os.path.join(work, "ssl_depth.json"), "w") as f:
    json.dump(rows, f, indent=1)
keys = list(rows[0].keys())
with open(os.path.join(work, "ssl_depth.csv"), "w") as f:
    f.write(",".join(keys) + "\n")
    for r in rows:
        f.write(",".join(f"{r[k]:g}" if isinstance(r[k], float) else str(r[k]) for k in keys) + "\n")
fmt = lambda m, s: f"{100 * m:.1f} ± {100 * s:.1f}"
with open(os.path.join(work, "ssl_depth.md"), "w") as f:
    f.write("| max depth (m) | positives | pair precision | pair recall | labels | Top-1 (%) | balanced Top-1 (%) |\n"
            "|---:|---|---:|---:|---:|---:|---:|\n")
    for r in rows:
        f.write(f"| {r['max_depth_m']:g} | {r['positives']} | {r['pair_precision']:.3f} | "
                f"{r['pair_recall']:.3f} | {r['labels_percent']:g} % | "
                f"{fmt(r['top1_mean'], r['top1_sd'])} | {fmt(r['balanced_mean'], r['balanced_sd'])} |\n")
print(open(os.path.join(work, "ssl_depth.md")).read())
PY
for labels in 10 100; do
  "$VOXMATCH" plot "$WORK/ssl_depth.csv" --x max_depth_m --y top1_mean --series positives \
    --where "labels_percent=$labels" --title "$loss: Top-1 at $labels % of the labels" \
    --x-label "max depth (m)" --y-label "Top-1" --out "$WORK/ssl_top1_vs_depth_$labels.png" \
    > /dev/null
done
echo "wrote $WORK/ssl_depth.md, ssl_depth.csv, ssl_depth.json, ssl_top1_vs_depth_*.png"
