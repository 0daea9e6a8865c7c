#!/usr/bin/env python3
"""Independent golden values for affmetrics (docs/metrics.md sections 1 and 6).

    python3 scripts/golden_scores.py fixtures/umd-mini --classes 8 \
        --out fixtures/umd-mini/expected

Reads every pair <root>/gt/<key>.<ext> / <root>/pred/<key>.<ext> (ext: png or
npy; key = relative path without extension, '/'-separated), sorted by key as a
plain string, and writes

  per_image.csv   image,class,tp,fp,fn,tn,iou  (iou empty when undefined)
  summary.json    dataset-level J/P/R/Dice per class (counts summed first),
                  mean over classes 1..S-1 of the defined values, pixel accuracy
  legacy.csv      the legacy wide per-image layout of a Jaccard-only run
  README.md       how these files were produced

The counting is deliberately naive — one boolean map per class, four
count_nonzero calls — so that it is an independent check of the Rust code,
not a copy of its algorithm.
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

UMD_NAMES = ["background", "grasp", "cut", "scoop", "contain", "pound", "support", "wrap-grasp"]
EXTS = (".png", ".npy")


def class_names(n: int) -> list[str]:
    if n == len(UMD_NAMES):
        return list(UMD_NAMES)
    return ["background"] + [f"class_{c}" for c in range(1, n)]


def scan(side_dir: str) -> dict[str, str]:
    """key -> path for every .png/.npy file below side_dir."""
    out: dict[str, str] = {}
    for dirpath, dirnames, filenames in os.walk(side_dir):
        dirnames.sort()
        for fn in sorted(filenames):
            stem, ext = os.path.splitext(fn)
            if ext.lower() not in EXTS:
                continue
            rel = os.path.relpath(os.path.join(dirpath, stem), side_dir).replace(os.sep, "/")
            if rel in out:
                sys.exit(f"duplicate key {rel!r}: {out[rel]} and {os.path.join(dirpath, fn)}")
            out[rel] = os.path.join(dirpath, fn)
    return out


def load_label(path: str) -> np.ndarray:
    if path.lower().endswith(".npy"):
        a = np.load(path, allow_pickle=False)
    else:
        im = Image.open(path)
        if im.mode not in ("L", "P", "I;16", "I;16B", "I;16L", "I"):
            sys.exit(f"{path}: unsupported PNG mode {im.mode!r} (need a single-channel label map)")
        a = np.array(im)  # palette PNG -> indices, 16-bit -> uint16
    if a.ndim != 2 or not np.issubdtype(a.dtype, np.integer):
        sys.exit(f"{path}: need a 2-D integer array, got shape {a.shape} dtype {a.dtype}")
    return a.astype(np.int64)


def per_image_counts(gt: np.ndarray, pred: np.ndarray, n_classes: int) -> list[tuple[int, int, int, int]]:
    rows = []
    for c in range(n_classes):
        y = gt == c
        yh = pred == c
        tp = int(np.count_nonzero(y & yh))
        fp = int(np.count_nonzero(~y & yh))
        fn = int(np.count_nonzero(y & ~yh))
        tn = int(np.count_nonzero(~y & ~yh))
        assert tp + fp + fn + tn == gt.size
        rows.append((tp, fp, fn, tn))
    return rows


def ratio(num: int, den: int):
    """Python int/int true division is correctly rounded; None if den == 0."""
    return None if den == 0 else num / den


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("root", help="dataset root with gt/ and pred/")
    ap.add_argument("--classes", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--gt-dir", default="gt")
    ap.add_argument("--pred-dir", default="pred")
    args = ap.parse_args(argv)
    S = args.classes
    names = class_names(S)

    gts = scan(os.path.join(args.root, args.gt_dir))
    preds = scan(os.path.join(args.root, args.pred_dir))
    missing_p = sorted(set(gts) - set(preds))
    missing_g = sorted(set(preds) - set(gts))
    if missing_p or missing_g:
        sys.exit(f"unpaired files: no prediction for {missing_p}, no annotation for {missing_g}")
    keys = sorted(gts)  # plain string sort of the '/'-separated key
    if not keys:
        sys.exit("no pairs found")

    per_image: list[tuple[str, str, list[tuple[int, int, int, int]]]] = []
    total_pixels = 0
    for k in keys:
        g = load_label(gts[k])
        p = load_label(preds[k])
        if g.shape != p.shape:
            sys.exit(f"{k}: shape mismatch gt {g.shape} vs pred {p.shape}")
        for name, a in (("gt", g), ("pred", p)):
            if a.min() < 0 or a.max() >= S:
                sys.exit(f"{k}: {name} has class id outside 0..{S - 1} (min {a.min()}, max {a.max()})")
        per_image.append((k, os.path.relpath(gts[k], os.path.join(args.root, args.gt_dir)).replace(os.sep, "/"), per_image_counts(g, p, S)))
        total_pixels += g.size

    os.makedirs(args.out, exist_ok=True)

    # ---- per_image.csv ---------------------------------------------------
    with open(os.path.join(args.out, "per_image.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["image", "class", "tp", "fp", "fn", "tn", "iou"])
        for k, _, counts in per_image:
            for c, (tp, fp, fn, tn) in enumerate(counts):
                iou = ratio(tp, tp + fp + fn)
                w.writerow([k, c, tp, fp, fn, tn, "" if iou is None else repr(iou)])

    # ---- summary.json ----------------------------------------------------
    sums = [[0, 0, 0, 0] for _ in range(S)]
    for _, _, counts in per_image:
        for c, cnt in enumerate(counts):
            for j in range(4):
                sums[c][j] += cnt[j]
    classes = []
    for c in range(S):
        tp, fp, fn, tn = sums[c]
        classes.append({
            "id": c,
            "name": names[c],
            "tp": tp, "fp": fp, "fn": fn, "tn": tn,
            "jaccard": ratio(tp, tp + fp + fn),
            "precision": ratio(tp, tp + fp),
            "recall": ratio(tp, tp + fn),
            "dice": ratio(2 * tp, 2 * tp + fp + fn),
        })
    mean = {}
    for m in ("jaccard", "precision", "recall", "dice"):
        vals = [cl[m] for cl in classes[1:] if cl[m] is not None]
        mean[m] = math.fsum(vals) / len(vals) if vals else None
    summary = {
        "images": len(keys),
        "pixel_accuracy": ratio(sum(s[0] for s in sums), total_pixels),
        "classes": classes,
        "mean": mean,
    }
    with open(os.path.join(args.out, "summary.json"), "w", newline="\n") as f:
        json.dump(summary, f, indent=2, allow_nan=False)
        f.write("\n")

    # ---- legacy.csv (docs/metrics.md section 6, Jaccard-only run) -------------
    header = ["Image"]
    for c in range(S):
        header += [f"TP{c}", f"FP{c}", f"FN{c}", f"TN{c}", f"IOU{c}", f"TPw{c}", f"FPw{c}", f"FNw{c}", f"FWB{c}"]
    with open(os.path.join(args.out, "legacy.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for _, gt_name, counts in per_image:
            row = [gt_name]
            for tp, fp, fn, tn in counts:
                iou = ratio(tp, tp + fp + fn)
                row += [str(float(tp)), str(float(fp)), str(float(fn)), str(float(tn)),
                        str(0.0 if iou is None else float(iou))]
                row += [str(-1.0)] * 4
            w.writerow(row)

    # ---- README.md -------------------------------------------------------
    import PIL

    root_disp = args.root.rstrip("/")
    out_disp = args.out.rstrip("/")
    readme = f"""# Golden values for `{root_disp}`

Generated — do not edit by hand. Produced from the repository root with:

```sh
python3 scripts/golden_scores.py {root_disp} --classes {S} --out {out_disp}
```

(Python {sys.version.split()[0]}, numpy {np.__version__}, Pillow {PIL.__version__}.)
The counting in `scripts/golden_scores.py` is an independent NumPy
implementation of docs/metrics.md section 1 (one boolean map per class), not a port
of the Rust code.

- `per_image.csv` — `image,class,tp,fp,fn,tn,iou`, one row per image and class
  (class 0 included), images sorted by key (relative path without extension,
  plain string order). `iou = tp/(tp+fp+fn)` as Python `repr(float)`
  (shortest round-trip); empty cell when `tp+fp+fn = 0`.
- `summary.json` — counts summed over all {len(keys)} images first, then
  `jaccard = ΣTP/(ΣTP+ΣFP+ΣFN)`, `precision = ΣTP/(ΣTP+ΣFP)`,
  `recall = ΣTP/(ΣTP+ΣFN)`, `dice = 2ΣTP/(2ΣTP+ΣFP+ΣFN)`; `null` when the
  denominator is 0. Every division is a correctly rounded int/int division.
  `mean` = `math.fsum` of the defined values of classes 1..{S - 1} divided by
  their number (`null` if none); `pixel_accuracy = Σ_c ΣTP_c / total pixels`.
- `legacy.csv` — the legacy wide layout of docs/metrics.md section 6 for a
  Jaccard-only run: `Image` = annotation path relative to the annotation folder, with extension, every number
  as Python `str(float(x))`, `IOU` 0.0 where undefined, -1.0 in all
  `TPw/FPw/FNw/FWB` columns. The original evaluator's exact text formatting may
  differ; this file is what our spec says.
"""
    with open(os.path.join(args.out, "README.md"), "w", newline="\n") as f:
        f.write(readme)

    # ---- console table ---------------------------------------------------
    def fmt(x):
        return "  null " if x is None else f"{100 * x:6.2f}"

    print(f"{len(keys)} images, {total_pixels} pixels, pixel accuracy {fmt(summary['pixel_accuracy'])} %")
    print(f"{'id':>2} {'class':<11} {'ΣTP':>7} {'ΣFP':>7} {'ΣFN':>7}      J      P      R   Dice")
    for cl in classes:
        print(f"{cl['id']:>2} {cl['name']:<11} {cl['tp']:>7} {cl['fp']:>7} {cl['fn']:>7} "
              f"{fmt(cl['jaccard'])} {fmt(cl['precision'])} {fmt(cl['recall'])} {fmt(cl['dice'])}")
    print(f"   {'mean 1..' + str(S - 1):<35} {fmt(mean['jaccard'])} {fmt(mean['precision'])} "
          f"{fmt(mean['recall'])} {fmt(mean['dice'])}")


if __name__ == "__main__":
    main()
