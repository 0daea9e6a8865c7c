#!/usr/bin/env python3
"""Makes the Cityscapes-style and ADE20K-style fixtures of fixtures/semseg/.

    python3 scripts/make_semseg_fixtures.py fixtures/semseg

cityscapes/gt/*.png     annotations in train ids 0..18, void = 255
cityscapes/gt_labelids/ the same annotations in Cityscapes label ids 0..33
cityscapes/pred/*.png   predictions in train ids 0..18
cityscapes/labelid_to_trainid.csv   the official label id -> train id table
ade20k/gt/*.png         annotations 0..150 (0 = "other", ignored after
                        reduce_zero_label)
ade20k/pred/*.png       predictions in reduced ids 0..149

Masks are blobs of random rectangles and discs, predictions the annotations
with shifted, dropped and relabelled regions, so that every kind of error
(and classes never annotated, never predicted, or both) occurs. Seeded:
the same files every run.
"""

from __future__ import annotations

import os
import sys

import numpy as np
from PIL import Image

# Cityscapes label id -> train id (cityscapesScripts' labels.py table; 255 =
# not evaluated).
LABELID_TO_TRAINID = {
    0: 255, 1: 255, 2: 255, 3: 255, 4: 255, 5: 255, 6: 255, 7: 0, 8: 1, 9: 255,
    10: 255, 11: 2, 12: 3, 13: 4, 14: 255, 15: 255, 16: 255, 17: 5, 18: 255,
    19: 6, 20: 7, 21: 8, 22: 9, 23: 10, 24: 11, 25: 12, 26: 13, 27: 14, 28: 15,
    29: 255, 30: 255, 31: 16, 32: 17, 33: 18,
}


def blobs(rng: np.random.Generator, h: int, w: int, ids: list[int], n: int, base: int) -> np.ndarray:
    m = np.full((h, w), base, dtype=np.uint8)
    yy, xx = np.mgrid[0:h, 0:w]
    for _ in range(n):
        c = int(rng.choice(ids))
        if rng.random() < 0.5:
            y0, x0 = rng.integers(0, h), rng.integers(0, w)
            y1, x1 = y0 + rng.integers(2, h // 2), x0 + rng.integers(2, w // 2)
            m[y0:y1, x0:x1] = c
        else:
            cy, cx, r = rng.integers(0, h), rng.integers(0, w), rng.integers(2, 9)
            m[(yy - cy) ** 2 + (xx - cx) ** 2 <= r * r] = c
    return m


def corrupt(rng: np.random.Generator, gt: np.ndarray, valid: list[int], void: int | None) -> np.ndarray:
    p = gt.copy()
    if void is not None:
        # Void pixels get some class in the prediction.
        holes = p == void
        p[holes] = rng.choice(valid, size=int(holes.sum()))
    p = np.roll(p, shift=(int(rng.integers(-2, 3)), int(rng.integers(-2, 3))), axis=(0, 1))
    for _ in range(4):
        y0, x0 = rng.integers(0, p.shape[0]), rng.integers(0, p.shape[1])
        p[y0:y0 + rng.integers(2, 10), x0:x0 + rng.integers(2, 14)] = rng.choice(valid)
    noise = rng.random(p.shape) < 0.02
    p[noise] = rng.choice(valid, size=int(noise.sum()))
    return p


def save(path: str, m: np.ndarray) -> None:
    os.makedirs(os.path.dirname(path), exist_ok=True)
    Image.fromarray(m.astype(np.uint8), mode="L").save(path)


def main() -> None:
    out = sys.argv[1]
    rng = np.random.default_rng(20261215)
    trainid_to_labelid = {}
    for lid, tid in sorted(LABELID_TO_TRAINID.items()):
        trainid_to_labelid.setdefault(tid, lid)
    # Cityscapes-style: 6 images 64 x 48; classes 16..18 rare, 17 never.
    city_ids = [c for c in range(19) if c != 17]
    for i in range(6):
        gt = blobs(rng, 48, 64, city_ids + [255, 255], 14, base=0)
        pred = corrupt(rng, gt, city_ids[:-1], void=255)
        key = f"frankfurt_{i:06d}"
        save(f"{out}/cityscapes/gt/{key}.png", gt)
        save(f"{out}/cityscapes/pred/{key}.png", pred)
        lab = np.vectorize(trainid_to_labelid.get)(gt).astype(np.uint8)
        # Void spread over several label ids, as in real label-id masks.
        void = gt == 255
        lab[void] = rng.choice([0, 1, 4, 9, 14], size=int(void.sum()))
        save(f"{out}/cityscapes/gt_labelids/{key}.png", lab)
    with open(f"{out}/cityscapes/labelid_to_trainid.csv", "w") as f:
        f.write("from,to\n")
        for lid, tid in sorted(LABELID_TO_TRAINID.items()):
            f.write(f"{lid},{tid}\n")
    # ADE20K-style: 5 images 56 x 40; annotation 0 = other; 150 classes.
    ade_ids = list(range(1, 151))
    for i in range(5):
        gt = blobs(rng, 40, 56, list(rng.choice(ade_ids, size=12, replace=False)) + [0], 12, base=1)
        # Predictions are in reduced ids (annotation id - 1).
        reduced = np.where(gt == 0, 0, gt.astype(np.int64) - 1).astype(np.uint8)
        pred = corrupt(rng, reduced, list(range(0, 150, 7)) + [int(reduced[0, 0])], void=None)
        key = f"ADE_val_{i:08d}"
        save(f"{out}/ade20k/gt/{key}.png", gt)
        save(f"{out}/ade20k/pred/{key}.png", pred)


if __name__ == "__main__":
    main()
