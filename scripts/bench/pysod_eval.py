#!/usr/bin/env python3
"""Weighted F-beta of label masks with PySODMetrics, per class-image (baseline of run.py).

For every pair (sorted by key) and every class c present in the annotation
(docs/metrics.md §2: F^w_β is defined only there), one
`py_sod_metrics.WeightedFmeasure().step(pred, gt)` on the class's one-vs-rest
binary maps as uint8 0/255 images, the input PySODMetrics documents (it
normalises them itself: pred / 255, gt > 128). One WeightedFmeasure per class,
so `get_results()["wfm"]` is the per-class mean over the images whose
annotation holds the class: the dataset value affmetrics reports.

    python3 scripts/bench/pysod_eval.py PRED_DIR GT_DIR --classes 8 [--limit N] [--json OUT]

Single process, single thread. Timings in the output: `loop` (decode with PIL,
binary maps and step, i.e. the whole evaluation), `step` (the step calls only).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np
from PIL import Image
from py_sod_metrics import WeightedFmeasure

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from numpy_eval import pairs  # noqa: E402  (same pairing rule as the NumPy evaluator)


def evaluate(pred_dir: str, gt_dir: str, classes: int, limit: int | None = None) -> dict:
    from importlib.metadata import version

    S = classes
    meters = [WeightedFmeasure(beta=1) for _ in range(S)]
    t_step = 0.0
    n_ci = 0
    t0 = time.perf_counter()
    todo = pairs(pred_dir, gt_dir, limit)
    for _key, pp, gp in todo:
        gt = np.asarray(Image.open(gp))
        pred = np.asarray(Image.open(pp))
        for c in range(S):
            y = gt == c
            if not y.any():
                continue
            g8 = y.astype(np.uint8) * 255
            p8 = (pred == c).astype(np.uint8) * 255
            ts = time.perf_counter()
            meters[c].step(p8, g8)
            t_step += time.perf_counter() - ts
            n_ci += 1
    loop = time.perf_counter() - t0
    out = []
    for c, m in enumerate(meters):
        n = len(m.weighted_fms)
        out.append({"id": c, "fwb": float(m.get_results()["wfm"]) if n else None, "fwb_images": n})
    return {
        "evaluator": "py_sod_metrics.WeightedFmeasure",
        "pysodmetrics": version("pysodmetrics"),
        "numpy": np.__version__,
        "images": len(todo),
        "class_images": n_ci,
        "classes": out,
        "timing_s": {"loop": loop, "step": t_step},
    }


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pred_dir")
    ap.add_argument("gt_dir")
    ap.add_argument("--classes", type=int, required=True)
    ap.add_argument("--limit", type=int)
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    res = evaluate(args.pred_dir, args.gt_dir, args.classes, args.limit)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=2, allow_nan=False)
            f.write("\n")
        t = res["timing_s"]
        print(f"{res['images']} images, {res['class_images']} class-images: loop {t['loop']:.2f} s, "
              f"step {t['step']:.2f} s ({1e3 * t['step'] / max(1, res['class_images']):.1f} ms/class-image)")
    else:
        print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
