#!/usr/bin/env python3
"""`affmetrics sod` against PySODMetrics on a pred/gt folder pair that is not
the fixtures: every key of the JSON document, every per-image value and every
point of the curves, with the largest difference printed.

    python3 scripts/make_sod_fixtures.py --count 200 --width 320 --height 240 --seed 7 --out /tmp/sod_parity
    python3 scripts/check_sod_parity.py /tmp/sod_parity --affmetrics target/release/affmetrics

Needs pysodmetrics (see scripts/golden_sod.py, which it runs). Exits 1 if a
difference exceeds --tol (default 1e-12).
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root")
    ap.add_argument("--affmetrics", default="target/release/affmetrics")
    ap.add_argument("--tol", type=float, default=1e-12)
    ap.add_argument("--no-normalize", action="store_true")
    args = ap.parse_args()
    extra = ["--no-normalize"] if args.no_normalize else []
    with tempfile.TemporaryDirectory() as tmp:
        golden = os.path.join(tmp, "golden.json")
        subprocess.run([sys.executable, os.path.join(HERE, "golden_sod.py"), args.root, "--out", golden] + extra, check=True)
        g = json.load(open(golden))
        per_image, curves = os.path.join(tmp, "p.csv"), os.path.join(tmp, "c.csv")
        out = subprocess.run(
            [args.affmetrics, "sod", os.path.join(args.root, "pred"), os.path.join(args.root, "gt"),
             "-q", "--format", "json", "--per-image", per_image, "--curves", curves] + extra,
            check=True, capture_output=True, text=True)
        doc = json.loads(out.stdout)
        expected_keys = {"mae", "smeasure", "wfmeasure", "fmeasure", "emeasure", "images", "config", "input_sha256"}
        assert set(doc) == expected_keys, sorted(doc)
        diffs = []
        s = g["summary"]
        for k in ("mae", "smeasure", "wfmeasure"):
            diffs.append((abs(doc[k] - s[k]), k))
        for m in ("fmeasure", "emeasure"):
            for k in ("adaptive", "mean", "max"):
                diffs.append((abs(doc[m][k] - s[m][k]), f"{m}.{k}"))
        rows = list(csv.DictReader(open(per_image)))
        assert [r["image"] for r in rows] == [i["key"] for i in g["images"]]
        for r, i in zip(rows, g["images"]):
            for ours, theirs in (("mae", "mae"), ("smeasure", "sm"), ("wfmeasure", "wfm"),
                                 ("fm_adaptive", "fm_adaptive"), ("em_adaptive", "em_adaptive")):
                v = float(r[ours]) if r[ours] != "" else 0.0
                diffs.append((abs(v - i[theirs]), f"{i['key']} {ours}"))
        for t, r in enumerate(csv.DictReader(open(curves))):
            for k in ("precision", "recall", "fmeasure", "emeasure"):
                diffs.append((abs(float(r[k]) - g["curves"][k][t]), f"{k}[{t}]"))
        worst = max(diffs)
        print(f"{len(g['images'])} images, {len(diffs)} values compared; largest difference {worst[0]:.3g} ({worst[1]})")
        if g["ssim_nan_images"]:
            print(f"PySODMetrics' S-measure is NaN (patched to 0-weight quadrants) on: {', '.join(g['ssim_nan_images'])}")
        sys.exit(0 if worst[0] <= args.tol else 1)


if __name__ == "__main__":
    main()
