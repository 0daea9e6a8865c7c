#!/usr/bin/env python3
"""Independent golden values for weighted F-beta (docs/metrics.md section 2).

Run from the repository root (numpy, scipy, Pillow; see scripts/requirements.txt):

    python3 scripts/golden_fbeta.py cases --seed 20240929 --out fixtures/fbeta
    python3 scripts/golden_fbeta.py dataset fixtures/umd-mini --classes 8 \
        --out fixtures/umd-mini/expected

`cases` generates >= 200 random mask pairs (blobs, thin lines, single pixels,
border-touching objects, a class covering the whole image, random noise with
many distance ties, ignore regions, non-binary prediction maps, beta = 0.5 / 2
in the correct and the legacy form) and writes

  fixtures/fbeta/cases.jsonl    one case per line (masks run-length encoded)
  fixtures/fbeta/expected.csv   id,class,beta,legacy,tpw,fpw,fnw,recall,precision,fbeta

`dataset` scores every pair <root>/pred/<key>.(png|npy) against
<root>/gt/<key>.png (key = relative path without extension, sorted as a plain
string; palette PNGs read as indices) for every class present in the
annotation, and writes

  fbeta_per_image.csv   image,class,tpw,fpw,fnw,fwb
  fbeta_summary.json    per class: mean over the images whose annotation holds
                        the class (math.fsum(vals) / len(vals), null if none);
                        "mean": the same over the defined classes 1..S-1

Every float is written with Python's repr (shortest round trip).

The measure is written from docs/metrics.md with SciPy, not ported from the Rust
code: `scipy.ndimage.distance_transform_edt(1 - Y, return_indices=True)` for
the distance and nearest annotation pixel, `scipy.signal.convolve2d(Et, K,
mode='same')` (zero padding) for EA, a MATLAB-fspecial Gaussian for K.
Ignored pixels (annotation == ignore id) are not judged: Y = 0 and E = 0 there.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys

import numpy as np
from PIL import Image
from scipy.ndimage import distance_transform_edt
from scipy.signal import convolve2d

EPS = float(np.finfo(np.float64).eps)
UMD_NAMES = ["background", "grasp", "cut", "scoop", "contain", "pound", "support", "wrap-grasp"]


# ---------------------------------------------------------------- the measure
def fspecial_gaussian(n: int, sigma: float) -> np.ndarray:
    """MATLAB fspecial('gaussian', n, sigma)."""
    half = (n - 1) / 2.0
    x = np.arange(n, dtype=np.float64) - half
    xx, yy = np.meshgrid(x, x)
    h = np.exp(-(xx * xx + yy * yy) / (2.0 * sigma * sigma))
    h[h < EPS * h.max()] = 0.0
    s = h.sum()
    if s != 0:
        h = h / s
    return h


def weighted_fbeta(y: np.ndarray, pred: np.ndarray, beta: float = 1.0, legacy: bool = False,
                   ksize: int = 7, sigma: float = 5.0):
    """docs/metrics.md section 2, steps 1-10. y: bool map, pred: float map in [0, 1].
    Returns (tpw, fpw, fnw, recall, precision, fbeta) or None if y has no pixel."""
    y = y.astype(bool)
    pred = pred.astype(np.float64)
    if not y.any():
        return None
    e = np.abs(pred - y.astype(np.float64))                      # 1
    dist, (ir, ic) = distance_transform_edt(1 - y.astype(np.uint8), return_indices=True)  # 2
    et = e.copy()                                                  # 3
    et[~y] = e[ir[~y], ic[~y]]
    ea = convolve2d(et, fspecial_gaussian(ksize, sigma), mode="same")  # 4
    min_e_ea = e.copy()                                            # 5
    on = y & (ea < e)
    min_e_ea[on] = ea[on]
    b = np.ones_like(e)                                            # 6
    alpha = np.log(0.5) / 5.0
    b[~y] = 2.0 - np.exp(alpha * dist[~y])
    ew = min_e_ea * b                                              # 7
    tpw = float(np.count_nonzero(y)) - float(ew[y].sum())          # 8
    fpw = float(ew[~y].sum())
    fnw = float(ew[y].sum())
    recall = 1.0 - float(ew[y].mean())                             # 9
    precision = tpw / (EPS + tpw + fpw)
    w = beta if legacy else beta * beta                            # 10
    fbeta = (1.0 + beta * beta) * (recall * precision) / (EPS + recall + w * precision)
    return tpw, fpw, fnw, recall, precision, float(fbeta)


def label_pair_scores(gt, pred, c, ignore, beta=1.0, legacy=False):
    y = gt == c
    yhat = (pred == c).astype(np.float64)
    if ignore is not None:
        yhat[gt == ignore] = 0.0  # E = |0 - 0| = 0 at ignored pixels
    return weighted_fbeta(y, yhat, beta, legacy)


# ---------------------------------------------------------------- random cases
def rle(a: np.ndarray) -> list[int]:
    """Row-major run-length encoding: [value, count, value, count, ...]."""
    flat = a.reshape(-1)
    out: list[int] = []
    if flat.size == 0:
        return out
    change = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [flat.size]))
    for s, e in zip(starts, ends):
        out += [int(flat[s]), int(e - s)]
    return out


def draw_blob(m, rng, label, border=False):
    h, w = m.shape
    if border:
        side = rng.integers(4)
        cr = [rng.integers(-2, 3), h - 1 + rng.integers(-2, 3), rng.integers(h), rng.integers(h)][side]
        cc = [rng.integers(w), rng.integers(w), rng.integers(-2, 3), w - 1 + rng.integers(-2, 3)][side]
    else:
        cr, cc = rng.integers(h), rng.integers(w)
    hr = 1 + rng.integers(max(1, h // 3))
    hc = 1 + rng.integers(max(1, w // 3))
    rr, cc_ = np.mgrid[0:h, 0:w]
    if rng.integers(2):
        inside = ((rr - cr) / hr) ** 2 + ((cc_ - cc) / hc) ** 2 <= 1.0
    else:
        inside = (np.abs(rr - cr) <= hr) & (np.abs(cc_ - cc) <= hc)
    m[inside] = label


def draw_line(m, rng, label):
    h, w = m.shape
    kind = rng.integers(3)
    if kind == 0:
        r = rng.integers(h)
        a, b = sorted(rng.integers(0, w, size=2))
        m[r, a:b + 1] = label
    elif kind == 1:
        c = rng.integers(w)
        a, b = sorted(rng.integers(0, h, size=2))
        m[a:b + 1, c] = label
    else:
        r0, c0 = rng.integers(h), rng.integers(w)
        n = 1 + rng.integers(max(h, w))
        dc = 1 if rng.integers(2) else -1
        for t in range(n):
            r, c = r0 + t, c0 + dc * t
            if 0 <= r < h and 0 <= c < w:
                m[r, c] = label


def perturb(gt, rng, classes, strength):
    h, w = gt.shape
    dr, dc = rng.integers(-strength, strength + 1, size=2)
    pred = np.zeros_like(gt)
    src = gt[max(0, -dr):h - max(0, dr), max(0, -dc):w - max(0, dc)]
    pred[max(0, dr):max(0, dr) + src.shape[0], max(0, dc):max(0, dc) + src.shape[1]] = src
    flips = rng.random(gt.shape) < rng.choice([0.0, 0.02, 0.1])
    pred[flips] = rng.integers(0, classes, size=int(flips.sum()))
    if rng.random() < 0.3:  # relabel one class
        a, b = rng.integers(0, classes, size=2)
        pred[pred == a] = b
    if rng.random() < 0.3:  # spurious blob
        draw_blob(pred, rng, rng.integers(0, classes))
    return pred


def make_cases(seed: int) -> list[dict]:
    rng = np.random.default_rng(seed)
    cases = []

    def size(small=False, cap=56):
        r = rng.random()
        if small or r < 0.08:
            return int(rng.integers(1, 4)), int(rng.integers(1, 30))
        if r < 0.12:
            return int(rng.integers(1, 30)), int(rng.integers(1, 3))
        if r < 0.2 and cap > 56:
            return 96, 128
        return int(rng.integers(4, cap)), int(rng.integers(4, cap))

    def add(kind, gt, pred=None, classes=4, ignore=None, params=((1.0, False),), pred_map=None, cls=None):
        case = {"id": f"{kind}-{len(cases):03d}", "kind": kind, "height": int(gt.shape[0]),
                "width": int(gt.shape[1]), "classes": int(classes), "ignore": ignore,
                "params": [[float(b), bool(l)] for b, l in params], "gt": rle(gt)}
        if pred_map is not None:
            case["class"] = int(cls)
            case["pred_map_u8"] = rle(pred_map)
        else:
            case["pred"] = rle(pred)
        cases.append(case)

    for kind, n in [("blob", 60), ("border", 30), ("line", 25), ("pixel", 20), ("full", 10),
                    ("noise", 20), ("ties", 10), ("nopred", 6), ("ignore", 15), ("map", 15), ("beta", 10)]:
        for _ in range(n):
            S = int(rng.integers(2, 6))
            # Noise and prediction maps do not run-length encode: keep them small.
            h, w = size(small=kind == "pixel" and rng.random() < 0.3,
                        cap=32 if kind in ("noise", "map") else 129)
            gt = np.zeros((h, w), dtype=np.int64)
            ignore = None
            params = ((1.0, False),)
            if kind in ("blob", "beta", "map", "ignore", "nopred"):
                for _ in range(1 + rng.integers(3)):
                    draw_blob(gt, rng, rng.integers(1, S))
            elif kind == "border":
                for _ in range(1 + rng.integers(2)):
                    draw_blob(gt, rng, rng.integers(1, S), border=True)
            elif kind == "line":
                for _ in range(1 + rng.integers(3)):
                    draw_line(gt, rng, rng.integers(1, S))
            elif kind == "pixel":
                for _ in range(1 + rng.integers(3)):
                    gt[rng.integers(h), rng.integers(w)] = rng.integers(1, S)
            elif kind == "full":
                gt[:] = rng.integers(0, S)
            elif kind == "noise":
                dens = rng.choice([0.01, 0.05, 0.2, 0.5, 0.9])
                on = rng.random((h, w)) < dens
                gt[on] = rng.integers(1, S, size=int(on.sum()))
            elif kind == "ties":
                for _ in range(1 + rng.integers(4)):
                    r, c = rng.integers(h), rng.integers(w)
                    lab = rng.integers(1, S)
                    gt[r, c] = gt[h - 1 - r, w - 1 - c] = gt[r, w - 1 - c] = gt[h - 1 - r, c] = lab
            if kind == "map":
                cls = int(rng.choice(np.unique(gt)))
                y = (gt == cls).astype(np.float64)
                blur = convolve2d(y, np.ones((3, 3)) / 9.0, mode="same")
                noisy = np.clip(blur + rng.normal(0, 0.15, size=y.shape), 0.0, 1.0)
                if rng.random() < 0.3:
                    noisy = rng.random(y.shape) * rng.random()
                level = np.round(noisy * 255).astype(np.int64)
                add(kind, gt, classes=S, pred_map=level, cls=cls)
                continue
            if kind == "nopred":
                pred = np.full_like(gt, rng.integers(0, S))
            elif kind == "pixel":
                pred = gt.copy()
                for _ in range(1 + rng.integers(3)):
                    pred[rng.integers(h), rng.integers(w)] = rng.integers(0, S)
            elif kind == "full":
                pred = gt.copy()
                for _ in range(rng.integers(4)):
                    draw_blob(pred, rng, rng.integers(0, S))
            else:
                pred = perturb(gt, rng, S, int(rng.integers(0, 3)))
            if kind == "ignore":
                ignore = 255
                for _ in range(1 + rng.integers(2)):
                    draw_blob(gt, rng, ignore)
                if rng.random() < 0.5:
                    pred[rng.random((h, w)) < 0.05] = ignore
            if kind == "beta":
                params = ((1.0, False), (0.5, False), (0.5, True), (2.0, False), (2.0, True))
            add(kind, gt, pred, classes=S, ignore=ignore, params=params)
    return cases


def decode(r: list[int], h: int, w: int) -> np.ndarray:
    vals, counts = np.array(r[0::2], dtype=np.int64), np.array(r[1::2], dtype=np.int64)
    return np.repeat(vals, counts).reshape(h, w)


def check_tie_rule(y: np.ndarray) -> int:
    """Asserts that SciPy's nearest annotation pixel is the one docs/metrics.md's
    tie rule picks (smallest squared distance, then smallest column, then
    smallest row), by brute force; returns the number of pixels with a tie."""
    _, (ir, ic) = distance_transform_edt(1 - y.astype(np.uint8), return_indices=True)
    fr, fc = np.nonzero(y)
    ties = 0
    for r in range(y.shape[0]):
        for c in range(y.shape[1]):
            d2 = (fr - r) ** 2 + (fc - c) ** 2
            best = np.flatnonzero(d2 == d2.min())
            ties += len(best) > 1
            k = min(best, key=lambda i: (fc[i], fr[i]))
            assert (ir[r, c], ic[r, c]) == (fr[k], fc[k]), (r, c)
    return ties


def cmd_cases(args) -> None:
    cases = make_cases(args.seed)
    tie_pixels = 0
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for case in cases:
        h, w = case["height"], case["width"]
        gt = decode(case["gt"], h, w)
        if "pred_map_u8" in case:
            pm = decode(case["pred_map_u8"], h, w).astype(np.float64) / 255.0
            targets = [(case["class"], lambda b, l, c=case["class"]: weighted_fbeta(gt == c, pm, b, l))]
        else:
            pred = decode(case["pred"], h, w)
            ign = case["ignore"]
            present = [int(c) for c in np.unique(gt) if c != ign]
            targets = [(c, lambda b, l, c=c: label_pair_scores(gt, pred, c, ign, b, l)) for c in present]
        if h * w <= 1600:
            for c, _ in targets:
                tie_pixels += check_tie_rule(gt == c)
        for c, f in targets:
            for beta, legacy in case["params"]:
                res = f(beta, legacy)
                assert res is not None
                rows.append([case["id"], c, repr(beta), "true" if legacy else "false"] + [repr(v) for v in res])
    with open(os.path.join(args.out, "cases.jsonl"), "w", newline="\n") as f:
        for case in cases:
            f.write(json.dumps(case, separators=(",", ":")) + "\n")
    with open(os.path.join(args.out, "expected.csv"), "w", newline="") as f:
        wr = csv.writer(f, lineterminator="\n")
        wr.writerow(["id", "class", "beta", "legacy", "tpw", "fpw", "fnw", "recall", "precision", "fbeta"])
        wr.writerows(rows)
    print(f"{len(cases)} cases, {len(rows)} expected rows -> {args.out}; "
          f"SciPy's nearest pixels follow the tie rule ({tie_pixels} tied pixels checked)")


# ---------------------------------------------------------------- the dataset
def scan(side_dir: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for dirpath, dirnames, filenames in os.walk(side_dir):
        dirnames.sort()
        for fn in sorted(filenames):
            stem, ext = os.path.splitext(fn)
            if ext.lower() in (".png", ".npy"):
                rel = os.path.relpath(os.path.join(dirpath, stem), side_dir).replace(os.sep, "/")
                out[rel] = os.path.join(dirpath, fn)
    return out


def load_label(path: str) -> np.ndarray:
    if path.lower().endswith(".npy"):
        return np.load(path, allow_pickle=False).astype(np.int64)
    return np.array(Image.open(path)).astype(np.int64)  # palette PNG -> indices


def cmd_dataset(args) -> None:
    S = args.classes
    names = UMD_NAMES if S == len(UMD_NAMES) else ["background"] + [f"class_{c}" for c in range(1, S)]
    gts, preds = scan(os.path.join(args.root, "gt")), scan(os.path.join(args.root, "pred"))
    if set(gts) != set(preds):
        sys.exit("unpaired files")
    per_class: list[list[float]] = [[] for _ in range(S)]
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "fbeta_per_image.csv"), "w", newline="") as f:
        wr = csv.writer(f, lineterminator="\n")
        wr.writerow(["image", "class", "tpw", "fpw", "fnw", "fwb"])
        for key in sorted(gts):
            gt, pred = load_label(gts[key]), load_label(preds[key])
            assert gt.shape == pred.shape
            for c in range(S):
                res = label_pair_scores(gt, pred, c, None)
                if res is None:
                    continue
                tpw, fpw, fnw, _, _, fwb = res
                per_class[c].append(fwb)
                wr.writerow([key, c, repr(tpw), repr(fpw), repr(fnw), repr(fwb)])
    classes = []
    for c in range(S):
        vals = per_class[c]
        classes.append({"id": c, "name": names[c], "images": len(vals),
                        "fwb": math.fsum(vals) / len(vals) if vals else None})
    defined = [cl["fwb"] for cl in classes[1:] if cl["fwb"] is not None]
    summary = {"images": len(gts), "classes": classes,
               "mean": {"fwb": math.fsum(defined) / len(defined) if defined else None}}
    with open(os.path.join(args.out, "fbeta_summary.json"), "w", newline="\n") as f:
        json.dump(summary, f, indent=2, allow_nan=False)
        f.write("\n")
    print(f"{len(gts)} images -> {args.out}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("cases", help="random cases -> cases.jsonl, expected.csv")
    a.add_argument("--seed", type=int, default=20240929)
    a.add_argument("--out", required=True)
    b = sub.add_parser("dataset", help="a pred/ gt/ dataset -> fbeta_per_image.csv, fbeta_summary.json")
    b.add_argument("root")
    b.add_argument("--classes", type=int, required=True)
    b.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    (cmd_cases if args.cmd == "cases" else cmd_dataset)(args)


if __name__ == "__main__":
    main()
