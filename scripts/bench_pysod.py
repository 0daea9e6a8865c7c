#!/usr/bin/env python3
"""Time PySODMetrics' weighted F-measure on the masks of `bench/benches/kernels.rs`.

This script installs nothing. Once, in a virtual environment that sees the
system NumPy/SciPy:

    python3 -m venv --system-site-packages /tmp/pysod-venv
    /tmp/pysod-venv/bin/pip install pysodmetrics

then, from the repository root (after `cargo bench -p affmetrics-bench --bench kernels`, whose
criterion estimates it reads to print the speed-up):

    /tmp/pysod-venv/bin/python scripts/bench_pysod.py

The 640x480 label masks are generated here exactly as in bench/benches/kernels.rs
(integer arithmetic and splitmix64 only, so both languages get the same pixels):
a tool-like ellipse covering ~4.3 % of the image, class 1 (handle) and class 2
(blade) on background 0, and a prediction shifted, resized, split elsewhere,
with ragged edges. For each class, `WeightedFmeasure().step(pred, gt)` is
timed on the class's binary maps (uint8, 0/255), single thread, median of
--repeat runs. It also checks that PySODMetrics' value agrees with our SciPy
reference (`scripts/golden_fbeta.py`).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

H, W, SEED = 480, 640, 1
M64 = (1 << 64) - 1


def splitmix64(x: np.ndarray) -> np.ndarray:
    z = (x + np.uint64(0x9E3779B97F4A7C15)) & np.uint64(M64)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def inside(rr, cc, cy, cx, a, b):
    dr, dc = rr - cy, cc - cx
    return dr * dr * a * a + dc * dc * b * b <= a * a * b * b


def masks() -> tuple[np.ndarray, np.ndarray]:
    rr, cc = np.mgrid[0:H, 0:W].astype(np.int64)
    gt = np.where(inside(rr, cc, 240, 320, 110, 38), np.where(cc < 340, 1, 2), 0)
    side = np.where(cc < 330, 1, 2)
    pred = np.where(inside(rr, cc, 243, 316, 114, 35), side, 0)
    band = inside(rr, cc, 243, 316, 116, 37) & ~inside(rr, cc, 243, 316, 112, 33)
    with np.errstate(over="ignore"):
        h = splitmix64((np.uint64(SEED) << np.uint64(32)) + (rr * W + cc).astype(np.uint64))
    flip = band & (h % np.uint64(10) < np.uint64(3))
    pred = np.where(flip, np.where(pred != 0, 0, side), pred)
    return gt.astype(np.uint16), pred.astype(np.uint16)


def criterion_median_ms(name: str) -> float | None:
    """Median of a criterion bench from target/criterion, in ms."""
    path = os.path.join("target", "criterion", name.replace("/", "_"), "new", "estimates.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)["median"]["point_estimate"] / 1e6


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=30)
    ap.add_argument("--clock", choices=["wall", "cpu"], default="wall",
                    help="wall: time.perf_counter (what criterion measures); cpu: "
                         "time.process_time, steadier on a loaded machine")
    args = ap.parse_args(argv)
    clock = time.perf_counter if args.clock == "wall" else time.process_time
    try:
        from py_sod_metrics import WeightedFmeasure
    except ImportError:
        sys.exit("needs PySODMetrics: pip install pysodmetrics (see the docstring)")
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from golden_fbeta import weighted_fbeta

    gt, pred = masks()
    print(f"{W}x{H}; object pixels {np.count_nonzero(gt)} ({100 * np.count_nonzero(gt) / gt.size:.2f} %)")
    rows = []
    for c, bench in [(1, "fbeta/class 1 crop"), (2, "fbeta/class 2 crop"), (0, "fbeta/class 0 complement")]:
        g8 = ((gt == c) * 255).astype(np.uint8)
        p8 = ((pred == c) * 255).astype(np.uint8)
        m = WeightedFmeasure()
        m.step(p8, g8)  # warm-up
        times = []
        for _ in range(args.repeat):
            t0 = clock()
            m.step(p8, g8)
            times.append(clock() - t0)
        ours_ref = weighted_fbeta(gt == c, (pred == c).astype(np.float64))[5]
        diff = abs(m.weighted_fms[-1] - ours_ref)
        py_ms = statistics.median(times) * 1e3
        rust_ms = criterion_median_ms(bench)
        rows.append((c, py_ms, rust_ms, diff))
    print(f"{'class':>5} {'PySODMetrics ms':>16} {'affmetrics ms':>14} {'speed-up':>9} {'|F diff|':>9}")
    for c, py_ms, rust_ms, diff in rows:
        r = f"{rust_ms:14.3f} {py_ms / rust_ms:8.0f}x" if rust_ms else f"{'(no bench)':>14} {'':>9}"
        print(f"{c:5d} {py_ms:16.2f} {r} {diff:9.1e}")


if __name__ == "__main__":
    main()
