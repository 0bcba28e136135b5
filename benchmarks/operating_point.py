#!/usr/bin/env python3
"""The score threshold of a mined run that holds a target precision on homes it was not chosen on
(benchmarks/homes_cv.sh, docs/benchmarks.md).

Usage: benchmarks/operating_point.py DATASET RUN_DIR [TARGET [CONFIDENCE [HOMES]]]

Reads DATASET/*/detections.csv (ground-truth object ids) and RUN_DIR/pairs.csv (mined with
min_score 0). A threshold's precision on a set of homes is the pooled one: right pairs over pairs
scoring at or above it. The precision of one dataset's homes is not that of another's, so the
threshold is chosen for a set of HOMES homes (default 10) drawn from the dataset with replacement:
over 1000 such draws (seeded, so the answer is reproducible) the precision must reach TARGET
(default 0.95) in a fraction CONFIDENCE (default 0.9) of them. Candidate thresholds are the
two-significant-digit values from 1e-8 to 1; the smallest that qualifies is the one of highest
recall. Prints that threshold and the pooled recall it keeps on the whole dataset (right pairs over
the pairs of detections of one object in different frames), or "1 0.000" when none qualifies.
"""
import bisect
import collections
import csv
import os
import random
import sys


def main():
    if not 3 <= len(sys.argv) <= 6:
        sys.exit(__doc__)
    data, run = sys.argv[1], sys.argv[2]
    target = float(sys.argv[3]) if len(sys.argv) > 3 else 0.95
    confidence = float(sys.argv[4]) if len(sys.argv) > 4 else 0.9
    homes = int(sys.argv[5]) if len(sys.argv) > 5 else 10
    if not (0.0 < target <= 1.0 and 0.0 < confidence < 1.0 and homes >= 1):
        sys.exit("operating_point.py: need 0 < TARGET <= 1, 0 < CONFIDENCE < 1, HOMES >= 1")
    object_of, truth = {}, 0
    for episode in sorted(os.listdir(data)):
        path = os.path.join(data, episode, "detections.csv")
        if not os.path.isfile(path):
            continue
        frames = collections.defaultdict(collections.Counter)
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                o = int(row["object_id"])
                object_of[(episode, row["detection_id"])] = o
                if o >= 0:
                    frames[o][row["frame_id"]] += 1
        for counts in frames.values():
            n = sum(counts.values())
            truth += n * (n - 1) // 2 - sum(c * (c - 1) // 2 for c in counts.values())
    scores = collections.defaultdict(list)  # episode -> [(score, right)] ascending
    with open(os.path.join(run, "pairs.csv"), newline="") as f:
        for row in csv.DictReader(f):
            e = row["episode"]
            a, b = object_of[(e, row["anchor"])], object_of[(e, row["positive"])]
            scores[e].append((float(row["score"]), a >= 0 and a == b))
    episodes = sorted({e for e, _ in object_of})
    keys, right_above = {}, {}
    for e in episodes:
        ordered = sorted(scores[e])
        keys[e] = [s for s, _ in ordered]
        suffix = [0] * (len(ordered) + 1)
        for i in range(len(ordered) - 1, -1, -1):
            suffix[i] = suffix[i + 1] + ordered[i][1]
        right_above[e] = suffix
    rng = random.Random(1)
    draws = [[rng.choice(episodes) for _ in range(homes)] for _ in range(1000)]
    rank = int((1.0 - confidence) * len(draws))
    candidates = [m * 10.0 ** e for e in range(-9, 0) for m in range(10, 100)] + [1.0]
    for t in candidates:
        mined, right = {}, {}
        for e in episodes:
            i = bisect.bisect_left(keys[e], t)
            mined[e], right[e] = len(keys[e]) - i, right_above[e][i]
        precisions = sorted(
            sum(right[e] for e in d) / max(1, sum(mined[e] for e in d)) for d in draws)
        if precisions[rank] >= target and sum(mined.values()) > 0:
            print("%.2g %.3f" % (t, sum(right.values()) / max(1, truth)))
            return
    print("1 0.000")


if __name__ == "__main__":
    main()
