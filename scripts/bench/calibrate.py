#!/usr/bin/env python3
"""Fits the cost model that picks the dense or the sparse F-beta evaluation.

    python3 scripts/bench/calibrate.py                 # 300 pairs of the bench set, ~1 min
    python3 scripts/bench/calibrate.py --pairs 1000 --data DIR   # DIR holds pred/ and gt/

Both evaluations follow the definition exactly (they agree within a few ulps:
the sparse one sums the 2-D kernel's taps, the dense one filters separably);
what the choice changes is the speed.
The model in src/metrics/fbeta/mod.rs picks dense when

    SPARSE_COST_MISSED * missed + SPARSE_COST_FALSE_POSITIVE * false_pos
        >= DENSE_COST_PER_PIXEL * crop_area

This script builds bench/src/bin/calibrate_fbeta.rs (release), which times
both evaluations on every class-image (one thread, fastest of --repeats), and
fits the three constants by least squares to the measured difference
sparse − dense (the work both share cancels out). It prints the fitted
constants (integers, in the code's units of about a nanosecond) and, on the
same class-images, the total time that the fitted rule, the constants now
in the code, "always dense", "always sparse" and the oracle (the faster of
the two for each class-image) would take. Standard library only.
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
MODEL_SRC = os.path.join(ROOT, "src", "metrics", "fbeta", "mod.rs")
NAMES = ("SPARSE_COST_MISSED", "SPARSE_COST_FALSE_POSITIVE", "DENSE_COST_PER_PIXEL")


def current_constants() -> tuple[int, int, int]:
    text = open(MODEL_SRC).read()
    return tuple(int(re.search(rf"const {n}: u64 = (\d+);", text).group(1)) for n in NAMES)


def solve3(a: list[list[float]], b: list[float]) -> list[float]:
    """Gaussian elimination with partial pivoting (3 × 3 normal equations)."""
    m = [row[:] + [v] for row, v in zip(a, b)]
    for i in range(3):
        p = max(range(i, 3), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        if m[i][i] == 0:
            raise SystemExit("calibrate.py: the measurements do not determine the constants")
        for r in range(i + 1, 3):
            f = m[r][i] / m[i][i]
            m[r] = [x - f * y for x, y in zip(m[r], m[i])]
    x = [0.0] * 3
    for i in (2, 1, 0):
        x[i] = (m[i][3] - sum(m[i][j] * x[j] for j in range(i + 1, 3))) / m[i][i]
    return x


def total(rows, rule) -> float:
    return sum(r["dense_ns"] if rule(r) else r["sparse_ns"] for r in rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default=os.path.join(os.environ.get("AFFMETRICS_BENCH_CACHE", "/tmp/affmetrics-bench"),
                                                  "synth-640x480-c8-s1"),
                    help="directory with pred/ and gt/ (default: the set scripts/bench/run.py generates)")
    ap.add_argument("--classes", type=int, default=8)
    ap.add_argument("--pairs", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--csv", help="also write the raw measurements here")
    args = ap.parse_args()
    if not os.path.isdir(os.path.join(args.data, "gt")):
        sys.exit(f"calibrate.py: {args.data}/gt not found: run scripts/bench/run.py --quick once, or give "
                 "--data (e.g. from scripts/make_dataset.py synthetic --out DIR)")
    print("[calibrate] building calibrate_fbeta (release) ...", file=sys.stderr)
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "affmetrics-bench", "--bin",
                    "calibrate_fbeta"], cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "calibrate_fbeta")
    print(f"[calibrate] timing {args.pairs} pairs ...", file=sys.stderr)
    out = subprocess.run([exe, os.path.join(args.data, "pred"), os.path.join(args.data, "gt"),
                          str(args.classes), str(args.pairs), str(args.repeats)],
                         check=True, capture_output=True, text=True).stdout
    if args.csv:
        with open(args.csv, "w") as f:
            f.write(out)
    rows = [{k: int(v) for k, v in r.items()} for r in csv.DictReader(io.StringIO(out))]
    rows = [r for r in rows if r["crop_area"] > 0]
    if len(rows) < 3:
        sys.exit("calibrate.py: too few class-images with a crop")
    # sparse − dense ≈ a·missed + b·false_pos − c·area, least squares.
    feats = [(r["missed"], r["false_pos"], -r["crop_area"]) for r in rows]
    diff = [r["sparse_ns"] - r["dense_ns"] for r in rows]
    ata = [[sum(f[i] * f[j] for f in feats) for j in range(3)] for i in range(3)]
    atb = [sum(f[i] * d for f, d in zip(feats, diff)) for i in range(3)]
    a, b, c = solve3(ata, atb)
    if min(a, b, c) <= 0:
        print(f"[calibrate] warning: a fitted constant is not positive ({a:.2f}, {b:.2f}, {c:.2f})",
              file=sys.stderr)
    # Integers in the code's units, with DENSE_COST_PER_PIXEL kept ≥ 8 for resolution.
    scale = max(1.0, 8.0 / c) if c > 0 else 1.0
    fitted = tuple(max(1, round(v * scale)) for v in (a, b, c))
    now = current_constants()

    def rule(k):
        return lambda r: k[0] * r["missed"] + k[1] * r["false_pos"] >= k[2] * r["crop_area"]

    oracle = sum(min(r["dense_ns"], r["sparse_ns"]) for r in rows)
    print(f"class-images: {len(rows)} (first {args.pairs} pairs of {args.data}, fastest of {args.repeats})")
    print(f"least-squares fit (ns): sparse − dense ≈ {a:.1f}·missed + {b:.1f}·false_pos − {c:.2f}·crop_area")
    print("\n| rule | constants (missed, false pos, per crop pixel) | total ms | × oracle |")
    print("|---|---|---:|---:|")
    for name, k in (("fitted", fitted), ("in the code now", now)):
        t = total(rows, rule(k))
        print(f"| {name} | {k[0]}, {k[1]}, {k[2]} | {t / 1e6:.1f} | {t / oracle:.3f} |")
    for name, f in (("always dense", lambda r: True), ("always sparse", lambda r: False)):
        t = total(rows, f)
        print(f"| {name} | – | {t / 1e6:.1f} | {t / oracle:.3f} |")
    print(f"| oracle (faster of the two, per class-image) | – | {oracle / 1e6:.1f} | 1.000 |")
    print("\nTo adopt the fit: in src/metrics/fbeta/mod.rs set " +
          ", ".join(f"{n} = {v}" for n, v in zip(NAMES, fitted)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
