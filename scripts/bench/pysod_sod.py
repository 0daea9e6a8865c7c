#!/usr/bin/env python3
"""PySODMetrics' five measures on a folder of soft maps: the baseline that
`affmetrics sod` and `affmetrics.sod.Evaluator` are timed against.

    python3 scripts/bench/pysod_sod.py PRED_DIR GT_DIR             # PySODMetrics
    python3 scripts/bench/pysod_sod.py PRED_DIR GT_DIR --affmetrics  # affmetrics.sod.Evaluator

Every pair (sorted by key; 8-bit PNG predictions and annotations, as
`scripts/make_sod_fixtures.py --count N` writes them with --formats png8)
is read with cv2.imread(..., IMREAD_GRAYSCALE), the way PySODMetrics' README
reads them, and stepped through MAE, Smeasure, Emeasure, Fmeasure and
WeightedFmeasure (or one affmetrics.sod.Evaluator, `--batch N` images per
step). Prints the summary as JSON. Single process; PySODMetrics is
single-threaded, the affmetrics evaluator uses its thread pool on batches.
"""

import argparse
import json
import os
import warnings

import cv2
import numpy as np


def pairs(pred_dir, gt_dir):
    keys = sorted(os.path.splitext(n)[0] for n in os.listdir(gt_dir) if n.endswith(".png"))
    for k in keys:
        pred = cv2.imread(os.path.join(pred_dir, k + ".png"), cv2.IMREAD_GRAYSCALE)
        gt = cv2.imread(os.path.join(gt_dir, k + ".png"), cv2.IMREAD_GRAYSCALE)
        yield pred, gt


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pred_dir")
    ap.add_argument("gt_dir")
    ap.add_argument("--affmetrics", action="store_true")
    ap.add_argument("--batch", type=int, default=1)
    args = ap.parse_args()
    if args.affmetrics:
        from affmetrics.sod import Evaluator

        ev = Evaluator()
        buf = []
        for pred, gt in pairs(args.pred_dir, args.gt_dir):
            buf.append((pred, gt))
            if len(buf) == args.batch:
                ev.step(np.stack([p for p, _ in buf]), np.stack([g for _, g in buf]))
                buf = []
        if buf:
            ev.step(np.stack([p for p, _ in buf]), np.stack([g for _, g in buf]))
        r = ev.get_results()
    else:
        import py_sod_metrics as pysod

        warnings.simplefilter("ignore")
        ms = [pysod.MAE(), pysod.Smeasure(), pysod.Emeasure(), pysod.Fmeasure(), pysod.WeightedFmeasure()]
        for pred, gt in pairs(args.pred_dir, args.gt_dir):
            for m in ms:
                m.step(pred, gt)
        r = {}
        for m in ms:
            r.update(m.get_results())
    print(json.dumps({
        "mae": float(r["mae"]), "sm": float(r["sm"]), "wfm": float(r["wfm"]),
        "adpFm": float(r["fm"]["adp"]), "maxFm": float(r["fm"]["curve"].max()),
        "adpEm": float(r["em"]["adp"]), "maxEm": float(r["em"]["curve"].max()),
    }))


if __name__ == "__main__":
    main()
