#!/usr/bin/env python3
"""Independent golden worst-image lists for `score --worst K` (issue 15).

    python3 scripts/golden_worst.py fixtures/umd-mini/expected --k 3 \
        --out fixtures/umd-mini/expected/worst_k3.json

Reads the NumPy golden per-image files of a fixture (per_image.csv from
golden_scores.py, fbeta_per_image.csv from golden_fbeta.py; neither is
written by affmetrics) and ranks, in plain Python, for every class 1..S-1
and overall:

  jaccard  images where the class is annotated or predicted (tp+fp+fn > 0),
           by per-image IoU ascending, ties by key (plain string order);
  fwb      images where the class is annotated (a row in fbeta_per_image.csv),
           by per-image F-beta ascending, ties by key.

"overall" ranks by the mean of the defined per-class values of classes
1..S-1 (math.fsum / count), with tp/fp/fn summed over those classes.
Class names are the UMD names. Writes the `worst` JSON object.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os

UMD_NAMES = ["background", "grasp", "cut", "scoop", "contain", "pound", "support", "wrap-grasp"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("expected", help="folder holding per_image.csv and fbeta_per_image.csv")
    ap.add_argument("--k", type=int, required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()

    counts: dict[str, dict[int, tuple[int, int, int]]] = {}
    with open(os.path.join(a.expected, "per_image.csv")) as f:
        for row in csv.DictReader(f):
            counts.setdefault(row["image"], {})[int(row["class"])] = (
                int(row["tp"]), int(row["fp"]), int(row["fn"]))
    fwb: dict[str, dict[int, float]] = {}
    with open(os.path.join(a.expected, "fbeta_per_image.csv")) as f:
        for row in csv.DictReader(f):
            fwb.setdefault(row["image"], {})[int(row["class"])] = float(row["fwb"])

    n = len(UMD_NAMES)
    fg = list(range(1, n))

    def iou(key: str, c: int):
        tp, fp, fn = counts[key][c]
        return None if tp + fp + fn == 0 else tp / (tp + fp + fn)

    def fb(key: str, c: int):
        return fwb.get(key, {}).get(c)

    def summed(key: str, classes: list[int]):
        return [sum(counts[key][c][i] for c in classes) for i in range(3)]

    doc: dict = {"k": a.k}
    for name, value in (("jaccard", iou), ("fwb", fb)):
        lists = []
        for target in fg + [None]:
            cands = []
            for key in sorted(counts):
                if target is None:
                    vals = [v for v in (value(key, c) for c in fg) if v is not None]
                    if not vals:
                        continue
                    v = math.fsum(vals) / len(vals)
                    tp, fp, fn = summed(key, fg)
                else:
                    v = value(key, target)
                    if v is None:
                        continue
                    tp, fp, fn = counts[key][target]
                cands.append((v, key, tp, fp, fn))
            cands.sort()
            lists.append({
                "class": "overall" if target is None else UMD_NAMES[target],
                "id": target,
                "candidates": len(cands),
                "images": [{"key": k, "value": v, "tp": tp, "fp": fp, "fn": fn}
                           for v, k, tp, fp, fn in cands[: a.k]],
            })
        doc[name] = lists
    with open(a.out, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
