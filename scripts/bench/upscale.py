#!/usr/bin/env python3
"""Upscale a benchmark set by an integer factor (nearest neighbour), for the
high-resolution rows of docs/performance.md.

Every pixel of `SRC/gt/*.png` and `SRC/pred/*.png` becomes a `factor × factor`
block (`np.repeat` along both axes), saved as an 8-bit gray PNG with zlib
level 1, as `scripts/make_dataset.py synthetic` saves the 640×480 set. The
masks keep their shapes, classes and disagreements, only with `factor²` times
the pixels, so the per-pixel cost of a command can be compared across sizes.

    python3 scripts/bench/upscale.py SRC DST --factor 3 [--limit N]

`scripts/bench/run.py --upscale 3` calls it on the cached set. Needs NumPy
and Pillow (the generator's own requirements).
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np
from PIL import Image


def upscale_set(src: str, dst: str, factor: int, limit: int | None) -> int:
    """Writes the upscaled pairs; returns how many."""
    names = sorted(os.listdir(os.path.join(src, "gt")))
    if limit is not None:
        names = names[:limit]
    for side in ("gt", "pred"):
        os.makedirs(os.path.join(dst, side), exist_ok=True)
        for name in names:
            a = np.array(Image.open(os.path.join(src, side, name)))
            if a.dtype != np.uint8 or a.ndim != 2:
                sys.exit(f"{os.path.join(src, side, name)}: not an 8-bit gray mask")
            big = np.repeat(np.repeat(a, factor, axis=0), factor, axis=1)
            Image.fromarray(big).save(os.path.join(dst, side, name), compress_level=1)
    return len(names)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src", help="a set with gt/ and pred/ (8-bit gray PNGs)")
    ap.add_argument("dst", help="where to write the upscaled gt/ and pred/")
    ap.add_argument("--factor", type=int, required=True, help="integer scale factor (>= 1)")
    ap.add_argument("--limit", type=int, help="only the first N pairs (sorted by name)")
    args = ap.parse_args(argv)
    if args.factor < 1:
        sys.exit("--factor must be at least 1")
    n = upscale_set(args.src, args.dst, args.factor, args.limit)
    print(f"wrote {n} pairs upscaled {args.factor}x to {args.dst}")


if __name__ == "__main__":
    main()
