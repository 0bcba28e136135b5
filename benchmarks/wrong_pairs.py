#!/usr/bin/env python3
"""Who the wrong pairs of a mined run on simulated homes join (docs/benchmarks.md).

Usage: benchmarks/wrong_pairs.py DATASET RUN_DIR [MIN_SCORE]

Reads DATASET/*/detections.csv and objects.csv and RUN_DIR/pairs.csv; for the pairs at or above
MIN_SCORE (default 0) prints the precision, the 10th/50th/90th percentile of the distance between
the two objects of the wrong pairs (m, horizontal, between centres), and the wrong pairs by kind:
a false positive of the detector; two objects of one class or of two, in one placement group
(objects.csv `group`, e.g. a heap of toys, a pair of shoes) or not; then by class pair.
"""
import collections
import csv
import math
import os
import sys


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    data, run = sys.argv[1], sys.argv[2]
    min_score = float(sys.argv[3]) if len(sys.argv) == 4 else 0.0
    detections, objects = {}, {}
    for episode in sorted(os.listdir(data)):
        folder = os.path.join(data, episode)
        if not os.path.isfile(os.path.join(folder, "detections.csv")):
            continue
        with open(os.path.join(folder, "detections.csv"), newline="") as f:
            for row in csv.DictReader(f):
                detections[(episode, int(row["detection_id"]))] = int(row["object_id"])
        with open(os.path.join(folder, "objects.csv"), newline="") as f:
            for row in csv.DictReader(f):
                objects[(episode, int(row["object_id"]))] = row
    kinds, classes, distances = collections.Counter(), collections.Counter(), []
    mined = right = 0
    with open(os.path.join(run, "pairs.csv"), newline="") as f:
        for row in csv.DictReader(f):
            if float(row["score"]) < min_score:
                continue
            mined += 1
            episode = row["episode"]
            a = detections[(episode, int(row["anchor"]))]
            b = detections[(episode, int(row["positive"]))]
            if a >= 0 and a == b:
                right += 1
                continue
            if a < 0 or b < 0:
                kinds["false positive"] += 1
                continue
            oa, ob = objects[(episode, a)], objects[(episode, b)]
            distances.append(math.hypot(float(oa["x"]) - float(ob["x"]),
                                        float(oa["y"]) - float(ob["y"])))
            same_class = oa["label"] == ob["label"]
            same_group = oa["group"] == ob["group"] and oa["group"] != "-1"
            kinds[("one class" if same_class else "two classes") +
                  (", one group" if same_group else ", no group")] += 1
            classes["-".join(sorted([oa["label"], ob["label"]]))] += 1
    if mined == 0:
        sys.exit("no pairs at or above %g in %s" % (min_score, run))
    print("pairs %d, right %d, precision %.3f" % (mined, right, right / mined))
    if distances:
        distances.sort()
        quantile = [distances[int(q * (len(distances) - 1))] for q in (0.1, 0.5, 0.9)]
        print("wrong pairs between two objects: %d, %.3f / %.3f / %.3f m apart "
              "(10th / 50th / 90th percentile)" % (len(distances), *quantile))
    for kind, n in kinds.most_common():
        print("  %-24s %6d  %5.1f %%" % (kind, n, 100.0 * n / (mined - right)))
    for pair, n in classes.most_common(10):
        print("  %-24s %6d" % (pair, n))


if __name__ == "__main__":
    main()
