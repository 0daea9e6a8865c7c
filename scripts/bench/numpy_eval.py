#!/usr/bin/env python3
"""NumPy/SciPy evaluator of label masks, written from /work/shared/docs/metrics.md §1-§2.

It is the Python baseline of the whole-command benchmark (scripts/bench/run.py)
and is deliberately built the way the paper's evaluator (aff-seg-eval) works:
one process, a plain loop over the images, and per image and class a
one-vs-rest pair of binary maps:

  for each pair (sorted by key):  gt, pred = PIL decode of the two PNGs
      for c in 0..S-1:            Y = gt == c, Yhat = pred == c
          TP, FP, FN, TN           with numpy on the binary maps          (§1)
          if Y has a pixel:        weighted F-beta of (Yhat, Y)           (§2)
                                   scipy.ndimage.distance_transform_edt(
                                       1 - Y, return_indices=True)
                                   scipy.signal.convolve2d(Et, K, 'same')
                                   K = MATLAB fspecial('gaussian', 7, 5)

Dataset level (§1, §2): J_c = ΣTP/(ΣTP+ΣFP+ΣFN), P_c = ΣTP/(ΣTP+ΣFP),
R_c = ΣTP/(ΣTP+ΣFN), Dice_c = 2ΣTP/(2ΣTP+ΣFP+ΣFN) (None when a denominator is
0); F^w_β(c) = mean over the images whose annotation holds c (math.fsum);
summary means over the non-background classes of the defined values.

    python3 scripts/bench/numpy_eval.py PRED_DIR GT_DIR --classes 8 [--limit N]
        [--metrics all|jaccard|fwb] [--json OUT.json]

Pairs are matched by file stem (PNG only, non-recursive: the layout of
scripts/make_dataset.py synthetic). Needs numpy, scipy, Pillow. No ignore label,
β = 1 (what the benchmark uses).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np
from PIL import Image
from scipy.ndimage import distance_transform_edt
from scipy.signal import convolve2d

EPS = float(np.finfo(np.float64).eps)
ALPHA = math.log(0.5) / 5.0


def fspecial_gaussian(n: int = 7, sigma: float = 5.0) -> np.ndarray:
    """MATLAB fspecial('gaussian', n, sigma): entries < eps*max set to 0, sum 1."""
    half = (n - 1) / 2.0
    x = np.arange(n, dtype=np.float64) - half
    xx, yy = np.meshgrid(x, x)
    k = np.exp(-(xx * xx + yy * yy) / (2.0 * sigma * sigma))
    k[k < EPS * k.max()] = 0.0
    s = k.sum()
    return k / s if s != 0 else k


KERNEL = fspecial_gaussian(7, 5.0)


def weighted_fbeta(yhat: np.ndarray, y: np.ndarray, beta: float = 1.0) -> float:
    """docs/metrics.md §2 steps 1-10 on a float prediction map `yhat` in [0,1] and a
    bool annotation map `y` with at least one pixel."""
    e = np.abs(yhat - y)                                                   # 1
    dist, (ir, ic) = distance_transform_edt(1 - y.astype(np.uint8), return_indices=True)  # 2
    et = e[ir, ic]                                                          # 3 (idx(x) = x on Y)
    ea = convolve2d(et, KERNEL, mode="same")                                # 4 zero padding
    min_e_ea = np.where(y & (ea < e), ea, e)                                # 5
    b = np.where(y, 1.0, 2.0 - np.exp(ALPHA * dist))                        # 6
    ew = min_e_ea * b                                                       # 7
    ew_in = ew[y]
    sum_in = float(ew_in.sum())
    tpw = float(ew_in.size) - sum_in                                        # 8
    fpw = float(ew[~y].sum())
    recall = 1.0 - sum_in / ew_in.size                                      # 9
    precision = tpw / (EPS + tpw + fpw)
    b2 = beta * beta                                                        # 10
    return (1.0 + b2) * recall * precision / (EPS + recall + b2 * precision)


def pairs(pred_dir: str, gt_dir: str, limit: int | None) -> list[tuple[str, str, str]]:
    gts = {os.path.splitext(f)[0]: f for f in os.listdir(gt_dir) if f.lower().endswith(".png")}
    preds = {os.path.splitext(f)[0]: f for f in os.listdir(pred_dir) if f.lower().endswith(".png")}
    if set(gts) != set(preds):
        sys.exit(f"unpaired files: {len(set(gts) ^ set(preds))}")
    keys = sorted(gts)
    if limit is not None:
        keys = keys[:limit]
    return [(k, os.path.join(pred_dir, preds[k]), os.path.join(gt_dir, gts[k])) for k in keys]


def ratio(num: int, den: int) -> float | None:
    return num / den if den else None


def mean_defined(vals: list[float | None]) -> float | None:
    d = [v for v in vals if v is not None]
    return math.fsum(d) / len(d) if d else None


def evaluate(pred_dir: str, gt_dir: str, classes: int, metrics: str = "all",
             limit: int | None = None, background: int = 0) -> dict:
    do_j = metrics in ("all", "jaccard")
    do_f = metrics in ("all", "fwb")
    S = classes
    tp = [0] * S
    fp = [0] * S
    fn = [0] * S
    tn = [0] * S
    fwb_vals: list[list[float]] = [[] for _ in range(S)]
    t_decode = t_conf = t_fwb = 0.0
    t0 = time.perf_counter()
    todo = pairs(pred_dir, gt_dir, limit)
    for _key, pp, gp in todo:
        ta = time.perf_counter()
        gt = np.asarray(Image.open(gp))
        pred = np.asarray(Image.open(pp))
        if gt.shape != pred.shape:
            sys.exit(f"size mismatch: {pp} {pred.shape} vs {gp} {gt.shape}")
        if gt.max() >= S or pred.max() >= S:
            sys.exit(f"class id >= {S} in {gp} or {pp}")
        tb = time.perf_counter()
        t_decode += tb - ta
        for c in range(S):
            y = gt == c
            yh = pred == c
            if do_j:
                tc = time.perf_counter()
                t_p = int(np.count_nonzero(y & yh))
                n_y = int(np.count_nonzero(y))
                n_yh = int(np.count_nonzero(yh))
                tp[c] += t_p
                fp[c] += n_yh - t_p
                fn[c] += n_y - t_p
                tn[c] += y.size - n_y - n_yh + t_p
                t_conf += time.perf_counter() - tc
            if do_f and y.any():
                tf = time.perf_counter()
                fwb_vals[c].append(weighted_fbeta(yh.astype(np.float64), y))
                t_fwb += time.perf_counter() - tf
    wall = time.perf_counter() - t0
    out_classes = []
    for c in range(S):
        d: dict = {"id": c, "background": c == background}
        if do_j:
            d.update(tp=tp[c], fp=fp[c], fn=fn[c], tn=tn[c],
                     jaccard=ratio(tp[c], tp[c] + fp[c] + fn[c]),
                     precision=ratio(tp[c], tp[c] + fp[c]),
                     recall=ratio(tp[c], tp[c] + fn[c]),
                     dice=ratio(2 * tp[c], 2 * tp[c] + fp[c] + fn[c]))
        if do_f:
            v = fwb_vals[c]
            d.update(fwb=math.fsum(v) / len(v) if v else None, fwb_images=len(v))
        out_classes.append(d)
    fg = [d for d in out_classes if not d["background"]]
    mean = {}
    if do_j:
        for k in ("jaccard", "precision", "recall", "dice"):
            mean[k] = mean_defined([d[k] for d in fg])
    if do_f:
        mean["fwb"] = mean_defined([d["fwb"] for d in fg])
    return {
        "evaluator": "scripts/bench/numpy_eval.py",
        "numpy": np.__version__,
        "images": len(todo),
        "class_images": sum(len(v) for v in fwb_vals),
        "classes": out_classes,
        "mean": mean,
        "timing_s": {"wall": wall, "decode": t_decode, "confusion": t_conf, "fwb": t_fwb,
                     "other": wall - t_decode - t_conf - t_fwb},
    }


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pred_dir")
    ap.add_argument("gt_dir")
    ap.add_argument("--classes", type=int, required=True)
    ap.add_argument("--metrics", choices=["all", "jaccard", "fwb"], default="all")
    ap.add_argument("--limit", type=int, help="only the first N pairs (sorted by key)")
    ap.add_argument("--json", help="write the result document here (default: stdout)")
    args = ap.parse_args(argv)
    res = evaluate(args.pred_dir, args.gt_dir, args.classes, args.metrics, args.limit)
    text = json.dumps(res, indent=2, allow_nan=False)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
        t = res["timing_s"]
        print(f"{res['images']} images, {res['class_images']} class-images in {t['wall']:.2f} s "
              f"(decode {t['decode']:.2f}, confusion {t['confusion']:.2f}, F-beta {t['fwb']:.2f})")
    else:
        print(text)


if __name__ == "__main__":
    main()
