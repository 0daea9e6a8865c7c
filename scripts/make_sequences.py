#!/usr/bin/env python3
"""A small video-like test set for the sequence-aware statistics
(`--group-by`, docs/statistics.md): 12 sequences of 8 frames, 40x30 label
masks, classes 0 background, 1 object, 2 hand.

Run from the repository root (numpy, Pillow):

    python3 scripts/make_sequences.py --out fixtures/sequences

Within a sequence the frames are near-duplicates: the annotation moves by at
most a pixel from frame to frame and the prediction errs the same way in
every frame (a per-sequence offset and size error), so the frames are far
from independent and the spread of the dataset-level values comes from the
sequences. Two "models" share the annotations:

  gt/seqSS/FFFF.png      annotations
  pred_a/seqSS/FFFF.png  model A
  pred_b/seqSS/FFFF.png  model B: A's errors changed per sequence (offset
                         one pixel smaller and size error halved in nine
                         sequences, one pixel larger and x1.4 in three), so
                         the per-frame differences B - A are correlated
                         within sequences

Everything is drawn from one seeded numpy Generator; 8-bit grayscale PNGs.
`scripts/golden_block_bootstrap.py` computes the reference statistics from
these masks.
"""

from __future__ import annotations

import argparse
import os

import numpy as np
from PIL import Image

SEQUENCES = 12
FRAMES = 8
W, H = 40, 30
SEED = 20261215


def ellipse(cx: float, cy: float, a: float, b: float) -> np.ndarray:
    y, x = np.mgrid[0:H, 0:W]
    return ((x - cx) / max(a, 0.5)) ** 2 + ((y - cy) / max(b, 0.5)) ** 2 <= 1.0


def rect(x0: int, y0: int, w: int, h: int) -> np.ndarray:
    m = np.zeros((H, W), dtype=bool)
    m[max(y0, 0) : max(y0 + h, 0), max(x0, 0) : max(x0 + w, 0)] = True
    return m


def frame(obj: np.ndarray, hand: np.ndarray | None) -> np.ndarray:
    m = np.zeros((H, W), dtype=np.uint8)
    m[obj] = 1
    if hand is not None:
        m[hand] = 2
    return m


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(SEED)
    # Which sequences B does better on (9) and worse on (3).
    better = set(rng.permutation(SEQUENCES)[:9].tolist())
    for s in range(SEQUENCES):
        cx, cy = rng.uniform(14, 26), rng.uniform(11, 19)
        a, b = rng.uniform(4, 9), rng.uniform(3, 7)
        vx, vy = rng.uniform(-0.5, 0.5, 2)
        has_hand = rng.random() < 0.7
        hx, hy = int(rng.integers(2, 10)), int(rng.integers(2, 8))
        # Model A's errors in this sequence: offset and size of the object,
        # a hand box off by a few pixels, sometimes a false object blob.
        dx, dy = rng.integers(-3, 4, 2)
        grow = rng.uniform(-1.5, 2.0)
        hdx = int(rng.integers(-2, 3))
        blob = rng.random() < 0.4
        bx, by = int(rng.integers(30, 36)), int(rng.integers(2, 24))
        # Model B: the offset shrinks (better) or grows (worse) by a pixel.
        step = -1 if s in better else 1
        bdx = dx + step * (1 if dx >= 0 else -1) if dx != 0 else step
        bgrow = grow * (0.5 if s in better else 1.4)
        for f in range(FRAMES):
            jx, jy = cx + vx * f, cy + vy * f
            gt_obj = ellipse(jx, jy, a, b)
            gt_hand = rect(int(jx - a) - hx, int(jy) - 2, hx + 2, hy) if has_hand else None
            a_obj = ellipse(jx + dx, jy + dy, a + grow, b + grow)
            b_obj = ellipse(jx + bdx, jy + dy, a + bgrow, b + bgrow)
            if blob:
                a_obj = a_obj | rect(bx, by, 3, 3)
                b_obj = b_obj | rect(bx, by, 3, 3)
            p_hand = None
            if has_hand:
                p_hand = rect(int(jx - a) - hx + hdx, int(jy) - 2, hx + 2, hy)
            key = f"seq{s + 1:02d}/{f + 1:04d}.png"
            for side, m in (
                ("gt", frame(gt_obj, gt_hand)),
                ("pred_a", frame(a_obj, p_hand)),
                ("pred_b", frame(b_obj, p_hand)),
            ):
                path = os.path.join(args.out, side, key)
                os.makedirs(os.path.dirname(path), exist_ok=True)
                Image.fromarray(m, mode="L").save(path, optimize=True)


if __name__ == "__main__":
    main()
