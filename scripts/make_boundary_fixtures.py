#!/usr/bin/env python3
"""Writes the boundary-metrics fixture: label masks (8-bit gray PNG) with
thin parts, parts on the image border, empty classes, ignore pixels (255)
and several classes, in sizes whose band width d of Boundary IoU rounds
half to even.

    python3 scripts/make_boundary_fixtures.py --out fixtures/boundary

Classes 0 (background) .. 3; 255 is the annotation's ignore id (also put
in a few prediction pixels, which then belong to no class). The images:

- thin      30x40  (H x W; diagonal 50): one-pixel lines, a diagonal, a
                   part touching the border, a 2-pixel handle.
- tie       75x100 (diagonal 125: 0.02 * 125 = 2.5 rounds to d = 2).
- classes   60x175 (diagonal 185: d = 4): adjacent classes, nested regions.
- empty     48x64  : the annotation is all background; the prediction has
                   an object; class 3 is in neither.
- ignore    30x40  : an ignore band across object boundaries.
- row       1x50   : a single row.
- column    7x1    : a single column.
- noise     50x50  : salt noise of the four classes.
- full      20x20  : one class everywhere in both masks.

Deterministic (seeded numpy Generator). Needs numpy and opencv-python-headless.
"""

import argparse
import os

import cv2
import numpy as np

IGNORE = 255


def thin():
    g = np.zeros((30, 40), np.uint8)
    g[5, 3:30] = 1            # one-pixel line
    g[10:25, 20] = 2          # one-pixel vertical line
    for i in range(12):       # diagonal
        g[12 + i, 2 + i] = 3
    g[0:6, 34:40] = 1         # touches the top and right border
    g[20:22, 25:38] = 2       # two-pixel handle
    p = g.copy()
    p[6, 3:30] = 1            # the line shifted by one row
    p[5, 3:30] = 0
    p[10:25, 21] = 2
    p[0:5, 33:40] = 1
    p[19:22, 25:36] = 2
    p[0, 0] = IGNORE
    return g, p


def tie(rng):
    g = np.zeros((75, 100), np.uint8)
    g[10:40, 10:50] = 1
    g[20:30, 50:90] = 2       # a handle out of the body
    g[50:75, 60:100] = 3      # in the bottom-right corner
    p = g.copy()
    p[12:41, 8:48] = 1
    p[20:29, 48:95] = 2
    p[52:75, 58:100] = 3
    flip = rng.random(g.shape) < 0.01
    p[flip] = rng.integers(0, 4, size=int(flip.sum()))
    return g, p


def classes(rng):
    g = np.zeros((60, 175), np.uint8)
    g[5:55, 5:80] = 1
    g[15:45, 20:60] = 2       # nested in class 1
    g[25:35, 30:50] = 3       # nested in class 2
    g[0:60, 100:175] = 2      # three borders
    g[10:50, 120:150] = 1
    p = np.roll(g, (2, -3), axis=(0, 1))
    noise = rng.random(g.shape) < 0.005
    p[noise] = 3
    return g, p


def empty():
    g = np.zeros((48, 64), np.uint8)
    p = g.copy()
    p[10:30, 20:40] = 1
    p[40:48, 0:10] = 2
    return g, p


def ignore():
    g = np.zeros((30, 40), np.uint8)
    g[5:25, 5:20] = 1
    g[5:25, 20:35] = 2
    g[12:18, :] = IGNORE      # across both objects and the border
    p = np.zeros_like(g)
    p[6:26, 4:21] = 1
    p[4:24, 21:36] = 2
    p[15, 10] = IGNORE
    return g, p


def row():
    g = np.zeros((1, 50), np.uint8)
    g[0, 10:20] = 1
    g[0, 30:45] = 2
    p = np.zeros_like(g)
    p[0, 12:22] = 1
    p[0, 30:50] = 2
    return g, p


def column():
    g = np.array([[0], [1], [1], [1], [0], [2], [2]], np.uint8)
    p = np.array([[1], [1], [1], [0], [0], [2], [3]], np.uint8)
    return g, p


def noise(rng):
    g = rng.integers(0, 4, size=(50, 50)).astype(np.uint8)
    g[rng.random(g.shape) < 0.05] = IGNORE
    p = g.copy()
    flip = rng.random(g.shape) < 0.3
    p[flip] = rng.integers(0, 4, size=int(flip.sum()))
    return g, p


def full():
    g = np.full((20, 20), 1, np.uint8)
    return g, g.copy()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    rng = np.random.default_rng(24)
    cases = {
        "thin": thin(),
        "tie": tie(rng),
        "classes": classes(rng),
        "empty": empty(),
        "ignore": ignore(),
        "row": row(),
        "column": column(),
        "noise": noise(rng),
        "full": full(),
    }
    for sub in ("gt", "pred"):
        os.makedirs(os.path.join(a.out, sub), exist_ok=True)
    for name, (g, p) in cases.items():
        assert g.shape == p.shape and g.dtype == p.dtype == np.uint8
        cv2.imwrite(os.path.join(a.out, "gt", name + ".png"), g)
        cv2.imwrite(os.path.join(a.out, "pred", name + ".png"), p)


if __name__ == "__main__":
    main()
