#!/usr/bin/env python3
"""Golden values of `affmetrics sod` from PySODMetrics itself (pip
`pysodmetrics`, version recorded in the output).

Run from the repository root (pysodmetrics, numpy, opencv-python-headless):

    python3 scripts/golden_sod.py fixtures/sod --out fixtures/sod/golden.json
    python3 scripts/golden_sod.py fixtures/sod --no-normalize \
        --out fixtures/sod/golden_no_normalize.json

For every key (relative path without extension, sorted as a string) under
<root>/pred and <root>/gt the pair is read and handed to PySODMetrics'
MAE, Smeasure, Emeasure, Fmeasure and WeightedFmeasure (default arguments),
one `step` per image, in key order:

  * 8-bit PNG predictions (cv2.IMREAD_UNCHANGED) and 8-bit annotations go
    to `step(pred, gt)` unchanged: PySODMetrics' own prepare_data
    (gt > 128, pred / 255, min-max unless constant).
  * other predictions are read as affmetrics defines them (16-bit PNG / 65535,
    float NPY as stored), min-max normalised unless constant exactly as
    prepare_data does it, and go to `step(pred, gt > 128, normalize=False)`.
  * --no-normalize: every prediction is scaled the same way but never
    min-max normalised (`normalize=False`).

One change to PySODMetrics: `Smeasure.ssim` of a quadrant without pixels
returns 0 instead of NaN (NumPy's mean of an empty slice). Its weight is 0,
so this only turns PySODMetrics' NaN, where the annotation's centroid
rounds to the last row or column, into the value of the rest of its
formula: what affmetrics computes (docs/metrics.md section 7.3). The images
it changes are listed in the output's "ssim_nan_images".

Output: {"pysodmetrics": version, "command": ..., "images": [{key, mae, sm,
wfm, fm_adaptive, em_adaptive}], "results": the five get_results() merged
(mae, sm, wfm, fm.adp, em.adp; curves as lists), "curves": the mean curves
in threshold order 0..255 (PySODMetrics stores them from 255 down to 0, its
index i is threshold 255 - i), "summary": the keys of `affmetrics sod
--format json` (fmeasure/emeasure mean and max of the mean curves)}.
Every float is written with Python's repr (shortest round trip).
"""

import argparse
import json
import os
import sys
import warnings
from importlib.metadata import version

import cv2
import numpy as np
import py_sod_metrics as pysod


def files(root):
    out = {}
    for dirpath, _, names in os.walk(root):
        for n in names:
            if n.startswith(".") or not n.lower().endswith((".png", ".npy")):
                continue
            path = os.path.join(dirpath, n)
            key = os.path.splitext(os.path.relpath(path, root))[0].replace(os.sep, "/")
            out[key] = path
    return out


def read(path):
    if path.lower().endswith(".npy"):
        return np.load(path)
    img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if img.ndim == 3:  # a gray map saved as colour: PySODMetrics' README reading
        img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    return img


def scaled(raw):
    if raw.dtype == np.uint8:
        return raw / 255
    if raw.dtype == np.uint16:
        return raw / 65535
    return raw.astype(np.float64)


def mapminmax(p):
    if p.max() != p.min():
        p = (p - p.min()) / (p.max() - p.min())
    return p


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root")
    ap.add_argument("--out", required=True)
    ap.add_argument("--no-normalize", action="store_true")
    args = ap.parse_args()
    preds, gts = files(os.path.join(args.root, "pred")), files(os.path.join(args.root, "gt"))
    keys = sorted(set(preds) & set(gts))
    assert keys and set(preds) == set(gts), "every prediction needs an annotation"
    warnings.simplefilter("ignore")  # Fmeasure's deprecation note
    nan_images = []
    original_ssim = pysod.Smeasure.ssim

    def ssim(self, pred, gt):
        if pred.size == 0:
            nan_images.append(current[0])
            return 0.0
        return original_ssim(self, pred, gt)

    pysod.Smeasure.ssim = ssim
    current = [None]
    mae, sm, em, fm, wfm = pysod.MAE(), pysod.Smeasure(), pysod.Emeasure(), pysod.Fmeasure(), pysod.WeightedFmeasure()
    images = []
    for key in keys:
        current[0] = key
        pred, gt = read(preds[key]), read(gts[key])
        if gt.dtype != np.uint8:
            sys.exit(f"{gts[key]}: annotations of this script are 8-bit")
        if pred.dtype == np.uint8 and not args.no_normalize:
            step_args = (pred, gt)
            kwargs = {}
        else:
            p = scaled(pred)
            if not args.no_normalize:
                p = mapminmax(p)
            step_args = (p, gt > 128)
            kwargs = {"normalize": False}
        for m in (mae, sm, em, fm, wfm):
            m.step(*step_args, **kwargs)
        images.append({
            "key": key,
            "mae": float(mae.maes[-1]),
            "sm": float(sm.sms[-1]),
            "wfm": float(wfm.weighted_fms[-1]),
            "fm_adaptive": float(fm.adaptive_fms[-1]),
            "em_adaptive": float(em.adaptive_ems[-1]),
        })
    r = {}
    for m in (mae, sm, em, fm, wfm):
        r.update(m.get_results())
    fm_curve, em_curve = r["fm"]["curve"], r["em"]["curve"]
    results = {
        "mae": float(r["mae"]),
        "sm": float(r["sm"]),
        "wfm": float(r["wfm"]),
        "fm": {"adp": float(r["fm"]["adp"]), "curve": [float(v) for v in fm_curve]},
        "em": {"adp": float(r["em"]["adp"]), "curve": [float(v) for v in em_curve]},
        "pr": {"p": [float(v) for v in r["pr"]["p"]], "r": [float(v) for v in r["pr"]["r"]]},
    }
    summary = {
        "mae": results["mae"],
        "smeasure": results["sm"],
        "wfmeasure": results["wfm"],
        "fmeasure": {"adaptive": results["fm"]["adp"], "mean": float(fm_curve.mean()), "max": float(fm_curve.max())},
        "emeasure": {"adaptive": results["em"]["adp"], "mean": float(em_curve.mean()), "max": float(em_curve.max())},
    }
    curves = {
        "precision": results["pr"]["p"][::-1],
        "recall": results["pr"]["r"][::-1],
        "fmeasure": results["fm"]["curve"][::-1],
        "emeasure": results["em"]["curve"][::-1],
    }
    doc = {
        "pysodmetrics": version("pysodmetrics"),
        "numpy": np.__version__,
        "command": "python3 scripts/golden_sod.py " + " ".join(sys.argv[1:]),
        "normalize": not args.no_normalize,
        "ssim_nan_images": sorted(set(nan_images)),
        "images": images,
        "results": results,
        "curves": curves,
        "summary": summary,
    }
    with open(args.out, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
