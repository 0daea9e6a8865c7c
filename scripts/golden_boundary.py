#!/usr/bin/env python3
"""Golden values of the boundary measures from their reference code itself:

- Boundary IoU: the official ``mask_to_boundary`` of bowenc0221/boundary-iou-api
  (``boundary_iou/utils/boundary_utils.py``), per class and image; I and U
  summed over the set; annotation ignore pixels dropped after the boundaries.
- Boundary F-score: DAVIS's ``f_measure`` of davisvideochallenge/davis2017-evaluation
  (``davis2017/metrics.py``), per image and class, with the annotation's
  ignore pixels as its ``void_pixels``.
- Surface distances: ``medpy.metric.binary.hd95`` and ``assd`` (connectivity 1),
  per image and class where both masks are non-empty, the prediction's
  pixels over ignore pixels removed first.

Neither reference file is copied into this repository: the script reads them
from checkouts given on the command line. The command that wrote
fixtures/boundary/expected/ (reference files extracted from the `fetch`ed git
mirrors with `git --git-dir=<mirror> show HEAD:<path> > <dir>/<file>`):

    python3 -m venv /tmp/h24-venv
    /tmp/h24-venv/bin/pip install numpy scipy medpy scikit-image opencv-python-headless pycocotools
    /tmp/h24-venv/bin/python scripts/make_boundary_fixtures.py --out fixtures/boundary
    /tmp/h24-venv/bin/python scripts/golden_boundary.py fixtures/boundary \\
        --boundary-utils /tmp/h24-ref/boundary_utils.py \\
        --davis-metrics /tmp/h24-ref/davis_metrics.py \\
        --out fixtures/boundary/expected

Versions used: boundary-iou-api and davis2017-evaluation at the commits named
in fixtures/boundary/expected/README.md, MedPy 0.5.2, SciPy 1.17.1,
scikit-image 0.26.0, OpenCV 5.1.0, NumPy 2.4.6.
"""

import argparse
import importlib.util
import json
import math
import os
import sys

import cv2
import numpy as np

CLASSES = 4
IGNORE = 255


def load(path, name):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def read(path):
    m = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    assert m is not None and m.ndim == 2, path
    return m


def biou_counts(bu, g, p, ratio_of):
    """Per-class I and U of one pair with the official mask_to_boundary."""
    valid = g != IGNORE
    ratio = ratio_of(g.shape)
    inter, union = [], []
    for c in range(CLASSES):
        bg = bu.mask_to_boundary((g == c).astype(np.uint8), ratio).astype(bool)
        bp = bu.mask_to_boundary((p == c).astype(np.uint8), ratio).astype(bool)
        inter.append(int(np.sum(bg & bp & valid)))
        union.append(int(np.sum((bg | bp) & valid)))
    return inter, union


def width_of(shape, ratio):
    """The d mask_to_boundary uses (for the record only)."""
    h, w = shape
    return max(1, int(round(ratio * np.sqrt(h ** 2 + w ** 2))))


def boundary_runs(bu, pairs):
    runs = {}
    for label, width, ratio_of in [
        ("ratio_0.02", {"ratio": 0.02}, lambda s: 0.02),
        ("ratio_0.05", {"ratio": 0.05}, lambda s: 0.05),
        # A fixed d = 3: the ratio whose rounded product is 3 on each image.
        ("px_3", {"pixels": 3}, lambda s: 3 / np.sqrt(s[0] ** 2 + s[1] ** 2)),
    ]:
        images = {}
        tot_i, tot_u = [0] * CLASSES, [0] * CLASSES
        for name, g, p in pairs:
            i, u = biou_counts(bu, g, p, ratio_of)
            images[name] = {
                "d": width_of(g.shape, ratio_of(g.shape)),
                "intersection": i,
                "union": u,
            }
            tot_i = [a + b for a, b in zip(tot_i, i)]
            tot_u = [a + b for a, b in zip(tot_u, u)]
        runs[label] = {
            "width": width,
            "images": images,
            "intersection": tot_i,
            "union": tot_u,
            "boundary_iou": [a / b if b else None for a, b in zip(tot_i, tot_u)],
        }
    return runs


def bf_values(davis, pairs, bound_th):
    out = {}
    for name, g, p in pairs:
        void = g == IGNORE
        vals = []
        for c in range(CLASSES):
            gc, pc = (g == c), (p == c)
            present = bool((gc & ~void).any() or (pc & ~void).any())
            f = davis.f_measure(pc.astype(np.uint8), gc.astype(np.uint8), void, bound_th)
            vals.append(float(f) if present else None)
        out[name] = vals
    return out


def distance_values(pairs, spacing):
    from medpy.metric import binary

    out = {}
    for name, g, p in pairs:
        hd, asd = [], []
        for c in range(CLASSES):
            gc = g == c
            pc = (p == c) & (g != IGNORE)
            if gc.any() and pc.any():
                hd.append(float(binary.hd95(pc, gc, voxelspacing=spacing, connectivity=1)))
                asd.append(float(binary.assd(pc, gc, voxelspacing=spacing, connectivity=1)))
            else:
                hd.append(None)
                asd.append(None)
        out[name] = {"hd95": hd, "assd": asd}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("fixture")
    ap.add_argument("--boundary-utils", required=True, help="boundary_iou/utils/boundary_utils.py")
    ap.add_argument("--davis-metrics", required=True, help="davis2017/metrics.py")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    try:
        import pycocotools.mask  # noqa: F401  (boundary_utils imports it)
    except ImportError:
        sys.exit("pip install pycocotools (boundary_utils.py imports it)")
    bu = load(a.boundary_utils, "boundary_utils")
    davis = load(a.davis_metrics, "davis_metrics")
    names = sorted(os.path.splitext(f)[0] for f in os.listdir(os.path.join(a.fixture, "gt")))
    pairs = [
        (n, read(os.path.join(a.fixture, "gt", n + ".png")),
         read(os.path.join(a.fixture, "pred", n + ".png")))
        for n in names
    ]
    os.makedirs(a.out, exist_ok=True)
    doc = {
        "classes": CLASSES,
        "ignore": IGNORE,
        "images": names,
        "boundary_iou": boundary_runs(bu, pairs),
        "bf": {
            "tolerance_0.008": bf_values(davis, pairs, 0.008),
            "tolerance_2px": bf_values(davis, pairs, 2),
        },
        "distances": {
            "unit": distance_values(pairs, None),
            "spacing_0.5_2": distance_values(pairs, (0.5, 2.0)),
        },
    }
    with open(os.path.join(a.out, "boundary.json"), "w") as f:
        json.dump(doc, f, indent=1, allow_nan=False)
        f.write("\n")


if __name__ == "__main__":
    main()
