#!/usr/bin/env python3
"""Cross-validated figures of the KITTI calibration check (benchmarks/kitti_calibration_cv.sh).

Reads the `voxmatch calibrate --json` reports that kitti_calibration_cv.sh wrote under WORK:
WORK/gate-G/POSES-LOGGED-TARGET.json, where G is a --verify-gate value, POSES oxts or
orbslam3, LOGGED pub (the published calibration) or roll, pitch, yaw (1 degree added to the
logged extrinsic on that axis, which comes back as about -1 degree), and TARGET a sequence
(0000-0005) or a half (A: 0000-0002, B: 0003-0005, their sequences calibrated together).

The reports are written with --model-sigma-deg 0; a model-error term s is added here in
quadrature to each rotation axis's 1 sigma and the verdict recomputed by the check's rule
(calib/check.hpp), which is what `calibrate --model-sigma-deg s` reports.

Two folds: the gate and the model-error term are chosen on one half (its sequences one by
one and together, both pose sources) and the figures are reported on the other. The choice, in
order: fewest FAILs of the published calibration; at least 90 % of the axis estimates within
2 sigma of the truth; most FAILs of a camera logged 1 degree off; the smallest term. Prints
Markdown tables.
Usage: benchmarks/kitti_calibration_cv.py WORK
"""
import glob
import json
import os
import sys

HALVES = {"A": ["0000", "0001", "0002"], "B": ["0003", "0004", "0005"]}
AXES = ["roll", "pitch", "yaw"]
MODEL_SIGMAS = [0.0, 0.1, 0.15, 0.2, 0.3]
TOLERANCE_DEG = 0.5


def truth(logged, axis):
    return -1.0 if logged == axis else 0.0


def load(work):
    runs = {}
    for path in glob.glob(os.path.join(work, "gate-*", "*.json")):
        gate = os.path.basename(os.path.dirname(path))[len("gate-"):]
        poses, logged, target = os.path.basename(path)[:-5].split("-")
        with open(path) as f:
            runs[(gate, poses, logged, target)] = json.load(f)
    return runs


def targets_of(half):
    return HALVES[half] + [half]


def with_model(j, model):
    """The report's rotation axes with the model term added, and the verdict recomputed."""
    axes = []
    for a in j["axes"][:3]:
        a = dict(a)
        if a["sigma"] is not None:
            a["sigma"] = (a["sigma"] ** 2 + model ** 2) ** 0.5
        axes.append(a)
    if not j["estimate"]:
        return axes, "INCONCLUSIVE"
    status = []
    for a in axes:
        if a["delta"] is None:
            status.append("unobservable")
        elif a["sigma"] is None or a["sigma"] > TOLERANCE_DEG:
            status.append("uncertain")
        elif abs(a["delta"]) > TOLERANCE_DEG:
            status.append("fail")
        else:
            status.append("pass")
    if "fail" in status:
        return axes, "FAIL"
    if "uncertain" in status or "unobservable" in status:
        return axes, "INCONCLUSIVE"
    return axes, "PASS"


def tally(runs, gate, model, half):
    """False FAILs, right FAILs, the bumped runs, covered and counted axis estimates."""
    t = {"false_fail": 0, "published": 0, "right_fail": 0, "bumped": 0, "covered": 0, "axes": 0}
    for (g, poses, logged, target), j in runs.items():
        if g != gate or target not in targets_of(half):
            continue
        axes, verdict = with_model(j, model)
        if logged == "pub":
            t["published"] += 1
            t["false_fail"] += verdict == "FAIL"
        else:
            t["bumped"] += 1
            t["right_fail"] += verdict == "FAIL"
        for a in axes:
            if a["delta"] is None or a["sigma"] is None:
                continue
            t["axes"] += 1
            t["covered"] += abs(a["delta"] - truth(logged, a["axis"])) <= 2 * a["sigma"]
    return t


def cell(axes, axis):
    a = next(a for a in axes if a["axis"] == axis)
    if a["delta"] is None:
        return "held"
    return "%+.2f ± %.2f" % (a["delta"], a["sigma"])


def coverage(t):
    return t["covered"] / max(1, t["axes"])


def main():
    work = sys.argv[1]
    runs = load(work)
    gates = sorted({g for g, _, _, _ in runs}, key=float)
    print("## What each fold chooses from\n")
    print("| chosen on | gate | model term (deg) | false FAIL | +1° FAIL | within 2σ |")
    print("|---|---:|---:|---:|---:|---:|")
    chosen = {}
    for train, test in (("A", "B"), ("B", "A")):
        best = None
        for gate in gates:
            for model in MODEL_SIGMAS:
                t = tally(runs, gate, model, train)
                key = (t["false_fail"], max(0.0, 0.9 - coverage(t)), -t["right_fail"], model)
                print("| %s | %s | %.2f | %d / %d | %d / %d | %.2f |" % (
                    train, gate, model, t["false_fail"], t["published"], t["right_fail"],
                    t["bumped"], coverage(t)))
                if best is None or key < best[0]:
                    best = (key, gate, model)
        chosen[test] = best[1:]
    print("\n## Held-out figures\n")
    print("| reported on | gate, model term (chosen on the other half) | false FAIL | +1° FAIL | within 2σ |")
    print("|---|---|---:|---:|---:|")
    for test in ("B", "A"):
        gate, model = chosen[test]
        t = tally(runs, gate, model, test)
        print("| %s | %s, %.2f° | %d / %d | %d / %d | %.2f (%d of %d) |" % (
            test, gate, model, t["false_fail"], t["published"], t["right_fail"], t["bumped"],
            coverage(t), t["covered"], t["axes"]))
    print("\n## Held-out runs\n")
    print("| half | poses | logged | sequences | objects | roll (deg) | pitch (deg) | yaw (deg) | verdict |")
    print("|---|---|---|---|---:|---|---|---|---|")
    for test in ("B", "A"):
        gate, model = chosen[test]
        for poses in ("oxts", "orbslam3"):
            for logged in ("pub", "roll", "pitch", "yaw"):
                for target in targets_of(test):
                    j = runs.get((gate, poses, logged, target))
                    if j is None:
                        continue
                    axes, verdict = with_model(j, model)
                    name = "–".join(HALVES[target][::2]) if target in HALVES else target
                    shown = "published" if logged == "pub" else logged + " +1°"
                    print("| %s | %s | %s | %s | %d | %s | %s | %s | %s |" % (
                        test, poses, shown, name, j["landmarks"], cell(axes, "roll"),
                        cell(axes, "pitch"), cell(axes, "yaw"), verdict))


if __name__ == "__main__":
    main()
