#!/usr/bin/env python3
"""Per-pair cost of `affmetrics.Evaluator.update` next to the command line and
the Python evaluators it replaces (issue 12), in one run.

    python python/bench.py                      # 300 pairs, 3 runs each
    python python/bench.py --pairs 100 --repeat 1 --bin target/release/affmetrics

Needs the package installed in release mode (`pip install ./python`, or
`maturin develop --release` in python/), a release CLI (`cargo build
--release`; `--bin` to give another), and Pillow to generate the data once
(`scripts/make_dataset.py synthetic`: 640x480, 8 classes, UMD-like). Optional:
PySODMetrics (`py_sod_metrics`) and SciPy for the baselines; each is skipped
with a note when it is not importable (scripts/bench/requirements.txt pins
versions that work together).

What is timed (wall clock, one thread unless said):
  * `Evaluator.update(pred, gt, key)` per pair, all metrics, masks already in
    memory as uint16 (read in place) and as uint8 (converted in one pass);
  * `Evaluator.update` of the whole set as one (N, H, W) batch (rayon, every core);
  * `affmetrics score PRED GT --classes 8 --jobs 1 -q`, whole process, per pair
    (it also decodes the PNGs), and the same with `--metrics none` (decode and
    validate only) to give the CLI's compute-only time;
  * PySODMetrics `WeightedFmeasure.step` per class-image (class present in the
    annotation, one-vs-rest 0/255 maps, as scripts/bench/pysod_eval.py);
  * the NumPy/SciPy evaluator of scripts/bench/numpy_eval.py per pair.
It also checks that the Python results equal `score --json` (numbers).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import affmetrics

REPO = Path(__file__).resolve().parents[1]


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def ensure_data(root: Path, pairs: int) -> Path:
    tag = root / f"n{pairs}"
    if (tag / "gt").is_dir() and len(list((tag / "gt").iterdir())) == pairs:
        return tag
    log(f"generating {pairs} pairs (640x480, 8 classes) into {tag} ...")
    subprocess.run(
        [sys.executable, str(REPO / "scripts" / "make_dataset.py"), "synthetic", "--out", str(tag),
         "--count", str(pairs), "--width", "640", "--height", "480", "--classes", "8", "--seed", "1"],
        check=True, stdout=sys.stderr,
    )
    return tag


def timed(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pairs", type=int, default=300)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cache", default=os.environ.get("AFFMETRICS_PYBENCH_CACHE", "/tmp/affmetrics-pybench"))
    ap.add_argument("--bin", default=str(REPO / "target" / "release" / "affmetrics"))
    ap.add_argument("--pysod-pairs", type=int, default=20)
    ap.add_argument("--numpy-pairs", type=int, default=10)
    args = ap.parse_args(argv)

    data = ensure_data(Path(args.cache), args.pairs)
    pred_dir, gt_dir = data / "pred", data / "gt"
    names = sorted(p.name for p in gt_dir.iterdir())
    masks = [(Path(n).stem, affmetrics.read_mask(pred_dir / n), affmetrics.read_mask(gt_dir / n)) for n in names]
    masks8 = [(k, p.astype(np.uint8), g.astype(np.uint8)) for k, p, g in masks]
    n = len(masks)
    class_images = sum(int(np.count_nonzero(np.bincount(g.ravel(), minlength=8))) for _, _, g in masks)
    log(f"{n} pairs, {class_images} class-images; load average {os.getloadavg()[0]:.2f}")

    def loop(ms):
        def run():
            ev = affmetrics.Evaluator(num_classes=8)
            for k, p, g in ms:
                ev.update(p, g, key=k)
            run.result = ev
        return run

    rows = []
    res = {}
    u16 = loop(masks)
    t16, all16 = timed(u16, args.repeat)
    res["update_u16"] = t16 / n * 1e3
    u8 = loop(masks8)
    t8, _ = timed(u8, args.repeat)
    res["update_u8"] = t8 / n * 1e3
    preds = np.stack([p for _, p, _ in masks])
    gts = np.stack([g for _, _, g in masks])
    keys = [k for k, _, _ in masks]

    def batch():
        ev = affmetrics.Evaluator(num_classes=8)
        ev.update(preds, gts, keys=keys)
        batch.result = ev

    tb, _ = timed(batch, args.repeat)
    res["update_batch"] = tb / n * 1e3

    cli = Path(args.bin)
    cli_doc = None
    if cli.is_file():
        def run_cli(metrics):
            def f():
                subprocess.run([str(cli), "score", str(pred_dir), str(gt_dir), "--classes", "8", "--jobs", "1",
                                "-q", "--metrics", metrics, "--format", "json"], check=True, stdout=subprocess.DEVNULL)
            return f

        tc, _ = timed(run_cli("all"), args.repeat)
        tn, _ = timed(run_cli("none"), args.repeat)
        res["cli_all"] = tc / n * 1e3
        res["cli_none"] = tn / n * 1e3
        out = subprocess.run([str(cli), "score", str(pred_dir), str(gt_dir), "--classes", "8", "-q", "--format", "json"],
                             check=True, capture_output=True, text=True).stdout
        cli_doc = json.loads(out)
    else:
        log(f"no CLI at {cli}: build it with `cargo build --release` (CLI rows skipped)")

    try:
        from py_sod_metrics import WeightedFmeasure
    except Exception as e:  # noqa: BLE001 - any import failure means: skip
        log(f"PySODMetrics not importable ({type(e).__name__}: {e}); skipped")
        WeightedFmeasure = None
    if WeightedFmeasure is not None and args.pysod_pairs > 0:
        t_step, n_ci = 0.0, 0
        for _, p, g in masks[: args.pysod_pairs]:
            for c in range(8):
                y = g == c
                if not y.any():
                    continue
                g8, p8 = y.astype(np.uint8) * 255, (p == c).astype(np.uint8) * 255
                m = WeightedFmeasure(beta=1)
                t0 = time.perf_counter()
                m.step(p8, g8)
                t_step += time.perf_counter() - t0
                n_ci += 1
        res["pysod_per_class_image"] = t_step / n_ci * 1e3

    try:
        sys.path.insert(0, str(REPO / "scripts" / "bench"))
        import numpy_eval  # noqa: PLC0415

        sub = tempfile.mkdtemp(prefix="affm-npeval-")
        for d in ("pred", "gt"):
            os.makedirs(os.path.join(sub, d))
            for nm in names[: args.numpy_pairs]:
                os.link(data / d / nm, os.path.join(sub, d, nm))
        t0 = time.perf_counter()
        numpy_eval.evaluate(os.path.join(sub, "pred"), os.path.join(sub, "gt"), 8)
        res["numpy_eval"] = (time.perf_counter() - t0) / min(args.numpy_pairs, n) * 1e3
    except Exception as e:  # noqa: BLE001
        log(f"NumPy/SciPy evaluator skipped ({type(e).__name__}: {e})")

    # Same numbers as the CLI, or the timings mean nothing.
    same = None
    if cli_doc is not None:
        keys_ = ("images", "pixel_accuracy", "classes", "mean")
        same = all(u16.result.compute()[k] == cli_doc[k] == batch.result.compute()[k] for k in keys_)

    ci_per_pair = class_images / n
    print(f"## Evaluator.update, {n} pairs of 640x480, 8 classes ({class_images} class-images), median of {args.repeat}\n")
    print("| what | ms per pair |")
    print("|---|---:|")
    print(f"| `Evaluator.update`, all metrics, uint16 in place, 1 thread | {res['update_u16']:.3f} |")
    print(f"| `Evaluator.update`, all metrics, uint8 converted, 1 thread | {res['update_u8']:.3f} |")
    print(f"| `Evaluator.update` of one (N, H, W) batch, every core | {res['update_batch']:.3f} |")
    if "cli_all" in res:
        print(f"| `affmetrics score --jobs 1`, all metrics (whole process, decodes PNGs) | {res['cli_all']:.3f} |")
        print(f"| `affmetrics score --jobs 1 --metrics none` (decode + validate) | {res['cli_none']:.3f} |")
    if "pysod_per_class_image" in res:
        print(f"| PySODMetrics `WeightedFmeasure` ({args.pysod_pairs} pairs), per class-image | {res['pysod_per_class_image']:.2f} |")
    if "numpy_eval" in res:
        print(f"| NumPy/SciPy evaluator ({args.numpy_pairs} pairs) | {res['numpy_eval']:.1f} |")
    print()
    if "cli_all" in res:
        compute_only = res["cli_all"] - res["cli_none"]
        print(f"- update / CLI per pair: {res['update_u16'] / res['cli_all']:.2f}x (target <= 1.3x)")
        print(f"- update / CLI compute-only (all - none, no decoding): {res['update_u16'] / compute_only:.2f}x")
    if "pysod_per_class_image" in res:
        ours = res["update_u16"] / ci_per_pair
        print(f"- PySODMetrics per class-image / update per class-image: {res['pysod_per_class_image'] / ours:.0f}x")
    if "numpy_eval" in res:
        print(f"- NumPy/SciPy evaluator / update per pair: {res['numpy_eval'] / res['update_u16']:.0f}x")
    if same is not None:
        print(f"- Python results equal `score --json`: {'yes' if same else 'NO'}")
    print(f"\n(load average at the end {os.getloadavg()[0]:.2f}; affmetrics {affmetrics.__version__})")
    return 0 if same in (None, True) else 1


if __name__ == "__main__":
    sys.exit(main())
