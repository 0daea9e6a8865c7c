#!/usr/bin/env python3
"""PNG label masks of every bit depth, colour type and interlace method that
affmetrics reads, written by a small independent encoder (zlib + struct, no
imaging library), with the labels each must decode to.

    python3 scripts/make_png_depths.py fixtures/png-depths
    python3 scripts/make_png_depths.py fuzz/seeds/png_mask --no-manifest

Writes <out>/<name>.png and (unless --no-manifest) <out>/expected.json:
{name: {"depth": d, "color": "gray"|"palette", "interlaced": bool,
"height": h, "width": w, "labels": [[...], ...]}}. Interlaced files use
Adam7; every scanline uses filter type 0. The label values are drawn from a
fixed-seed generator, so the files are reproducible.
"""

from __future__ import annotations

import json
import os
import random
import struct
import sys
import zlib

ADAM7 = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]


def chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def pack_row(values: list[int], depth: int) -> bytes:
    if depth == 16:
        return b"".join(struct.pack(">H", v) for v in values)
    if depth == 8:
        return bytes(values)
    per = 8 // depth
    out = bytearray()
    for i in range(0, len(values), per):
        byte = 0
        group = values[i : i + per]
        for j, v in enumerate(group):
            byte |= v << (8 - depth * (j + 1))
        out.append(byte)
    return bytes(out)


def encode(labels: list[list[int]], depth: int, palette: bool, interlaced: bool) -> bytes:
    h, w = len(labels), len(labels[0])
    color = 3 if palette else 0
    ihdr = struct.pack(">IIBBBBB", w, h, depth, color, 0, 0, 1 if interlaced else 0)
    raw = bytearray()
    passes = ADAM7 if interlaced else [(0, 0, 1, 1)]
    for x0, y0, dx, dy in passes:
        xs = list(range(x0, w, dx))
        if not xs:
            continue
        for y in range(y0, h, dy):
            raw.append(0)
            raw += pack_row([labels[y][x] for x in xs], depth)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
    if palette:
        n = 1 << depth
        plte = b"".join(bytes((i * 37 % 256, i * 91 % 256, i * 53 % 256)) for i in range(n))
        png += chunk(b"PLTE", plte)
    png += chunk(b"IDAT", zlib.compress(bytes(raw), 9)) + chunk(b"IEND", b"")
    return png


def main(argv: list[str]) -> None:
    out = argv[0]
    manifest = "--no-manifest" not in argv
    os.makedirs(out, exist_ok=True)
    rng = random.Random(13)
    expected = {}
    for depth in (1, 2, 4, 8, 16):
        for palette in (False, True):
            if palette and depth == 16:
                continue  # PNG has no 16-bit palette images
            for interlaced in (False, True):
                # Sizes that leave some Adam7 passes empty and cut bytes mid-row.
                for h, w in ((1, 1), (3, 5), (9, 11)):
                    top = min((1 << depth) - 1, 300)
                    labels = [[rng.randint(0, top) for _ in range(w)] for _ in range(h)]
                    name = f"d{depth}_{'pal' if palette else 'gray'}_{'adam7' if interlaced else 'plain'}_{h}x{w}"
                    with open(os.path.join(out, name + ".png"), "wb") as f:
                        f.write(encode(labels, depth, palette, interlaced))
                    expected[name] = {
                        "depth": depth,
                        "color": "palette" if palette else "gray",
                        "interlaced": interlaced,
                        "height": h,
                        "width": w,
                        "labels": labels,
                    }
    # The hostile review's case: an all-0 1-bit interlaced 8x8 mask, which a
    # dirty reused buffer decoded as all 1.
    labels = [[0] * 8 for _ in range(8)]
    name = "zeros_d1_gray_adam7_8x8"
    with open(os.path.join(out, name + ".png"), "wb") as f:
        f.write(encode(labels, 1, False, True))
    expected[name] = {"depth": 1, "color": "gray", "interlaced": True, "height": 8, "width": 8, "labels": labels}
    if manifest:
        with open(os.path.join(out, "expected.json"), "w") as f:
            json.dump(expected, f, indent=0, sort_keys=True)
            f.write("\n")
    print(f"wrote {len(expected)} PNG files to {out}")


if __name__ == "__main__":
    main(sys.argv[1:])
