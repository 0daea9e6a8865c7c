#!/usr/bin/env python3
"""Independent golden values for the semantic-segmentation conventions
(docs/metrics.md §1.3–§1.5), in the way mmsegmentation's IoUMetric counts.

    python3 scripts/golden_mmseg.py fixtures/semseg/cityscapes --classes 19 \
        --ignore 255 --out fixtures/semseg/cityscapes/expected.json
    python3 scripts/golden_mmseg.py fixtures/semseg/ade20k --classes 150 \
        --ignore 255 --reduce-zero-label --out fixtures/semseg/ade20k/expected.json
    python3 scripts/golden_mmseg.py fixtures/semseg/cityscapes --classes 19 \
        --ignore 255 --gt-dir gt_labelids \
        --label-map fixtures/semseg/cityscapes/labelid_to_trainid.csv \
        --out fixtures/semseg/cityscapes/expected_labelids.json

Per image (mmseg's intersect_and_union): annotations are read as uint8,
reduce_zero_label (0 -> 255, v -> v - 1, 254 -> 255) then the label map are
applied (the order of mmseg 1.x LoadAnnotations); pixels whose annotation is
the ignore id are dropped; area_intersect, area_pred and area_label are
bincounts of the ids in 0..classes-1 (what torch.histc over [0, classes-1]
keeps). The dataset-level values divide the summed areas: IoU = I / (P + L -
I), Acc (recall) = I / L, precision = I / P, Dice = 2I / (P + L), NaN where
a denominator is 0; aAcc = sum I / sum L. The image-averaged value of a class
is the mean over the images where it is defined (math.fsum, an exactly
rounded sum); the means over classes skip NaN and add in class order, one by
one (as a plain loop does); fwIoU = sum_c L_c IoU_c / sum_c L_c over the
classes with L_c > 0; micro IoU = sum I / sum (P + L - I) (torchmetrics'
average="micro"); mFscore = nanmean of mmseg's f_score(precision, recall)
= 2PR / (P + R), NaN where either is NaN or both are 0; torchmetrics' macro
precision and recall with zero_division=0 count 0/0 as 0 over the classes
with any TP, FP or FN. The confusion matrix counts (annotation, prediction)
over the kept pixels, plus a last column for predictions equal to the
ignore id. Nothing here calls affmetrics.
"""

from __future__ import annotations

import argparse
import json
import math
import os

import numpy as np
from PIL import Image


def load(path: str) -> np.ndarray:
    return np.asarray(Image.open(path)).astype(np.uint8)


def seq_nanmean(values: list[float]) -> float | None:
    kept = [v for v in values if not math.isnan(v)]
    if not kept:
        return None
    total = 0.0
    for v in kept:
        total += v
    return total / len(kept)


def div(a: float, b: float) -> float:
    return a / b if b > 0 else math.nan


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("root")
    ap.add_argument("--classes", type=int, required=True)
    ap.add_argument("--ignore", type=int, required=True)
    ap.add_argument("--reduce-zero-label", action="store_true")
    ap.add_argument("--label-map")
    ap.add_argument("--gt-dir", default="gt")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    n = a.classes
    label_map = {}
    if a.label_map:
        for line in open(a.label_map):
            line = line.strip()
            if line and not line.startswith("from"):
                f, t = line.split(",")
                label_map[int(f)] = int(t)
    keys = sorted(os.path.splitext(f)[0] for f in os.listdir(os.path.join(a.root, "pred")))
    tot = {k: np.zeros(n, dtype=np.int64) for k in ("i", "p", "l")}
    per_image = {k: [] for k in ("iou", "acc", "precision", "dice")}
    matrix = np.zeros((n, n + 1), dtype=np.int64)
    for key in keys:
        gt = load(os.path.join(a.root, a.gt_dir, key + ".png"))
        pred = load(os.path.join(a.root, "pred", key + ".png")).astype(np.int64)
        if a.reduce_zero_label:
            gt = gt.copy()
            gt[gt == 0] = 255
            gt = gt - 1  # uint8 arithmetic, as mmseg: 255 -> 254
            gt[gt == 254] = 255
        if label_map:
            src = gt.copy()
            for f, t in label_map.items():
                gt[src == f] = t
        gt = gt.astype(np.int64)
        keep = gt != a.ignore
        g, p = gt[keep], pred[keep]
        inter = p[p == g]
        ai = np.bincount(inter[(inter >= 0) & (inter < n)], minlength=n)
        ap_ = np.bincount(p[(p >= 0) & (p < n)], minlength=n)
        al = np.bincount(g[(g >= 0) & (g < n)], minlength=n)
        tot["i"] += ai
        tot["p"] += ap_
        tot["l"] += al
        col = np.where(p == a.ignore, n, p)
        np.add.at(matrix, (g, col), 1)
        per_image["iou"].append([div(ai[c], ap_[c] + al[c] - ai[c]) for c in range(n)])
        per_image["acc"].append([div(ai[c], al[c]) for c in range(n)])
        per_image["precision"].append([div(ai[c], ap_[c]) for c in range(n)])
        per_image["dice"].append([div(2 * ai[c], ap_[c] + al[c]) for c in range(n)])
    I, P, L = (tot[k].astype(float) for k in ("i", "p", "l"))
    dataset = {
        "iou": [div(I[c], P[c] + L[c] - I[c]) for c in range(n)],
        "acc": [div(I[c], L[c]) for c in range(n)],
        "precision": [div(I[c], P[c]) for c in range(n)],
        "dice": [div(2 * I[c], P[c] + L[c]) for c in range(n)],
    }
    images = {}
    for k, rows in per_image.items():
        cols = []
        for c in range(n):
            vals = [r[c] for r in rows if not math.isnan(r[c])]
            cols.append(math.fsum(vals) / len(vals) if vals else math.nan)
        images[k] = cols
    total_label = int(L.sum())
    fw = 0.0
    for c in range(n):
        if L[c] > 0:
            fw += L[c] * dataset["iou"][c]
    # torchmetrics' micro JaccardIndex: the pooled counts over the classes.
    micro_iou = float(I.sum() / (P + L - I).sum())
    # mmseg's mFscore: f_score(precision, recall) per class, NaN (dropped by
    # nanmean) wherever precision or recall is NaN or both are 0.
    with np.errstate(divide="ignore", invalid="ignore"):
        prec = I / P
        rec = I / L
        fscore = 2 * prec * rec / (prec + rec)
    # torchmetrics' macro precision and recall with zero_division=0: a 0/0
    # counts as 0, and a class with no TP, FP nor FN gets weight 0.
    present = (I + (P - I) + (L - I)) > 0
    zero_div = lambda num, den: [float(num[c] / den[c]) if den[c] > 0 else 0.0 for c in range(n)]
    macro = lambda vals: seq_nanmean([v for c, v in enumerate(vals) if present[c]])
    torchmetrics_zero = {
        "precision": macro(zero_div(I, P)),
        "recall": macro(zero_div(I, L)),
    }
    nan_to_none = lambda xs: [None if math.isnan(x) else x for x in xs]
    out = {
        "images": len(keys),
        "classes": n,
        "aAcc": float(I.sum() / L.sum()),
        "fwIoU": fw / total_label,
        "micro_iou": micro_iou,
        "mFscore": seq_nanmean([float(x) for x in fscore]),
        "torchmetrics_macro_zero_division": torchmetrics_zero,
        "fscore": nan_to_none([float(x) for x in fscore]),
        "dataset": {k: nan_to_none(v) for k, v in dataset.items()},
        "dataset_mean": {k: seq_nanmean(v) for k, v in dataset.items()},
        "over_images": {k: nan_to_none(v) for k, v in images.items()},
        "over_images_mean": {k: seq_nanmean(v) for k, v in images.items()},
        "area_intersect": tot["i"].tolist(),
        "area_pred": tot["p"].tolist(),
        "area_label": tot["l"].tolist(),
        "confusion": matrix.tolist(),
    }
    with open(a.out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
