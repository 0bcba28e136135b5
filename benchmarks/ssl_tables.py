#!/usr/bin/env python3
"""Tables of benchmarks/ssl_study.sh: mean ± standard deviation over seeds of the linear
evaluations its models wrote, as Markdown, CSV and JSON.

Usage:
  ssl_tables.py study  WORK "LOSSES" "SEEDS" ["MIXES"]
  ssl_tables.py pooled OUT "WORKS" "LOSSES" "SEEDS" ["MIXES"]
  ssl_tables.py depth  WORK LOSS "SEEDS" "DEPTHS"
  ssl_tables.py epochs WORK LOSS "SEEDS" "EPOCH_COUNTS" "KINDS"

study  reads WORK/models/LOSS_KIND_sSEED/linear_eval.json (KIND: none, polygon, voxel, truth,
       and polygon_pP, voxel_pP for each P in MIXES), WORK/models/LOSS_none_sSEED/supervised.json
       and WORK/mined_METHOD/evaluation.json; writes WORK/ssl_study.{md,csv,json} and
       WORK/ssl_study_differences.{md,csv,json}: each kind of mined or true positives against
       Standard (none) of the same loss, the difference paired by seed (same initialisation,
       augmentations and label subsets), its 95 % confidence interval (Student's t over the
       seeds) and whether it exceeds the seed-to-seed spread (the interval excludes 0).
pooled reads the same files of several studies (WORKS: one folder per simulated dataset, each
       run with the same settings but its own SIM_SEED) and treats every (dataset, seed) as one
       replicate; writes OUT/ssl_pooled.{md,csv,json} (mean ± standard deviation over the
       replicates, and each dataset's own mean) and OUT/ssl_pooled_differences.{md,csv,json}:
       the difference from Standard paired by replicate, its 95 % interval over the replicates,
       and each dataset's own mean difference, so a reader sees whether its sign holds on
       every set of homes. With MIXES, the polygon_pP and voxel_pP rows as well (every study
       must then have trained them).
depth  reads WORK/depth/mined_METHOD_dDEPTH/evaluation.json and
       WORK/depth/models/LOSS_METHOD_dDEPTH_sSEED/linear_eval.json; writes WORK/ssl_depth.*.
epochs reads WORK/epochs/models/LOSS_KIND_eEPOCHS_sSEED/linear_eval.json (validation on the
       last training home); writes WORK/ssl_epochs.* and WORK/ssl_epochs_choice.json, each
       kind's epoch count with the best mean Top-1 over the label fractions and seeds (the
       fewer epochs on a tie).
The standard deviation is the sample one (n - 1); with one seed it is 0.
"""
import functools
import json
import math
import os
import sys


@functools.lru_cache(maxsize=None)
def load(path):
    """The parsed JSON file at path, read once however many tables use it (not to be mutated)."""
    with open(path) as f:
        return json.load(f)


def mean_sd(values):
    m = sum(values) / len(values)
    if len(values) < 2:
        return m, 0.0
    return m, math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1))


def read_results(path, keep=lambda r: True):
    return [r for r in load(path)["results"] if keep(r)]


def summarise(paths, keep=lambda r: True):
    """{labels_percent: (top1 (mean, sd), balanced (mean, sd), seeds)} over the files."""
    per_label = {}
    for path in paths:
        for r in read_results(path, keep):
            per_label.setdefault(r["labels_percent"], []).append((r["top1"], r["balanced_top1"]))
    return {label: (mean_sd([v[0] for v in values]), mean_sd([v[1] for v in values]), len(values))
            for label, values in sorted(per_label.items())}


def accuracy_columns(top1, balanced, seeds):
    return {"top1_mean": top1[0], "top1_sd": top1[1], "balanced_mean": balanced[0],
            "balanced_sd": balanced[1], "seeds": seeds}


# Student's t, two-sided 95 %, by degrees of freedom (1.96 beyond the table).
T975 = [None, 12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201,
        2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086]


def paired_difference(values):
    """(mean, 95 % half-width or None with one value) of per-seed differences."""
    m, sd = mean_sd(values)
    if len(values) < 2:
        return m, None
    dof = len(values) - 1
    t = T975[dof] if dof < len(T975) else 1.96
    return m, t * sd / math.sqrt(len(values))


def mean_rank(linear_eval_paths):
    """Mean effective rank of the models' features (None where the files predate it)."""
    ranks = [load(path).get("feature_rank") for path in linear_eval_paths]
    return None if None in ranks else sum(ranks) / len(ranks)


def cell(value):
    if value is None:
        return ""
    return f"{value:g}" if isinstance(value, float) else str(value)


def write_tables(work, stem, rows, columns):
    """rows: dicts; columns: (heading, alignment, formatter of a row) for the Markdown."""
    with open(os.path.join(work, stem + ".json"), "w") as f:
        json.dump(rows, f, indent=1)
    keys = list(rows[0].keys())
    with open(os.path.join(work, stem + ".csv"), "w") as f:
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join(cell(r[k]) for k in keys) + "\n")
    markdown = ["| " + " | ".join(c[0] for c in columns) + " |\n",
                "|" + "|".join(c[1] for c in columns) + "|\n"]
    markdown += ["| " + " | ".join(c[2](r) for c in columns) + " |\n" for r in rows]
    with open(os.path.join(work, stem + ".md"), "w") as f:
        f.writelines(markdown)
    print("".join(markdown))


def percent(mean_key, sd_key):
    return lambda r: f"{100 * r[mean_key]:.1f} ± {100 * r[sd_key]:.1f}"


ACCURACY_COLUMNS = [("labels", "---:", lambda r: f"{r['labels_percent']:g} %"),
                    ("Top-1 (%)", "---:", percent("top1_mean", "top1_sd")),
                    ("balanced Top-1 (%)", "---:", percent("balanced_mean", "balanced_sd"))]


def trained_epochs(linear_eval_paths):
    """The epochs the models were trained for (from each model.json); one number or a list."""
    counts = {load(os.path.join(os.path.dirname(path), "model.json"))["options"]["epochs"]
              for path in linear_eval_paths}
    return counts.pop() if len(counts) == 1 else " ".join(str(c) for c in sorted(counts))


def pair_figures(path):
    e = load(path)
    return e["precision"], e["recall"]


KINDS = ("none", "polygon", "voxel", "truth")


def kinds_with(mixes):
    """The study's kinds of positives: KINDS, then each miner at each mixing probability."""
    return list(KINDS) + [f"{method}_p{p}" for p in mixes for method in ("polygon", "voxel")]


def miner_of(kind):
    """The mining method a kind of positives comes from (None for none and truth)."""
    method = kind.split("_p")[0]
    return method if method in ("polygon", "voxel") else None


def mined_pairs(work):
    """{method: (pair precision, pair recall)} of the study's two mining runs."""
    return {m: pair_figures(os.path.join(work, f"mined_{m}", "evaluation.json"))
            for m in ("polygon", "voxel")}


def pair_columns(pairs, kind):
    if kind == "truth":
        return 1.0, 1.0
    return pairs.get(miner_of(kind), (None, None))


def study(work, losses, seeds, mixes=()):
    pairs = mined_pairs(work)
    kinds = kinds_with(mixes)
    rows = []
    for loss in losses:
        for kind in kinds:
            paths = [model_file(work, loss, kind, s) for s in seeds]
            for label, (t, b, n) in summarise(paths).items():
                precision, recall = pair_columns(pairs, kind)
                rows.append({"loss": loss, "positives": kind, "epochs": trained_epochs(paths),
                             "labels_percent": label, "labels_log10": math.log10(label),
                             **accuracy_columns(t, b, n),
                             "pair_precision": precision, "pair_recall": recall,
                             "feature_rank": mean_rank(paths)})
    paths = [model_file(work, losses[0], "none", s, "supervised.json") for s in seeds]
    for label, (t, b, n) in summarise(paths, lambda r: r["method"].startswith("supervised")).items():
        rows.append({"loss": "supervised (random init)", "positives": "labels only",
                     "epochs": None, "labels_percent": label, "labels_log10": math.log10(label),
                     **accuracy_columns(t, b, n), "pair_precision": None, "pair_recall": None,
                     "feature_rank": None})
    rank = lambda r: "" if r["feature_rank"] is None else f"{r['feature_rank']:.1f}"
    write_tables(work, "ssl_study", rows,
                 [("loss", "---", lambda r: r["loss"]), ("positives", "---", lambda r: r["positives"]),
                  ("epochs", "---:", lambda r: cell(r["epochs"])),
                  ("pair precision", "---:", shown_precision)] + ACCURACY_COLUMNS +
                 [("effective rank", "---:", rank)])
    differences(work, losses, seeds, kinds)


def shown_precision(r):
    return "" if r["pair_precision"] is None else f"{r['pair_precision']:.3f}"


def per_seed(path):
    """{labels_percent: (top1, balanced_top1)} of one linear evaluation."""
    return {r["labels_percent"]: (r["top1"], r["balanced_top1"]) for r in read_results(path)}


def model_file(work, loss, kind, seed, name="linear_eval.json"):
    return os.path.join(work, "models", f"{loss}_{kind}_s{seed}", name)


def difference_columns(differences_by_replicate):
    """The paired difference of each accuracy over the replicates, as table columns."""
    row = {}
    for i, name in ((0, "top1"), (1, "balanced")):
        m, half = paired_difference([d[i] for d in differences_by_replicate])
        row.update({f"{name}_difference": m, f"{name}_half_width_95": half,
                    f"{name}_exceeds_spread": None if half is None else abs(m) > half})
    return row


def shown_difference(name):
    def show(r):
        m, half = r[f"{name}_difference"], r[f"{name}_half_width_95"]
        if half is None:
            return f"{100 * m:+.1f} (one seed)"
        verdict = "**exceeds the spread**" if r[f"{name}_exceeds_spread"] else "within the spread"
        return f"{100 * m:+.1f} ± {100 * half:.1f}, {verdict}"
    return show


DIFFERENCE_COLUMNS = [("loss", "---", lambda r: r["loss"]),
                      ("positives against Standard", "---", lambda r: r["positives"]),
                      ("labels", "---:", lambda r: f"{r['labels_percent']:g} %"),
                      ("Top-1 difference (points, 95 %)", "---", shown_difference("top1")),
                      ("balanced Top-1 difference", "---", shown_difference("balanced"))]


def differences(work, losses, seeds, kinds):
    rows = []
    for loss in losses:
        standard = {s: per_seed(model_file(work, loss, "none", s)) for s in seeds}
        for kind in kinds[1:]:
            other = {s: per_seed(model_file(work, loss, kind, s)) for s in seeds}
            for label in sorted(standard[seeds[0]]):
                rows.append({"loss": loss, "positives": kind, "labels_percent": label,
                             "seeds": len(seeds),
                             **difference_columns([
                                 [o - b for o, b in zip(other[s][label], standard[s][label])]
                                 for s in seeds])})
    write_tables(work, "ssl_study_differences", rows, DIFFERENCE_COLUMNS)


def pooled(out, works, losses, seeds, mixes=()):
    """The study's tables over every (dataset, seed) replicate of several studies."""
    kinds = kinds_with(mixes)
    names = [os.path.basename(os.path.normpath(w)) for w in works]
    pairs = {w: mined_pairs(w) for w in works}
    replicates = [(w, s) for w in works for s in seeds]
    rows, difference_rows = [], []
    for loss in losses:
        results = {kind: {(w, s): per_seed(model_file(w, loss, kind, s)) for w, s in replicates}
                   for kind in kinds}
        for kind in kinds:
            per_dataset = lambda label, i: " ".join(
                f"{n} {100 * mean_sd([results[kind][(w, s)][label][i] for s in seeds])[0]:.1f}"
                for n, w in zip(names, works))
            precisions = [pair_columns(pairs[w], kind)[0] for w in works]
            for label in sorted(results[kind][replicates[0]]):
                values = [results[kind][r][label] for r in replicates]
                rows.append({"loss": loss, "positives": kind, "labels_percent": label,
                             "labels_log10": math.log10(label),
                             **accuracy_columns(mean_sd([v[0] for v in values]),
                                                mean_sd([v[1] for v in values]), len(values)),
                             "top1_by_dataset": per_dataset(label, 0),
                             "pair_precision": None if None in precisions else
                             sum(precisions) / len(precisions)})
                if kind == "none":
                    continue
                by_replicate = {r: [o - b for o, b in zip(results[kind][r][label],
                                                          results["none"][r][label])]
                                for r in replicates}
                difference_rows.append({
                    "loss": loss, "positives": kind, "labels_percent": label,
                    "seeds": len(replicates), **difference_columns(list(by_replicate.values())),
                    "top1_difference_by_dataset": " ".join(
                        f"{n} {100 * mean_sd([by_replicate[(w, s)][0] for s in seeds])[0]:+.1f}"
                        for n, w in zip(names, works))})
    os.makedirs(out, exist_ok=True)
    write_tables(out, "ssl_pooled", rows,
                 [("loss", "---", lambda r: r["loss"]),
                  ("positives", "---", lambda r: r["positives"]),
                  ("pair precision", "---:", shown_precision)] + ACCURACY_COLUMNS +
                 [("replicates", "---:", lambda r: str(r["seeds"])),
                  ("Top-1 per dataset (%)", "---", lambda r: r["top1_by_dataset"])])
    write_tables(out, "ssl_pooled_differences", difference_rows,
                 DIFFERENCE_COLUMNS +
                 [("Top-1 difference per dataset", "---",
                   lambda r: r["top1_difference_by_dataset"])])


def depth(work, loss, seeds, depths):
    rows = []
    for d in depths:
        for method in ("polygon", "voxel"):
            precision, recall = pair_figures(
                os.path.join(work, "depth", f"mined_{method}_d{d}", "evaluation.json"))
            paths = [os.path.join(work, "depth", "models", f"{loss}_{method}_d{d}_s{s}",
                                  "linear_eval.json") for s in seeds]
            for label, (t, b, n) in summarise(paths).items():
                rows.append({"loss": loss, "positives": method, "max_depth_m": float(d),
                             "labels_percent": label, **accuracy_columns(t, b, n),
                             "pair_precision": precision, "pair_recall": recall})
    write_tables(work, "ssl_depth", rows,
                 [("max depth (m)", "---:", lambda r: f"{r['max_depth_m']:g}"),
                  ("positives", "---", lambda r: r["positives"]),
                  ("pair precision", "---:", lambda r: f"{r['pair_precision']:.3f}"),
                  ("pair recall", "---:", lambda r: f"{r['pair_recall']:.3f}")] + ACCURACY_COLUMNS)


def epochs(work, loss, seeds, counts, kinds):
    rows = []
    for kind in kinds:
        for e in counts:
            paths = [os.path.join(work, "epochs", "models", f"{loss}_{kind}_e{e}_s{s}",
                                  "linear_eval.json") for s in seeds]
            for label, (t, b, n) in summarise(paths).items():
                rows.append({"loss": loss, "positives": kind, "epochs": int(e),
                             "labels_percent": label, **accuracy_columns(t, b, n)})
    choice = {}
    for kind in kinds:
        mean_top1 = {}
        for r in rows:
            if r["positives"] == kind:
                mean_top1.setdefault(r["epochs"], []).append(r["top1_mean"])
        choice[kind] = max(sorted(mean_top1), key=lambda e: sum(mean_top1[e]) / len(mean_top1[e]))
    with open(os.path.join(work, "ssl_epochs_choice.json"), "w") as f:
        json.dump(choice, f, indent=1)
    write_tables(work, "ssl_epochs", rows,
                 [("positives", "---", lambda r: r["positives"]),
                  ("epochs", "---:", lambda r: str(r["epochs"]))] + ACCURACY_COLUMNS)


def main(argv):
    if len(argv) < 3 or argv[1] not in ("study", "pooled", "depth", "epochs"):
        sys.exit(__doc__)
    work, rest = argv[2], [a.split() for a in argv[3:]]
    if argv[1] == "study" and len(rest) in (2, 3):
        study(work, rest[0], rest[1], rest[2] if len(rest) == 3 else [])
    elif argv[1] == "pooled" and len(rest) in (3, 4) and rest[0]:
        pooled(work, rest[0], rest[1], rest[2], rest[3] if len(rest) == 4 else [])
    elif argv[1] == "depth" and len(rest) == 3:
        depth(work, rest[0][0], rest[1], rest[2])
    elif argv[1] == "epochs" and len(rest) == 4:
        epochs(work, rest[0][0], rest[1], rest[2], rest[3])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
