#!/usr/bin/env python3
"""Soft-map fixtures for `affmetrics sod` (docs/sod.md), generated with numpy.

Run from the repository root (numpy and opencv-python-headless, which
PySODMetrics installs):

    python3 scripts/make_sod_fixtures.py --out fixtures/sod --seed 25

writes <out>/pred/<key>.(png|npy) and <out>/gt/<key>.png, one pair per case:

  blob_8bit        an ellipse, a blurred noisy 8-bit map
  objects_8bit     two rectangles, one found, one half found
  thin_8bit        a one-pixel line, a map one pixel off
  gray_gt_8bit     annotation levels 127/128/129/255 (only > 128 is foreground)
  constant_8bit    the map 128 everywhere (constant: not normalised)
  black_8bit       the map 0 everywhere
  empty_gt_8bit    an empty annotation, a noisy map
  full_gt_8bit     an annotation covering the image, a noisy map
  soft_16bit       a 16-bit map (divided by 65535)
  float64_npy      a float64 map in [0, 1]
  float32_npy      a float32 map in [0, 1]
  constant_npy     the float map 0.25 everywhere
  edge_centroid_8bit  an annotation whose centroid rounds to the last row
                   (two empty S-measure quadrants: NaN in PySODMetrics)

`--count N --width W --height H` instead writes N random pairs of that size
(blobs, noise, the prediction formats of `--formats` in turn): the parity
sets of scripts/check_sod_parity.py, which are not the fixtures, and the
benchmark sets of scripts/bench/pysod_sod.py (`--formats png8`).
"""

import argparse
import os

import cv2
import numpy as np

H, W = 48, 64


def blur(x, k=7):
    return cv2.GaussianBlur(x.astype(np.float64), (k, k), 0)


def to8(p):
    return np.clip(np.round(p * 255), 0, 255).astype(np.uint8)


def ellipse(h, w, cy, cx, ry, rx):
    yy, xx = np.mgrid[0:h, 0:w]
    return ((yy - cy) / ry) ** 2 + ((xx - cx) / rx) ** 2 <= 1


def noisy(rng, gt, noise=0.25):
    p = blur(gt.astype(np.float64)) + rng.normal(0, noise, gt.shape)
    return np.clip(p, 0, 1)


def fixture_cases(rng):
    cases = {}
    gt = ellipse(H, W, 20, 30, 12, 18)
    cases["blob_8bit"] = (to8(noisy(rng, gt)), gt)
    gt = np.zeros((H, W), bool)
    gt[5:20, 5:25] = True
    gt[28:44, 36:60] = True
    p = np.zeros((H, W))
    p[5:20, 5:25] = 0.9
    p[28:44, 36:48] = 0.6
    p += rng.uniform(0, 0.2, (H, W))
    cases["objects_8bit"] = (to8(np.clip(p, 0, 1)), gt)
    gt = np.zeros((H, W), bool)
    gt[10:40, 30] = True
    p = np.zeros((H, W))
    p[11:41, 31] = 1.0
    cases["thin_8bit"] = (to8(blur(p, 3) * 3).clip(0, 255), gt)
    levels = np.zeros((H, W), np.uint8)
    levels[4:20, 4:20] = 127
    levels[4:20, 24:40] = 128
    levels[24:40, 4:20] = 129
    levels[24:40, 24:40] = 255
    cases["gray_gt_8bit"] = (to8(noisy(rng, levels > 100)), levels)
    gt = ellipse(H, W, 24, 32, 10, 10)
    cases["constant_8bit"] = (np.full((H, W), 128, np.uint8), gt)
    cases["black_8bit"] = (np.zeros((H, W), np.uint8), gt)
    cases["empty_gt_8bit"] = (to8(rng.uniform(0, 1, (H, W))), np.zeros((H, W), bool))
    cases["full_gt_8bit"] = (to8(rng.uniform(0.3, 1, (H, W))), np.ones((H, W), bool))
    gt = ellipse(H, W, 30, 20, 14, 12)
    p16 = np.clip(np.round(noisy(rng, gt, 0.15) * 65535), 0, 65535).astype(np.uint16)
    cases["soft_16bit"] = (p16, gt)
    gt = ellipse(H, W, 18, 40, 9, 15)
    cases["float64_npy"] = (noisy(rng, gt, 0.2), gt)
    cases["float32_npy"] = (noisy(rng, gt, 0.3).astype(np.float32), gt)
    cases["constant_npy"] = (np.full((H, W), 0.25), gt)
    gt = np.zeros((H, W), bool)
    gt[H - 1, 10:50] = True
    cases["edge_centroid_8bit"] = (to8(noisy(rng, gt, 0.1)), gt)
    return cases


def random_cases(rng, count, h, w, formats):
    cases = {}
    for i in range(count):
        gt = np.zeros((h, w), bool)
        for _ in range(rng.integers(0, 4)):
            gt |= ellipse(h, w, rng.uniform(0, h), rng.uniform(0, w),
                          rng.uniform(2, h / 3), rng.uniform(2, w / 3))
        p = noisy(rng, gt, rng.uniform(0.05, 0.4))
        kind = formats[i % len(formats)]
        if kind == "png8":
            pred = to8(p)
        elif kind == "png16":
            pred = np.clip(np.round(p * 65535), 0, 65535).astype(np.uint16)
        elif kind == "npy64":
            pred = p
        else:
            pred = p.astype(np.float32)
        cases[f"{i:05d}"] = (pred, gt)
    return cases


def write(out, cases):
    os.makedirs(os.path.join(out, "pred"), exist_ok=True)
    os.makedirs(os.path.join(out, "gt"), exist_ok=True)
    for key, (pred, gt) in cases.items():
        if pred.dtype.kind == "f":
            np.save(os.path.join(out, "pred", key + ".npy"), pred)
        else:
            cv2.imwrite(os.path.join(out, "pred", key + ".png"), pred)
        gt8 = gt if gt.dtype == np.uint8 else (gt.astype(np.uint8) * 255)
        cv2.imwrite(os.path.join(out, "gt", key + ".png"), gt8)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=25)
    ap.add_argument("--count", type=int)
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--height", type=int, default=240)
    ap.add_argument("--formats", default="png8,png8,png16,npy64,npy32",
                    help="prediction formats of the random pairs, in turn")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    if args.count is None:
        write(args.out, fixture_cases(rng))
    else:
        write(args.out, random_cases(rng, args.count, args.height, args.width, args.formats.split(",")))


if __name__ == "__main__":
    main()
