#!/usr/bin/env python3
"""Deterministic generator of UMD-like label-mask datasets for affmetrics.

Two modes:

  fixture    the small bundled test dataset (fixtures/umd-mini): 20 hand-specified
             pairs at 160x120 that together cover every special case the metrics
             must handle (empty annotation, empty prediction, classes that are
             never predicted / never annotated / absent everywhere, border
             objects, a perfect prediction) and every input format the readers
             accept (8-bit gray PNG, palette PNG, 16-bit gray PNG, .npy int64 and
             uint8).

      python3 scripts/make_dataset.py fixture --out fixtures/umd-mini

  synthetic  a larger random UMD-like set for benchmarks: gt/NNNNNN.png and
             pred/NNNNNN.png, 8-bit gray PNG, 1-3 objects per image, each
             covering ~0.5-5 % of the image, imperfect predictions.

      python3 scripts/make_dataset.py synthetic --count 1000 --width 640 \
          --height 480 --classes 8 --seed 1 --out /tmp/umd1k

Everything is drawn with seeded numpy Generators, so the same command gives
the same label arrays (and, with the same zlib, byte-identical files).
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import struct
import sys
import time
from dataclasses import dataclass, field

import numpy as np
from PIL import Image

UMD_NAMES = ["background", "grasp", "cut", "scoop", "contain", "pound", "support", "wrap-grasp"]
BG, GRASP, CUT, SCOOP, CONTAIN, POUND, SUPPORT, WRAP = range(8)

# --------------------------------------------------------------------------
# Object templates.  A part is (kind, ox, oy, a, b, dtheta, cls) in the object's
# own frame (units of the object scale s): kind 'rect' (half-sizes a, b) or
# 'ell' (semi-axes a, b), centred at (ox, oy), rotated by dtheta relative to the
# object.  Parts are painted in order, later parts over earlier ones.
# --------------------------------------------------------------------------
TEMPLATES: dict[str, list[tuple]] = {
    "knife": [
        ("rect", -0.55, 0.00, 0.40, 0.08, 0.0, GRASP),
        ("rect", 0.35, 0.00, 0.50, 0.11, 0.0, CUT),
        ("ell", 0.85, 0.00, 0.15, 0.11, 0.0, CUT),
    ],
    "mug": [
        ("rect", 0.00, 0.00, 0.45, 0.55, 0.0, WRAP),
        ("ell", 0.00, -0.55, 0.45, 0.12, 0.0, CONTAIN),
        ("ell", 0.60, 0.00, 0.15, 0.30, 0.0, GRASP),
    ],
    "hammer": [
        ("rect", -0.15, 0.00, 0.75, 0.07, 0.0, GRASP),
        ("rect", 0.65, 0.00, 0.14, 0.38, 0.0, POUND),
    ],
    "spoon": [
        ("rect", -0.30, 0.00, 0.55, 0.05, 0.0, GRASP),
        ("ell", 0.50, 0.00, 0.28, 0.15, 0.0, SCOOP),
    ],
    "trowel": [
        ("rect", -0.50, 0.00, 0.40, 0.07, 0.0, GRASP),
        ("ell", 0.40, 0.00, 0.50, 0.22, 0.0, SCOOP),
    ],
    "turner": [
        ("rect", -0.35, 0.00, 0.55, 0.06, 0.0, GRASP),
        ("rect", 0.50, 0.00, 0.30, 0.22, 0.0, SUPPORT),
    ],
    "ladle": [
        ("rect", -0.30, 0.00, 0.60, 0.05, 0.0, GRASP),
        ("ell", 0.55, 0.00, 0.30, 0.28, 0.0, CONTAIN),
    ],
    "scissors": [
        ("ell", -0.60, -0.18, 0.22, 0.14, 0.0, GRASP),
        ("ell", -0.60, 0.18, 0.22, 0.14, 0.0, GRASP),
        ("rect", 0.25, -0.05, 0.55, 0.05, -0.08, CUT),
        ("rect", 0.25, 0.05, 0.55, 0.05, 0.08, CUT),
    ],
    "cup": [
        ("ell", 0.00, 0.05, 0.40, 0.50, 0.0, WRAP),
        ("ell", 0.00, -0.40, 0.38, 0.12, 0.0, CONTAIN),
    ],
    "bowl": [
        ("ell", 0.00, 0.10, 0.60, 0.30, 0.0, WRAP),
        ("ell", 0.00, -0.05, 0.55, 0.15, 0.0, CONTAIN),
    ],
}

# Plausible confusions of a predictor (gt class -> predicted class).
CONFUSIONS = {
    GRASP: [WRAP, CUT],
    CUT: [GRASP, SUPPORT],
    SCOOP: [CONTAIN, SUPPORT],
    CONTAIN: [SCOOP, WRAP],
    POUND: [GRASP, SUPPORT],
    SUPPORT: [CUT, SCOOP],
    WRAP: [CONTAIN, GRASP],
}


@dataclass
class Obj:
    template: str
    cx: float
    cy: float
    theta: float  # radians
    s: float  # scale in pixels
    class_map: dict[int, int] = field(default_factory=dict)  # applied when painting


def paint_part(lab: np.ndarray, kind: str, cx: float, cy: float, a: float, b: float,
               theta: float, cls: int, only_inside: np.ndarray | None = None) -> None:
    """Paint an oriented rectangle/ellipse of class `cls` into `lab` (in place).

    Pixel (row y, column x) has centre (x, y).  Only the bounding box is touched
    and everything is clipped at the image border.  If `only_inside` is given,
    only pixels where it is True are painted.
    """
    h, w = lab.shape
    a = max(a, 0.5)
    b = max(b, 0.5)
    r = math.hypot(a, b)
    x0, x1 = max(0, int(math.floor(cx - r))), min(w, int(math.ceil(cx + r)) + 1)
    y0, y1 = max(0, int(math.floor(cy - r))), min(h, int(math.ceil(cy + r)) + 1)
    if x0 >= x1 or y0 >= y1:
        return
    dx = np.arange(x0, x1, dtype=np.float64)[None, :] - cx
    dy = np.arange(y0, y1, dtype=np.float64)[:, None] - cy
    c, s = math.cos(theta), math.sin(theta)
    u = dx * c + dy * s
    v = -dx * s + dy * c
    if kind == "ell":
        m = (u / a) ** 2 + (v / b) ** 2 <= 1.0
    else:
        m = (np.abs(u) <= a) & (np.abs(v) <= b)
    if only_inside is not None:
        m &= only_inside[y0:y1, x0:x1]
    lab[y0:y1, x0:x1][m] = cls


def paint_object(lab: np.ndarray, o: Obj, part_jitter: list[tuple] | None = None) -> None:
    c, s = math.cos(o.theta), math.sin(o.theta)
    for i, (kind, ox, oy, a, b, dth, cls) in enumerate(TEMPLATES[o.template]):
        jx = jy = ja = jb = jt = 0.0
        if part_jitter is not None:
            jx, jy, ja, jb, jt = part_jitter[i]
        px = o.cx + (ox * c - oy * s) * o.s + jx
        py = o.cy + (ox * s + oy * c) * o.s + jy
        cls = o.class_map.get(cls, cls)
        paint_part(lab, kind, px, py, a * o.s * (1 + ja), b * o.s * (1 + jb), o.theta + dth + jt, cls)


def render(h: int, w: int, objs: list[Obj]) -> np.ndarray:
    lab = np.zeros((h, w), dtype=np.uint8)
    for o in objs:
        paint_object(lab, o)
    return lab


def template_unit_area(name: str) -> float:
    """Pixel area of a template at scale 1 (measured at scale 100)."""
    lab = render(400, 400, [Obj(name, 200.0, 200.0, 0.0, 100.0)])
    return np.count_nonzero(lab) / 100.0 ** 2


# --------------------------------------------------------------------------
# Prediction imperfections
# --------------------------------------------------------------------------
def boundary_noise(lab: np.ndarray, rng: np.random.Generator, p: float) -> np.ndarray:
    """Ragged edges: each pixel on a label boundary takes, with probability p,
    the label of one of its 4-neighbours (so no new class is introduced)."""
    if p <= 0:
        return lab
    out = lab.copy()
    up = np.empty_like(lab); up[1:] = lab[:-1]; up[0] = lab[0]
    down = np.empty_like(lab); down[:-1] = lab[1:]; down[-1] = lab[-1]
    left = np.empty_like(lab); left[:, 1:] = lab[:, :-1]; left[:, 0] = lab[:, 0]
    right = np.empty_like(lab); right[:, :-1] = lab[:, 1:]; right[:, -1] = lab[:, -1]
    bnd = (lab != up) | (lab != down) | (lab != left) | (lab != right)
    ys, xs = np.nonzero(bnd)
    if ys.size == 0:
        return out
    pick = rng.random(ys.size) < p
    ys, xs = ys[pick], xs[pick]
    which = rng.integers(0, 4, size=ys.size)
    neigh = np.stack([up[ys, xs], down[ys, xs], left[ys, xs], right[ys, xs]])
    out[ys, xs] = neigh[which, np.arange(ys.size)]
    return out


def morph(lab: np.ndarray, op: str, k: int) -> np.ndarray:
    """Label-aware morphology with a (2k+1)^2 square.

    'dilate': the object region (label > 0) grows by k pixels, new pixels take
              the label of the nearest object pixel.
    'erode' : every class region shrinks by k pixels, removed pixels become
              background.
    """
    from scipy import ndimage

    st = np.ones((2 * k + 1, 2 * k + 1), dtype=bool)
    if op == "dilate":
        fg = lab > 0
        if not fg.any():
            return lab.copy()
        grown = ndimage.binary_dilation(fg, structure=st)
        _, (iy, ix) = ndimage.distance_transform_edt(~fg, return_indices=True)
        out = lab.copy()
        out[grown] = lab[iy[grown], ix[grown]]
        return out
    if op == "erode":
        out = np.zeros_like(lab)
        for c in np.unique(lab):
            if c == 0:
                continue
            m = ndimage.binary_erosion(lab == c, structure=st, border_value=1)
            out[m] = c
        return out
    raise ValueError(op)


def jittered(o: Obj, rng: np.random.Generator, shift: float, rot: float, scale: float) -> Obj:
    return Obj(
        o.template,
        o.cx + rng.normal(0.0, shift),
        o.cy + rng.normal(0.0, shift),
        o.theta + rng.normal(0.0, rot),
        o.s * (1.0 + rng.normal(0.0, scale)),
        dict(o.class_map),
    )


# --------------------------------------------------------------------------
# Fixture mode
# --------------------------------------------------------------------------
FIX_W, FIX_H = 160, 120
FIX_SEED = 20240929

# Palette for the palette-PNG annotation: a UMD-style colour per class index,
# padded to 256 entries (an 8-bit palette PNG, as VOC-style datasets ship).
UMD_PALETTE = [
    (0, 0, 0), (0, 0, 255), (0, 255, 0), (123, 255, 123), (255, 0, 0),
    (255, 255, 0), (255, 0, 255), (0, 255, 255),
]


@dataclass
class FixSpec:
    obj: str  # folder, e.g. knife_01
    idx: int
    gt_objs: list[Obj]
    pred: dict  # prediction recipe (see fixture_pred)
    gt_fmt: str = "L"  # 'L' or 'P'
    pred_fmt: str = "L"  # 'L', 'I;16', 'npy-int64', 'npy-uint8'
    note: str = ""

    @property
    def stem(self) -> str:
        return f"{self.obj}_{self.idx:08d}"


def fixture_specs() -> list[FixSpec]:
    K, M, Hm = "knife", "mug", "hammer"
    d = math.radians
    S = []
    # ---- knife_01: grasp + cut ------------------------------------------
    S.append(FixSpec("knife_01", 1, [Obj(K, 78, 60, d(-12), 58)],
                     dict(shift=1.5, rot=0.03, scale=0.03, morph=("dilate", 1), noise=0.25),
                     note="typical prediction: shifted and dilated, ragged edges"))
    S.append(FixSpec("knife_01", 2, [Obj(K, 84, 58, d(25), 55)],
                     dict(perfect=True),
                     note="**perfect prediction** (pred == gt)"))
    S.append(FixSpec("knife_01", 3, [Obj(K, 118, 70, d(8), 60)],
                     dict(shift=1.0, rot=0.02, scale=0.02, noise=0.2,
                          spurious=[(SCOOP, 30, 24, 6, 4, 0.3)]),
                     note="**object touching the image border** (blade cut off at the right edge); "
                          "spurious 'scoop' blob (class predicted but not annotated here)"))
    S.append(FixSpec("knife_01", 4, [],
                     dict(spurious=[(CUT, 100, 40, 7, 3, 0.5), (GRASP, 40, 90, 4, 3, 0.0)]),
                     note="**annotation all background** (knife out of view); prediction has "
                          "spurious 'cut' and 'grasp' blobs"))
    S.append(FixSpec("knife_01", 5, [Obj(K, 80, 64, d(-35), 50)],
                     dict(shift=1.0, rot=0.04, scale=0.04, noise=0.2,
                          patches=[(GRASP, 0.55, 0.0, 5, 4)]),
                     pred_fmt="npy-int64",
                     note="prediction stored as **.npy int64**; part of the blade relabelled 'grasp'"))
    S.append(FixSpec("knife_01", 6, [Obj(K, 76, 52, d(170), 56)],
                     dict(shift=1.2, rot=0.03, scale=0.03, morph=("erode", 1), noise=0.15),
                     gt_fmt="P",
                     note="annotation stored as **palette PNG** (mode 'P', indices = class ids); "
                          "eroded prediction"))
    S.append(FixSpec("knife_01", 7, [Obj(K, 82, 66, d(95), 50)],
                     dict(shift=2.0, rot=0.05, scale=0.05, noise=0.3,
                          class_map={CUT: GRASP}, patches=[(CUT, 0.6, 0.0, 6, 4)]),
                     note="blade mostly predicted as 'grasp' (class confusion), only its tip as 'cut'"))
    # ---- mug_02: wrap-grasp + contain + grasp ---------------------------
    S.append(FixSpec("mug_02", 1, [Obj(M, 76, 64, d(3), 48)],
                     dict(shift=1.2, rot=0.02, scale=0.03, noise=0.25,
                          patches=[(SCOOP, 0.0, -0.55, 10, 4)]),
                     note="part of the 'contain' opening predicted as **'scoop' "
                          "(a class never annotated anywhere)**"))
    S.append(FixSpec("mug_02", 2, [Obj(M, 84, 62, d(-6), 44)],
                     dict(empty=True),
                     note="**empty prediction** (all zero) on an image that has an object"))
    S.append(FixSpec("mug_02", 3, [Obj(M, 70, 58, d(10), 46)],
                     dict(shift=1.5, rot=0.03, scale=0.04, morph=("dilate", 1), noise=0.2),
                     pred_fmt="I;16",
                     note="prediction stored as **16-bit grayscale PNG** (mode 'I;16')"))
    S.append(FixSpec("mug_02", 4, [Obj(M, 18, 100, d(-4), 46)],
                     dict(shift=1.0, rot=0.02, scale=0.03, noise=0.2,
                          patches=[(SCOOP, 0.0, -0.5, 6, 3)]),
                     note="**object touching the image border** (left and bottom edges); "
                          "a little 'scoop' inside the opening"))
    S.append(FixSpec("mug_02", 5, [Obj(M, 92, 60, d(0), 50)],
                     dict(shift=1.0, rot=0.02, scale=0.03, morph=("erode", 1), noise=0.2),
                     pred_fmt="npy-uint8",
                     note="prediction stored as **.npy uint8**; eroded"))
    S.append(FixSpec("mug_02", 6, [Obj(M, 64, 62, d(-8), 42)],
                     dict(shift=1.5, rot=0.03, scale=0.03, noise=0.25,
                          spurious=[(CUT, 132, 22, 8, 3, -0.4)]),
                     note="spurious **'cut' blob: class predicted in an image whose annotation lacks it**"))
    S.append(FixSpec("mug_02", 7, [],
                     dict(empty=True),
                     note="annotation all background **and** prediction all zero (every "
                          "non-background per-image IoU undefined, background IoU 1)"))
    # ---- hammer_01: grasp + pound (pound is never predicted) -------------
    S.append(FixSpec("hammer_01", 1, [Obj(Hm, 82, 62, d(-20), 60)],
                     dict(shift=1.2, rot=0.03, scale=0.03, noise=0.2, class_map={POUND: GRASP}),
                     note="'pound' head predicted as 'grasp' (**'pound' is never predicted anywhere**)"))
    S.append(FixSpec("hammer_01", 2, [Obj(Hm, 78, 56, d(40), 55)],
                     dict(shift=1.5, rot=0.03, scale=0.03, noise=0.2, class_map={POUND: BG}),
                     note="'pound' head missed (predicted as background)"))
    S.append(FixSpec("hammer_01", 3, [Obj(Hm, 84, 64, d(180), 58)],
                     dict(shift=1.0, rot=0.03, scale=0.03, noise=0.2, class_map={POUND: CUT}),
                     note="'pound' head predicted as 'cut' (class predicted where the annotation lacks it)"))
    S.append(FixSpec("hammer_01", 4, [Obj(Hm, 96, 38, d(-70), 56)],
                     dict(shift=1.0, rot=0.03, scale=0.03, morph=("dilate", 1), noise=0.2,
                          class_map={POUND: GRASP}),
                     note="**object touching the image border** (head cut off at the top edge)"))
    S.append(FixSpec("hammer_01", 5, [Obj(Hm, 70, 60, d(100), 50)],
                     dict(shift=1.5, rot=0.04, scale=0.04, morph=("erode", 1), noise=0.2,
                          class_map={POUND: BG}, spurious=[(SCOOP, 130, 95, 5, 4, 0.0)]),
                     note="eroded, head missed, spurious 'scoop' blob"))
    S.append(FixSpec("hammer_01", 6, [Obj(Hm, 80, 60, d(-45), 62), Obj(K, 50, 88, d(5), 34)],
                     dict(shift=1.0, rot=0.02, scale=0.03, noise=0.2, class_map={POUND: GRASP}),
                     note="two objects (hammer and a small knife)"))
    return S


def fixture_pred(gt: np.ndarray, spec: FixSpec, rng: np.random.Generator) -> np.ndarray:
    r = spec.pred
    h, w = gt.shape
    if r.get("perfect"):
        return gt.copy()
    if r.get("empty"):
        return np.zeros_like(gt)
    pred = np.zeros_like(gt)
    for o in spec.gt_objs:
        po = jittered(o, rng, r.get("shift", 0.0), r.get("rot", 0.0), r.get("scale", 0.0))
        po.class_map.update(r.get("class_map", {}))
        paint_object(pred, po)
    if "morph" in r:
        pred = morph(pred, *r["morph"])
    # relabel patches: (cls, ox, oy, a, b) in the first object's frame, painted
    # only where the prediction already has an object
    for cls, ox, oy, a, b in r.get("patches", []):
        o = spec.gt_objs[0]
        c, s = math.cos(o.theta), math.sin(o.theta)
        px = o.cx + (ox * c - oy * s) * o.s
        py = o.cy + (ox * s + oy * c) * o.s
        paint_part(pred, "ell", px, py, a, b, o.theta, cls, only_inside=pred > 0)
    pred = boundary_noise(pred, rng, r.get("noise", 0.0))
    for cls, cx, cy, a, b, th in r.get("spurious", []):
        paint_part(pred, "ell", cx, cy, a, b, th, cls)
    return pred


def png_ihdr(path: str) -> tuple[int, int, int, int]:
    """(width, height, bit depth, colour type) from a PNG's IHDR chunk."""
    with open(path, "rb") as f:
        head = f.read(33)
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", path
    w, h, bd, ct = struct.unpack(">IIBB", head[16:26])
    return w, h, bd, ct


def save_label(arr: np.ndarray, path_noext: str, fmt: str) -> str:
    """Save a label map in the requested format; returns the path written."""
    if fmt == "L":
        p = path_noext + ".png"
        Image.fromarray(arr.astype(np.uint8)).save(p, compress_level=9)
        assert png_ihdr(p)[2:] == (8, 0), p
    elif fmt == "P":
        p = path_noext + ".png"
        im = Image.frombytes("P", (arr.shape[1], arr.shape[0]), arr.astype(np.uint8).tobytes())
        pal = [v for rgb in UMD_PALETTE for v in rgb]
        pal += [0] * (768 - len(pal))  # 256 entries -> 8-bit palette PNG
        im.putpalette(pal)
        im.save(p, compress_level=9)
        assert png_ihdr(p)[2:] == (8, 3), (p, png_ihdr(p))
    elif fmt == "I;16":
        p = path_noext + ".png"
        im = Image.fromarray(arr.astype(np.uint16))
        assert im.mode == "I;16", im.mode
        im.save(p, compress_level=9)
        assert png_ihdr(p)[2:] == (16, 0), (p, png_ihdr(p))
    elif fmt == "npy-int64":
        p = path_noext + ".npy"
        np.save(p, np.ascontiguousarray(arr.astype("<i8")))
    elif fmt == "npy-uint8":
        p = path_noext + ".npy"
        np.save(p, np.ascontiguousarray(arr.astype(np.uint8)))
    else:
        raise ValueError(fmt)
    # round-trip check with the same readers golden_scores.py uses
    back = np.load(p) if p.endswith(".npy") else np.array(Image.open(p))
    assert back.shape == arr.shape and np.array_equal(back.astype(np.int64), arr.astype(np.int64)), p
    return p


FMT_DESC = {
    "L": "PNG 8-bit gray (L)",
    "P": "PNG 8-bit palette (P)",
    "I;16": "PNG 16-bit gray (I;16)",
    "npy-int64": ".npy int64",
    "npy-uint8": ".npy uint8",
}


def cmd_fixture(args: argparse.Namespace) -> None:
    out = args.out
    for sub in ("gt", "pred"):
        if os.path.isdir(os.path.join(out, sub)):
            shutil.rmtree(os.path.join(out, sub))
    rng = np.random.default_rng(FIX_SEED)
    specs = fixture_specs()
    rows = []
    gts, preds = {}, {}
    for sp in specs:
        gt = render(FIX_H, FIX_W, sp.gt_objs)
        pred = fixture_pred(gt, sp, rng)
        os.makedirs(os.path.join(out, "gt", sp.obj), exist_ok=True)
        os.makedirs(os.path.join(out, "pred", sp.obj), exist_ok=True)
        gp = save_label(gt, os.path.join(out, "gt", sp.obj, sp.stem), sp.gt_fmt)
        pp = save_label(pred, os.path.join(out, "pred", sp.obj, sp.stem), sp.pred_fmt)
        key = f"{sp.obj}/{sp.stem}"
        gts[key], preds[key] = gt, pred
        rows.append((key, os.path.relpath(gp, out), os.path.relpath(pp, out), sp, gt, pred))

    # ---- self-check of the special cases the fixture promises ------------
    all_gt = np.stack(list(gts.values()))
    all_pr = np.stack(list(preds.values()))
    gt_classes = set(np.unique(all_gt).tolist())
    pr_classes = set(np.unique(all_pr).tolist())
    assert POUND in gt_classes and POUND not in pr_classes, "pound: annotated, never predicted"
    assert SUPPORT not in gt_classes and SUPPORT not in pr_classes, "support: nowhere"
    assert SCOOP in pr_classes and SCOOP not in gt_classes, "scoop: predicted, never annotated"
    assert any(not g.any() for g in gts.values()), "an all-background annotation"
    assert any(not p.any() and g.any() for g, p in zip(gts.values(), preds.values())), "empty pred"
    assert any(np.array_equal(g, p) and g.any() for g, p in zip(gts.values(), preds.values())), "perfect"
    assert any(set(np.unique(p).tolist()) - set(np.unique(g).tolist())
               for g, p in zip(gts.values(), preds.values())), "class predicted, not annotated in image"
    assert any(np.concatenate([g[0], g[-1], g[:, 0], g[:, -1]]).any() for g in gts.values()), "border"
    assert all_gt.max() < 8 and all_pr.max() < 8

    write_fixture_readme(out, rows, gt_classes, pr_classes)
    total = 0
    for root, _, files in os.walk(out):
        for f in files:
            total += os.path.getsize(os.path.join(root, f))
    print(f"wrote {len(rows)} pairs to {out} ({total / 1024:.1f} KiB incl. existing files)")


def write_fixture_readme(out, rows, gt_classes, pr_classes) -> None:
    import PIL

    L = []
    L.append("# umd-mini — bundled test fixture\n")
    L.append("Generated — do not edit by hand. Regenerate from the repository root with:\n")
    L.append("```sh\npython3 scripts/make_dataset.py fixture --out fixtures/umd-mini\n"
             "python3 scripts/golden_scores.py fixtures/umd-mini --classes 8 --out fixtures/umd-mini/expected\n```\n")
    L.append(f"(generated with numpy {np.__version__}, Pillow {PIL.__version__}; seed {FIX_SEED}; "
             "the label arrays are deterministic, PNG bytes also depend on the zlib build.)\n")
    L.append(f"{len(rows)} pairs of {FIX_W}x{FIX_H} (width x height) label masks, "
             "8 UMD classes:\n")
    L.append("| id | class | annotated anywhere | predicted anywhere |")
    L.append("|---|---|---|---|")
    for c, n in enumerate(UMD_NAMES):
        L.append(f"| {c} | {n} | {'yes' if c in gt_classes else '**no**'} | "
                 f"{'yes' if c in pr_classes else '**no**'} |")
    L.append("")
    L.append("So, at dataset level: class 3 `scoop` has an undefined recall (never annotated), "
             "class 5 `pound` an undefined precision (never predicted), class 6 `support` "
             "undefined Jaccard, precision and recall (neither).\n")
    L.append("Layout: `gt/<obj>/<stem>.png`, `pred/<obj>/<stem>.<png|npy>`; a pair is matched "
             "by the relative path without extension. `expected/` holds golden values computed "
             "independently with NumPy by `scripts/golden_scores.py`.\n")
    L.append("| key | gt file | pred file | gt classes | pred classes | covers |")
    L.append("|---|---|---|---|---|---|")
    for key, gp, pp, sp, gt, pred in sorted(rows, key=lambda r: r[0]):
        gc = ",".join(str(c) for c in np.unique(gt).tolist())
        pc = ",".join(str(c) for c in np.unique(pred).tolist())
        L.append(f"| `{key}` | `{gp}` — {FMT_DESC[sp.gt_fmt]} | `{pp}` — {FMT_DESC[sp.pred_fmt]} "
                 f"| {gc} | {pc} | {sp.note} |")
    L.append("")
    with open(os.path.join(out, "README.md"), "w", newline="\n") as f:
        f.write("\n".join(L))


# --------------------------------------------------------------------------
# Synthetic mode
# --------------------------------------------------------------------------
def remap_template_classes(n_classes: int) -> dict[int, int]:
    """With a class count other than 8, fold UMD ids onto 1..n-1."""
    if n_classes == 8:
        return {}
    return {c: 1 + (c - 1) % (n_classes - 1) for c in range(1, 8)}


def synth_pair(i: int, args, unit_area: dict[str, float], fold: dict[int, int]):
    rng = np.random.default_rng([args.seed, i])
    h, w = args.height, args.width
    names = list(TEMPLATES)
    n_obj = int(rng.integers(1, 4))
    objs = []
    for _ in range(n_obj):
        t = names[int(rng.integers(len(names)))]
        frac = math.exp(rng.uniform(math.log(0.005), math.log(0.05)))
        s = math.sqrt(frac * w * h / unit_area[t])
        cx = rng.uniform(0.08, 0.92) * w
        cy = rng.uniform(0.08, 0.92) * h
        theta = rng.uniform(-math.pi, math.pi)
        objs.append(Obj(t, cx, cy, theta, s, dict(fold)))
    gt = render(h, w, objs)

    pred = np.zeros_like(gt)
    for o in objs:
        if rng.random() < 0.03:  # missed object
            continue
        po = jittered(o, rng, shift=0.02 * o.s, rot=0.04, scale=0.05)
        # occasional class confusion of a whole part
        cmap = dict(po.class_map)
        if rng.random() < 0.12:
            src = [p[6] for p in TEMPLATES[o.template]][int(rng.integers(len(TEMPLATES[o.template])))]
            dst = CONFUSIONS[src][int(rng.integers(2))]
            cmap[src] = fold.get(dst, dst)
        po.class_map = cmap
        pj = [(rng.normal(0, 0.01 * o.s), rng.normal(0, 0.01 * o.s),
               rng.normal(0, 0.04), rng.normal(0, 0.04), rng.normal(0, 0.02))
              for _ in TEMPLATES[o.template]]
        paint_object(pred, po, pj)
        # relabelled patch inside the object
        if rng.random() < 0.3:
            cls = int(rng.integers(1, args.classes))
            paint_part(pred, "ell", po.cx + rng.normal(0, 0.2 * o.s), po.cy + rng.normal(0, 0.2 * o.s),
                       0.12 * o.s, 0.08 * o.s, rng.uniform(-math.pi, math.pi), cls, only_inside=pred > 0)
    pred = boundary_noise(pred, rng, 0.25)
    for _ in range(int(rng.poisson(0.6))):  # spurious small blobs
        area = rng.uniform(40, 400)
        a = math.sqrt(area / math.pi) * rng.uniform(0.6, 1.6)
        b = area / (math.pi * a)
        paint_part(pred, "ell", rng.uniform(0, w), rng.uniform(0, h), a, b,
                   rng.uniform(-math.pi, math.pi), int(rng.integers(1, args.classes)))
    return gt, pred


def cmd_synthetic(args: argparse.Namespace) -> None:
    if args.classes < 2 or args.classes > 256:
        sys.exit("--classes must be in 2..256")
    t0 = time.perf_counter()
    fold = remap_template_classes(args.classes)
    unit_area = {t: template_unit_area(t) for t in TEMPLATES}
    gdir, pdir = os.path.join(args.out, "gt"), os.path.join(args.out, "pred")
    os.makedirs(gdir, exist_ok=True)
    os.makedirs(pdir, exist_ok=True)
    width = max(6, len(str(args.count - 1)))
    for i in range(args.count):
        gt, pred = synth_pair(i, args, unit_area, fold)
        name = f"{i:0{width}d}.png"
        Image.fromarray(gt).save(os.path.join(gdir, name), compress_level=args.compress_level)
        Image.fromarray(pred).save(os.path.join(pdir, name), compress_level=args.compress_level)
    dt = time.perf_counter() - t0
    print(f"wrote {args.count} pairs ({args.width}x{args.height}, {args.classes} classes, "
          f"seed {args.seed}) to {args.out} in {dt:.1f} s")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="mode", required=True)
    f = sub.add_parser("fixture", help="write the bundled umd-mini fixture")
    f.add_argument("--out", required=True)
    s = sub.add_parser("synthetic", help="write a large synthetic UMD-like set")
    s.add_argument("--out", required=True)
    s.add_argument("--count", type=int, default=1000)
    s.add_argument("--width", type=int, default=640)
    s.add_argument("--height", type=int, default=480)
    s.add_argument("--classes", type=int, default=8)
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--compress-level", type=int, default=1, help="zlib level for PNGs (0-9)")
    args = ap.parse_args(argv)
    if args.mode == "fixture":
        cmd_fixture(args)
    else:
        cmd_synthetic(args)


if __name__ == "__main__":
    main()
