#!/usr/bin/env python3
"""Independent golden outputs for `affmetrics rescale` / `occupancy` (docs/metrics.md §3, §4).

    python3 scripts/golden_rescale.py --out fixtures/rescale

Writes, under --out:

  input/masks/*     small odd-sized masks in every format rescale must keep
                    (8-bit gray, palette, 16-bit gray, 2-bit gray, .npy int64
                    Fortran order), seeded
  input/images/*    RGB / gray / RGBA PNG images of the same sizes, same keys
  expected/masks/<conv>/<set>/<key>.png        conv = centre | opencv
  expected/images/<interp>/<set>/<key>.png     interp = nearest | bilinear | area
  expected/umd-mini/<set>/<rel>.png            fixtures/umd-mini/gt rescaled (centre)
  expected/umd-mini/occupancy.csv              set,image,occupancy
  expected/umd-mini/occupancy_summary.csv      set,n,min,q1,median,q3,max,mean
  expected/boxstats.json                       numpy.percentile / numpy.mean cases
  README.md                                    this command and the versions used

Expected arrays are stored as 8-bit (or 16-bit) gray / RGB(A) PNGs: lossless,
compared pixel for pixel, whatever the input's format was.

The implementation is deliberately different from the Rust code: factors are
`fractions.Fraction`; nearest neighbour builds index vectors with NumPy integer
arithmetic and gathers with `np.ix_`; bilinear and area build dense per-axis
weight matrices of exact Fractions and apply them as matrix products of Python
integers (object arrays), rounding half up once at the end.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
from fractions import Fraction

import numpy as np
from PIL import Image

FACTORS = ["0.5", "2/3", "1", "1.5", "2"]


def parse_factor(s: str) -> Fraction:
    return Fraction(s)  # Fraction("2/3"), Fraction("1.5") == Fraction(3, 2)


def set_name(f: Fraction) -> str:
    milli = math.floor(f * 1000 + Fraction(1, 2))
    text = f"{milli // 1000}.{milli % 1000:03d}".rstrip("0").rstrip(".")
    return "x" + text


def geometry(n: int, f: Fraction) -> tuple[int, int]:
    """(resized length, shift): output x shows resized x + shift."""
    resized = math.floor(n * f + Fraction(1, 2))
    if resized >= n:
        return resized, (resized - n) // 2
    return resized, -((n - resized) // 2)


def valid_positions(n: int, f: Fraction) -> tuple[np.ndarray, np.ndarray]:
    """Output positions showing content, and the resized index they show."""
    resized, shift = geometry(n, f)
    x = np.arange(n, dtype=np.int64)
    d = x + shift
    keep = (d >= 0) & (d < resized)
    return x[keep], d[keep]


def nearest_index(n: int, f: Fraction, conv: str) -> tuple[np.ndarray, np.ndarray]:
    x, d = valid_positions(n, f)
    p, q = f.numerator, f.denominator
    if conv == "centre":
        src = ((2 * d + 1) * q) // (2 * p)
    else:  # opencv
        src = (d * q) // p
    return x, np.minimum(src, n - 1)


def nearest(arr: np.ndarray, f: Fraction, conv: str, pad) -> np.ndarray:
    h, w = arr.shape[:2]
    out = np.empty_like(arr)
    out[...] = pad
    ys, sy = nearest_index(h, f, conv)
    xs, sx = nearest_index(w, f, conv)
    out[np.ix_(ys, xs)] = arr[np.ix_(sy, sx)]
    return out


def bilinear_matrix(n: int, f: Fraction) -> tuple[np.ndarray, list[list[Fraction]]]:
    xs, ds = valid_positions(n, f)
    rows = []
    for d in ds:
        c = (Fraction(int(d)) + Fraction(1, 2)) / f - Fraction(1, 2)
        c = min(max(c, Fraction(0)), Fraction(n - 1))
        i0 = math.floor(c)
        t = c - i0
        row = [Fraction(0)] * n
        row[i0] += 1 - t
        if t:
            row[i0 + 1] += t
        rows.append(row)
    return xs, rows


def area_matrix(n: int, f: Fraction) -> tuple[np.ndarray, list[list[Fraction]]]:
    xs, ds = valid_positions(n, f)
    rows = []
    for d in ds:
        lo, hi = Fraction(int(d)) / f, min(Fraction(int(d) + 1) / f, Fraction(n))
        row = []
        for i in range(n):
            overlap = min(hi, Fraction(i + 1)) - max(lo, Fraction(i))
            row.append(max(overlap, Fraction(0)))
        total = sum(row)
        rows.append([v / total for v in row])
    return xs, rows


def smooth(img: np.ndarray, f: Fraction, kind: str) -> np.ndarray:
    """img: H x W x C integers. Exact (Fraction) separable weighting, then
    round half up once."""
    h, w, c = img.shape
    make = bilinear_matrix if kind == "bilinear" else area_matrix
    ys, wy = make(h, f)
    xs, wx = make(w, f)
    out = np.zeros_like(img)
    if len(ys) == 0 or len(xs) == 0:
        return out
    wy = np.array(wy, dtype=object)  # len(ys) x h
    wx = np.array(wx, dtype=object)  # len(xs) x w
    for ch in range(c):
        plane = img[:, :, ch].astype(object)
        res = wy.dot(plane).dot(wx.T)
        rounded = np.vectorize(lambda v: math.floor(v + Fraction(1, 2)))(res)
        out[np.ix_(ys, xs, [ch])] = rounded.astype(img.dtype)[:, :, None]
    return out


def rescale_image(img: np.ndarray, f: Fraction, interp: str) -> np.ndarray:
    if f == 1:
        return img.copy()
    if interp == "nearest":
        return nearest(img, f, "centre", 0)
    return smooth(img, f, interp)


# ---------------------------------------------------------------- fixtures ---


def blocky_labels(rng: np.random.Generator, h: int, w: int, ids: list[int]) -> np.ndarray:
    """Random labels with some structure: random rectangles over a background."""
    lab = np.full((h, w), ids[0], dtype=np.int64)
    for _ in range(6):
        y0, x0 = rng.integers(0, h), rng.integers(0, w)
        y1, x1 = y0 + rng.integers(1, max(2, h // 2)), x0 + rng.integers(1, max(2, w // 2))
        lab[y0:y1, x0:x1] = rng.choice(ids[1:])
    # and a few single pixels, which nearest neighbour may drop or keep
    for _ in range(3):
        lab[rng.integers(0, h), rng.integers(0, w)] = rng.choice(ids[1:])
    return lab


def save_gray(arr: np.ndarray, path: str, bits: int = 8) -> None:
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if bits == 16:
        Image.fromarray(arr.astype(np.uint16)).save(path)  # mode I;16
    else:
        Image.fromarray(arr.astype(np.uint8)).save(path)


def save_2bit(arr: np.ndarray, path: str) -> None:
    """A 2-bit grayscale PNG, written with the minimal PNG encoder below."""
    import struct
    import zlib

    h, w = arr.shape
    raw = b""
    for row in arr.astype(np.uint8):
        buf = bytearray((w * 2 + 7) // 8)
        for i, v in enumerate(row):
            buf[i // 4] |= int(v) << (6 - 2 * (i % 4))
        raw += b"\x00" + bytes(buf)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 2, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    with open(path, "wb") as fh:
        fh.write(png)


def make_inputs(out: str) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """(key, mask file name, labels, image HxWxC uint8) for the small fixtures."""
    rng = np.random.default_rng(20241007)
    mdir, idir = os.path.join(out, "input", "masks"), os.path.join(out, "input", "images")
    os.makedirs(mdir, exist_ok=True)
    os.makedirs(idir, exist_ok=True)
    cases = []
    specs = [
        ("a", 9, 7, [0, 1, 2, 3], "gray8", 3),
        ("b", 10, 6, [0, 2, 5], "palette", 3),
        ("c", 13, 11, [0, 7, 300, 1000], "gray16", 1),
        ("d", 17, 5, [0, 1, 3], "npy", 4),
        ("e", 31, 23, [0, 1, 2], "gray2", 3),
    ]
    for key, w, h, ids, fmt, channels in specs:
        lab = blocky_labels(rng, h, w, ids)
        img = rng.integers(0, 256, size=(h, w, channels), dtype=np.int64)
        # smooth-ish gradient plus noise so the filters differ visibly
        yy, xx = np.mgrid[0:h, 0:w]
        img[:, :, 0] = (xx * 255) // max(1, w - 1)
        img = img.astype(np.uint8)
        if fmt == "gray8":
            name = f"{key}.png"
            save_gray(lab, os.path.join(mdir, name))
        elif fmt == "palette":
            name = f"{key}.png"
            im = Image.frombytes("P", (w, h), lab.astype(np.uint8).tobytes())
            pal = []
            for i in range(8):
                pal += [(37 * i) % 256, (91 * i) % 256, (53 * i) % 256]
            im.putpalette(pal)  # 8 entries: a small palette the output must keep
            im.save(os.path.join(mdir, name))
        elif fmt == "gray16":
            name = f"{key}.png"
            save_gray(lab, os.path.join(mdir, name), bits=16)
        elif fmt == "gray2":
            name = f"{key}.png"
            save_2bit(lab, os.path.join(mdir, name))
        else:
            name = f"{key}.npy"
            np.save(os.path.join(mdir, name), np.asfortranarray(lab.astype(np.int64)))
        Image.fromarray(img[:, :, 0] if channels == 1 else img).save(os.path.join(idir, f"{key}.png"))
        cases.append((key, name, lab, img))
    return cases


def read_label(path: str) -> np.ndarray:
    if path.endswith(".npy"):
        return np.load(path).astype(np.int64)
    im = Image.open(path)
    return np.array(im).astype(np.int64)  # mode P -> indices, I;16 -> values


def save_expected_mask(arr: np.ndarray, path: str) -> None:
    save_gray(arr, path, bits=16 if arr.max(initial=0) > 255 else 8)


def save_expected_image(img: np.ndarray, path: str) -> None:
    os.makedirs(os.path.dirname(path), exist_ok=True)
    data = img[:, :, 0] if img.shape[2] == 1 else img
    Image.fromarray(data.astype(np.uint8)).save(path)  # L, LA, RGB or RGBA


def py_float(x: float) -> str:
    return repr(float(x))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="fixtures/rescale")
    ap.add_argument("--umd-mini", default="fixtures/umd-mini/gt")
    args = ap.parse_args(argv)
    factors = [parse_factor(s) for s in FACTORS]
    exp = os.path.join(args.out, "expected")

    # 1. small fixtures: masks (both conventions) and images (three filters)
    for key, name, lab, img in make_inputs(args.out):
        back = read_label(os.path.join(args.out, "input", "masks", name))
        if key == "e":  # Pillow scales 2-bit gray to 0..255 (x85); affmetrics reads raw 0..3
            back = back // 85
        assert (back == lab).all(), f"{name} did not round-trip"
        for f in factors:
            for conv in ("centre", "opencv"):
                res = lab.copy() if f == 1 else nearest(lab, f, conv, 0)
                save_expected_mask(res, os.path.join(exp, "masks", conv, set_name(f), f"{key}.png"))
            for interp in ("nearest", "bilinear", "area"):
                res = rescale_image(img.astype(np.int64), f, interp)
                save_expected_image(res, os.path.join(exp, "images", interp, set_name(f), f"{key}.png"))

    # 2. the umd-mini annotations: rescaled masks and occupancy tables
    files = []
    for dirpath, dirnames, filenames in os.walk(args.umd_mini):
        dirnames.sort()
        for fn in sorted(filenames):
            if fn.lower().endswith((".png", ".npy")):
                full = os.path.join(dirpath, fn)
                files.append((os.path.relpath(full, args.umd_mini).replace(os.sep, "/"), full))
    files.sort(key=lambda t: os.path.splitext(t[0])[0])
    sets = [("original", None)] + [(set_name(f), f) for f in factors]
    occ: dict[str, list[tuple[str, float]]] = {s: [] for s, _ in sets}
    for rel, full in files:
        lab = read_label(full)
        for sname, f in sets:
            res = lab if f is None or f == 1 else nearest(lab, f, "centre", 0)
            if f is not None:
                save_expected_mask(res, os.path.join(exp, "umd-mini", sname, os.path.splitext(rel)[0] + ".png"))
            objects = np.count_nonzero(res != 0)  # every non-background class
            occ[sname].append((rel, 100 * objects / res.size))
    os.makedirs(os.path.join(exp, "umd-mini"), exist_ok=True)
    with open(os.path.join(exp, "umd-mini", "occupancy.csv"), "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["set", "image", "occupancy"])
        for sname, _ in sets:
            for rel, v in occ[sname]:
                w.writerow([sname, rel, py_float(v)])
    with open(os.path.join(exp, "umd-mini", "occupancy_summary.csv"), "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["set", "n", "min", "q1", "median", "q3", "max", "mean"])
        for sname, _ in sets:
            v = np.array([x for _, x in occ[sname]])
            pct = np.percentile(v, [0, 25, 50, 75, 100])
            w.writerow([sname, len(v)] + [py_float(x) for x in pct] + [py_float(np.mean(v))])

    # 3. box statistics against numpy.percentile (type 7, the default)
    rng = np.random.default_rng(7)
    cases = []
    for n in [1, 2, 3, 4, 5, 7, 10, 20, 33, 100]:
        for kind in ("uniform", "ties", "skewed"):
            if kind == "uniform":
                v = rng.uniform(0, 100, n)
            elif kind == "ties":
                v = rng.integers(0, 4, n).astype(float) * 2.5
            else:
                v = rng.exponential(3.0, n)
            pct = np.percentile(v, [0, 25, 50, 75, 100])
            q1, q3 = pct[1], pct[3]
            iqr = q3 - q1
            lo = v[v >= q1 - 1.5 * iqr].min()
            hi = v[v <= q3 + 1.5 * iqr].max()
            # Numbers as repr strings: JSON readers do not all round-trip floats exactly.
            cases.append({
                "values": [py_float(x) for x in v],
                "percentiles": [py_float(x) for x in pct],
                "mean": py_float(np.mean(v)),
                "tukey": [py_float(lo), py_float(hi)],
            })
    with open(os.path.join(exp, "boxstats.json"), "w") as fh:
        json.dump({"cases": cases}, fh, indent=1)
        fh.write("\n")

    with open(os.path.join(args.out, "README.md"), "w") as fh:
        import PIL

        fh.write(README.format(numpy=np.__version__, pillow=PIL.__version__, python=sys.version.split()[0]))


README = """# rescale — fixtures and golden outputs

Generated — do not edit by hand. Regenerate from the repository root with:

```sh
python3 scripts/golden_rescale.py --out fixtures/rescale
```

(generated with Python {python}, numpy {numpy}, Pillow {pillow}; seeds 20241007 and 7.)

- `input/masks/` — small odd-sized masks, one per format that `rescale` must keep:
  `a.png` 9×7 8-bit gray, `b.png` 10×6 palette (8 entries, which Pillow writes as a 4-bit palette PNG), `c.png` 13×11 16-bit gray
  (ids up to 1000), `d.npy` 17×5 int64 Fortran order, `e.png` 31×23 2-bit gray.
- `input/images/` — images with the same keys: `a`, `b`, `e` RGB, `c` gray, `d` RGBA (PNG).
- `expected/masks/<centre|opencv>/<set>/<key>.png` — the masks rescaled by
  0.5, 2/3, 1, 1.5, 2 (sets `x0.5 x0.667 x1 x1.5 x2`), nearest neighbour with the
  pixel-centre (`floor((2d+1)q/2p)`) or OpenCV (`floor(dq/p)`) convention, pad 0.
- `expected/images/<nearest|bilinear|area>/<set>/<key>.png` — the images, each filter.
- `expected/umd-mini/<set>/…` — `fixtures/umd-mini/gt` rescaled (pixel-centre), and
  `occupancy.csv` / `occupancy_summary.csv` for the default object set (every class but 0),
  box statistics by `numpy.percentile` and `numpy.mean`.
- `expected/boxstats.json` — random value sets with `numpy.percentile(v, [0, 25, 50, 75, 100])`,
  `numpy.mean(v)` and Tukey whiskers (most extreme values within 1.5·IQR of the quartiles),
  every number a string holding Python's `repr(float)`.

Expected arrays are stored as lossless PNGs (8-bit, or 16-bit where ids exceed 255) and are
compared pixel for pixel; the file formats of the outputs are checked separately.
The Python implementation uses `fractions.Fraction` factors, NumPy index vectors for nearest
neighbour and dense exact weight matrices for bilinear / area, so it checks the Rust code
rather than mirroring it.
"""


if __name__ == "__main__":
    main()
