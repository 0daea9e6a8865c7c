#!/usr/bin/env python3
"""`Evaluator.update(logits, gt, argmax=True)` per batch against a NumPy
loop on the same batches: `logits.argmax(1)` then the per-image `bincount`
confusion matrix mmseg and torchmetrics compute, summed over the batch.

    python scripts/bench/logits_update.py                       # cityscapes-like and ade20k-like batches
    python scripts/bench/logits_update.py --repeat 10 --threads 1
    python scripts/bench/logits_update.py --only numpy --batches 20 --case ade20k-like

`--only numpy|affmetrics|setup` runs one side `--batches` times (no check,
nothing printed), so that a whole-command timer can pair the two sides on
the same batches (`setup` times the data generation and imports both share).

Needs the package installed in release mode (`pip install ./python`). The
data is random (fixed seed), generated in memory. Printed: milliseconds per
batch (best of --repeat, wall clock) for
  * numpy: argmax over C + bincount per image (the baseline);
  * numpy argmax alone (what a user would call before `update`);
  * Evaluator.update(logits, gt, argmax=True), metrics="jaccard" (the
    baseline's measures: the confusion counts) and metrics="all" (with
    weighted F-beta);
  * Evaluator.update(labels, gt) on numpy's uint16 argmax (the counting alone).
Both give the same confusion matrix; the script checks it.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np


def numpy_loop(logits, gts, classes, ignore):
    """The baseline: argmax, then one bincount per image (as mmseg's
    intersect_and_union), summed."""
    hist = np.zeros((classes, classes), np.int64)
    pred = logits.argmax(1)
    for p, g in zip(pred, gts):
        keep = g != ignore
        hist += np.bincount(classes * g[keep].astype(np.int64) + p[keep], minlength=classes * classes).reshape(
            classes, classes
        )
    return hist


def best_ms(f, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return 1000 * min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--threads", type=int, default=0, help="RAYON_NUM_THREADS (0: every core)")
    ap.add_argument("--only", choices=["numpy", "affmetrics", "setup"], help="run one side, silently")
    ap.add_argument("--batches", type=int, default=10, help="with --only: how many batch updates")
    ap.add_argument("--case", default="cityscapes-like", help="with --only: cityscapes-like or ade20k-like")
    args = ap.parse_args()
    if args.threads:
        os.environ["RAYON_NUM_THREADS"] = str(args.threads)
    import affmetrics  # after RAYON_NUM_THREADS is set

    rng = np.random.default_rng(0)
    cases = [("cityscapes-like", 8, 19, 256, 512), ("ade20k-like", 8, 150, 128, 128)]
    print(f"affmetrics {affmetrics.__version__}, {os.cpu_count()} cores, threads={args.threads or 'all'}, "
          f"best of {args.repeat}")
    if args.only:
        cases = [case for case in cases if case[0] == args.case]
        if not cases:
            ap.error(f"--case: {args.case!r} is not cityscapes-like or ade20k-like")
    for name, n, c, h, w in cases:
        logits = rng.standard_normal((n, c, h, w), dtype=np.float32)
        gts = rng.integers(0, c, size=(n, h, w)).astype(np.uint8 if c < 256 else np.uint16)
        gts[:, :4] = 255
        labels = logits.argmax(1).astype(np.uint16)

        def ev_update(metrics, pred, argmax):
            ev = affmetrics.Evaluator(num_classes=c, background=None, ignore_index=255, metrics=metrics,
                                      keep_per_image=False)
            ev.update(pred, gts, argmax=argmax)
            return ev

        if args.only:
            ev = affmetrics.Evaluator(num_classes=c, background=None, ignore_index=255, metrics="jaccard",
                                      keep_per_image=False)
            for _ in range(args.batches):
                if args.only == "numpy":
                    numpy_loop(logits, gts, c, 255)
                elif args.only == "affmetrics":
                    ev.update(logits, gts, argmax=True)
            return
        ref = numpy_loop(logits, gts, c, 255)
        ours = ev_update("jaccard", logits, True).confusion_matrix()[:, :c]
        assert (ours == ref).all(), "the confusion matrices differ"
        rows = [
            ("numpy argmax + bincount loop", lambda: numpy_loop(logits, gts, c, 255)),
            ("numpy argmax alone", lambda: logits.argmax(1)),
            ("update(logits, argmax=True) jaccard", lambda: ev_update("jaccard", logits, True)),
            ("update(logits, argmax=True) all", lambda: ev_update("all", logits, True)),
            ("update(uint16 labels) jaccard", lambda: ev_update("jaccard", labels, False)),
        ]
        print(f"\n{name}: batch of {n} x {c} x {h} x {w} float32 ({logits.nbytes / 2**20:.0f} MiB)")
        for label, f in rows:
            print(f"  {label:40s} {best_ms(f, args.repeat):9.1f} ms/batch")


if __name__ == "__main__":
    main()
