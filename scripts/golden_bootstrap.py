#!/usr/bin/env python3
"""Independent NumPy reference for `affmetrics::stats` (bootstrap intervals,
paired bootstrap and permutation p-values, occupancy bins).

Run from the repository root:

    python3 scripts/golden_bootstrap.py --out fixtures/stats

It writes the per-image input CSVs (long layout) and, under `expected/`, the
reference values with the Monte-Carlo tolerances the Rust tests use. Seeds
cannot match across languages, so the resampled quantities are compared
statistically (see the tolerance derivations below and in the README this
script writes); the point estimates and the bins are exact.

The code here shares nothing with the Rust implementation: resamples are
multinomial weight matrices from NumPy's PCG64 generator, sums are matrix
products, quantiles are `np.quantile` (method 'linear').
"""

import argparse
import csv
import json
import math
import os
import sys

import numpy as np
from PIL import Image

UMD = ["background", "grasp", "cut", "scoop", "contain", "pound", "support", "wrap-grasp"]
CHOC = ["background", "graspable", "contain", "arm"]
METRICS = ["jaccard", "precision", "recall", "dice", "fwb"]
N_BOOT = 20_000
N_PERM = 20_000
LEVEL = 0.95
# Tolerances are z standard errors of the difference of two independent
# Monte-Carlo estimates; z = 4.5 keeps the chance that any of the ~500
# comparisons fails by chance below 0.4% (two-sided 6.8e-6 each).
Z = 4.5


# --------------------------------------------------------------------------
# Inputs


def read_umd_fixture(root):
    """Run A of the UMD fixture: counts from per_image.csv, F-beta from
    fbeta_per_image.csv (rows only where the annotation holds the class)."""
    counts = {}
    with open(os.path.join(root, "expected/per_image.csv")) as f:
        for r in csv.DictReader(f):
            counts.setdefault(r["image"], {})[int(r["class"])] = tuple(
                int(r[k]) for k in ("tp", "fp", "fn", "tn")
            )
    fwb = {}
    with open(os.path.join(root, "expected/fbeta_per_image.csv")) as f:
        for r in csv.DictReader(f):
            fwb[(r["image"], int(r["class"]))] = float(r["fwb"])
    keys = sorted(counts)
    C = len(UMD)
    run = {
        "keys": keys,
        "counts": np.array([[counts[k][c] for c in range(C)] for k in keys], dtype=np.int64),
        "fwb": np.array(
            [[fwb.get((k, c), np.nan) for c in range(C)] for k in keys], dtype=np.float64
        ),
    }
    return run


def umd_occupancy(root, keys):
    """Annotation occupancy in percent, object set = every class but 0."""
    out = []
    for k in keys:
        g = np.asarray(Image.open(os.path.join(root, "gt", k + ".png")))
        out.append(100.0 * int(np.count_nonzero(g != 0)) / g.size)
    return out


def perturbed(run, rng, tp_shift, fp_scale, fwb_shift, noise):
    """Another model on the same annotations: per image and class, a share
    of the annotated pixels moves between TP and FN (mean shift `tp_shift`
    per class, plus noise), FP scales, F-beta shifts; TP + FN and every
    image's pixel total are kept."""
    cnt = run["counts"].copy()
    n, C, _ = cnt.shape
    tp, fp, fn, tn = (cnt[..., i] for i in range(4))
    area = tp + fn
    total = tp + fp + fn + tn
    share = np.clip(
        tp / np.maximum(area, 1) + tp_shift[None, :] + noise * rng.standard_normal((n, C)), 0, 1
    )
    new_tp = np.where(area > 0, np.rint(share * area), 0).astype(np.int64)
    new_fp = np.rint(fp * fp_scale[None, :] * rng.uniform(0.8, 1.25, (n, C))).astype(np.int64)
    new_fp = np.minimum(new_fp, total - area)
    new_fn = area - new_tp
    new_tn = total - new_tp - new_fp - new_fn
    f = run["fwb"]
    g = np.clip(f + fwb_shift[None, :] + noise * rng.standard_normal((n, C)), 0, 1)
    out = dict(run)
    out["counts"] = np.stack([new_tp, new_fp, new_fn, new_tn], axis=-1)
    out["fwb"] = np.where(np.isnan(f), np.nan, g)
    return out


def synthetic_run(rng, n, C):
    """A CHOC-like run: 480x480 images, classes 1..C-1 each annotated in
    part of the images, F-beta where annotated."""
    total = 480 * 480
    keys = [f"synth/{i:04d}" for i in range(n)]
    present = rng.random((n, C)) < np.array([1.0] + [0.8, 0.5, 0.3][: C - 1])[None, :]
    area = np.where(present, rng.integers(500, 40_000, (n, C)), 0)
    area[:, 0] = total - area[:, 1:].sum(axis=1)
    tp = np.rint(area * rng.beta(8, 2, (n, C))).astype(np.int64)
    fp = np.rint(rng.gamma(2.0, 600.0, (n, C))).astype(np.int64)
    fp[:, 0] = area[:, 1:].sum(axis=1) - tp[:, 1:].sum(axis=1)  # background FP: missed objects
    fp = np.clip(fp, 0, total - area)
    fn = area - tp
    tn = total - tp - fp - fn
    fwb = np.where(present, np.clip(rng.beta(6, 2, (n, C)), 0, 1), np.nan)
    occ = 100.0 * area[:, 1:].sum(axis=1) / total
    return {"keys": keys, "counts": np.stack([tp, fp, fn, tn], axis=-1), "fwb": fwb}, occ


def write_long_csv(path, run, names):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["image", "class", "tp", "fp", "fn", "tn", "iou", "tpw", "fpw", "fnw", "fwb"])
        for i, k in enumerate(run["keys"]):
            for c, name in enumerate(names):
                tp, fp, fn, tn = (int(v) for v in run["counts"][i, c])
                den = tp + fp + fn
                iou = repr(tp / den) if den else ""
                fv = run["fwb"][i, c]
                w.writerow([k, name, tp, fp, fn, tn, iou, "", "", "", "" if np.isnan(fv) else repr(float(fv))])


# --------------------------------------------------------------------------
# Dataset-level values (docs/metrics.md sections 1 and 2)


def point(run, background=0):
    """Exact point estimates: int sums, correctly rounded int/int divisions,
    math.fsum for F-beta sums; the mean adds the defined values left to right
    in class order (as a float loop, the order the Rust summary uses)."""
    cnt = run["counts"]
    C = cnt.shape[1]
    per = []
    for c in range(C):
        tp, fp, fn = (int(cnt[:, c, i].sum()) for i in range(3))
        vals = [v for v in run["fwb"][:, c] if not np.isnan(v)]
        per.append(
            {
                "jaccard": tp / (tp + fp + fn) if tp + fp + fn else None,
                "precision": tp / (tp + fp) if tp + fp else None,
                "recall": tp / (tp + fn) if tp + fn else None,
                "dice": 2 * tp / (2 * tp + fp + fn) if tp + fp + fn else None,
                "fwb": math.fsum(vals) / len(vals) if vals else None,
            }
        )
    mean = {}
    for m in METRICS:
        vals = [per[c][m] for c in range(C) if c != background and per[c][m] is not None]
        s = 0.0
        for v in vals:
            s += v
        mean[m] = s / len(vals) if vals else None
    return per, mean


def stat_matrix(W, run, background=0):
    """Replicate values: W (R x n) weights -> dict metric -> (R x (C+1)),
    NaN where undefined; column C is the mean over non-background classes."""
    cnt = run["counts"].astype(np.float64)
    tp, fp, fn = (W @ cnt[..., i] for i in range(3))
    pres = (~np.isnan(run["fwb"])).astype(np.float64)
    fsum = W @ np.nan_to_num(run["fwb"], nan=0.0)
    fn_img = W @ pres

    def ratio(a, b):
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(b > 0, a / np.where(b > 0, b, 1), np.nan)

    per = {
        "jaccard": ratio(tp, tp + fp + fn),
        "precision": ratio(tp, tp + fp),
        "recall": ratio(tp, tp + fn),
        "dice": ratio(2 * tp, 2 * tp + fp + fn),
        "fwb": ratio(fsum, fn_img),
    }
    C = cnt.shape[1]
    keep = [c for c in range(C) if c != background]
    out = {}
    for m, v in per.items():
        sub = v[:, keep]
        k = np.sum(~np.isnan(sub), axis=1)
        s = np.nansum(sub, axis=1)
        mean = np.where(k > 0, s / np.maximum(k, 1), np.nan)
        out[m] = np.concatenate([v, mean[:, None]], axis=1)
    return out


def bootstrap_weights(rng, R, n):
    idx = rng.integers(0, n, size=(R, n))
    W = np.zeros((R, n), dtype=np.float64)
    for b in range(R):
        W[b] = np.bincount(idx[b], minlength=n)
    return W


# --------------------------------------------------------------------------
# Tolerances


def quantile_band(vals, q):
    """Acceptance band for another implementation's q-quantile estimate.

    If R is the other estimate (from an independent sample of the same size
    N), F the true CDF and F_N this sample's ECDF, then F_N(R) - q =
    (F_N(R) - F(R)) + (F(R) - q): two independent errors of variance
    q(1-q)/N each, so sd(F_N(R) - q) = sqrt(2 q (1-q) / N). The band is the
    range of values whose rank in this sample is within Z such sd of q:
    [Q_N(q - Z sd), Q_N(q + Z sd)]. It needs no density estimate and also
    holds when the distribution has atoms (values shared by many
    resamples), where the band collapses onto the atom."""
    N = len(vals)
    sd = math.sqrt(2 * q * (1 - q) / N)
    lo, hi = max(0.0, q - Z * sd), min(1.0, q + Z * sd)
    return [float(np.quantile(vals, lo)), float(np.quantile(vals, hi))]


def share_tol(p, N):
    """Tolerance for the difference of two estimates of a proportion p from
    N draws each: Z sqrt(2 p (1-p) / N), p kept at least 1/N from 0 and 1."""
    p = min(max(p, 1.0 / N), 1.0 - 1.0 / N)
    return Z * math.sqrt(2 * p * (1 - p) / N)


def interval_entry(vals, value, N):
    ok = vals[~np.isnan(vals)]
    a = 1 - LEVEL
    e = {"value": value, "defined": int(len(ok)), "defined_tol": share_tol(len(ok) / N, N) * N}
    if value is None or len(ok) == 0:
        e.update({"lo": None, "hi": None})
        return e
    e["lo"] = float(np.quantile(ok, a / 2))
    e["hi"] = float(np.quantile(ok, 1 - a / 2))
    e["lo_band"] = quantile_band(ok, a / 2)
    e["hi_band"] = quantile_band(ok, 1 - a / 2)
    return e


def entries(stats, per, mean, names):
    """Per class (and 'mean') and metric: one entry from `stats[m][:, col]`."""
    out = {}
    for c, name in enumerate(names + ["mean"]):
        out[name] = {}
        for m in METRICS:
            v = mean[m] if name == "mean" else per[c][m]
            out[name][m] = stats(m, c, v)
    return out


# --------------------------------------------------------------------------
# The three computations


def golden_bootstrap(run, names, seed):
    rng = np.random.default_rng(seed)
    n = len(run["keys"])
    W = bootstrap_weights(rng, N_BOOT, n)
    S = stat_matrix(W, run)
    per, mean = point(run)
    return {
        "resamples": N_BOOT,
        "level": LEVEL,
        "images": n,
        "values": entries(lambda m, c, v: interval_entry(S[m][:, c], v, N_BOOT), per, mean, names),
    }


def golden_paired(a, b, names, seed):
    assert a["keys"] == b["keys"]
    rng = np.random.default_rng(seed)
    n = len(a["keys"])
    W = bootstrap_weights(rng, N_BOOT, n)
    SA, SB = stat_matrix(W, a), stat_matrix(W, b)
    # Permutation: swap each image's two records with probability 1/2.
    swap = rng.random((N_PERM, n)) < 0.5
    keep = (~swap).astype(np.float64)
    sw = swap.astype(np.float64)
    PA = perm_stats(keep, sw, a, b)
    PB = perm_stats(sw, keep, a, b)
    pa, ma = point(a)
    pb, mb = point(b)
    ones = np.ones((1, n))
    OA, OB = stat_matrix(ones, a), stat_matrix(ones, b)

    def entry(m, c, _):
        va = ma[m] if c == len(names) else pa[c][m]
        vb = mb[m] if c == len(names) else pb[c][m]
        diff = None if va is None or vb is None else vb - va
        d = SB[m][:, c] - SA[m][:, c]
        e = {
            "a": va,
            "b": vb,
            "diff": interval_entry(d, diff, N_BOOT),
        }
        ok = d[~np.isnan(d)]
        if diff is not None and len(ok):
            le, ge = np.mean(ok <= 0), np.mean(ok >= 0)
            f = min(le, ge)
            e["p_bootstrap"] = min(1.0, 2 * f)
            e["p_bootstrap_tol"] = 2 * share_tol(f, len(ok))
        else:
            e["p_bootstrap"] = None
        dp = PB[m][:, c] - PA[m][:, c]
        okp = dp[~np.isnan(dp)]
        obs = OB[m][0, c] - OA[m][0, c]
        if diff is not None and len(okp):
            hits = int(np.sum(np.abs(okp) >= abs(obs) - 1e-12))
            p = (1 + hits) / (1 + len(okp))
            e["p_permutation"] = p
            e["p_permutation_tol"] = share_tol(p, len(okp)) + 2.0 / len(okp)
        else:
            e["p_permutation"] = None
        return e

    return {
        "resamples": N_BOOT,
        "permutations": N_PERM,
        "level": LEVEL,
        "images": n,
        "values": entries(entry, pa, ma, names),
    }


def perm_stats(wa, wb, a, b):
    """Statistics of the pseudo-run that takes image i from A where
    wa[:, i] = 1 and from B where wb[:, i] = 1."""
    fa, fb = np.nan_to_num(a["fwb"], nan=0.0), np.nan_to_num(b["fwb"], nan=0.0)
    pa, pb = ~np.isnan(a["fwb"]), ~np.isnan(b["fwb"])
    C = a["counts"].shape[1]
    tot = {
        "tp": np.einsum("rn,nc->rc", wa, a["counts"][..., 0].astype(float))
        + np.einsum("rn,nc->rc", wb, b["counts"][..., 0].astype(float)),
        "fp": np.einsum("rn,nc->rc", wa, a["counts"][..., 1].astype(float))
        + np.einsum("rn,nc->rc", wb, b["counts"][..., 1].astype(float)),
        "fn": np.einsum("rn,nc->rc", wa, a["counts"][..., 2].astype(float))
        + np.einsum("rn,nc->rc", wb, b["counts"][..., 2].astype(float)),
        "fsum": wa @ fa + wb @ fb,
        "fcnt": wa @ pa.astype(float) + wb @ pb.astype(float),
    }
    return totals_stats(tot, C)


def totals_stats(t, C, background=0):
    def ratio(x, y):
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(y > 0, x / np.where(y > 0, y, 1), np.nan)

    tp, fp, fn = t["tp"], t["fp"], t["fn"]
    per = {
        "jaccard": ratio(tp, tp + fp + fn),
        "precision": ratio(tp, tp + fp),
        "recall": ratio(tp, tp + fn),
        "dice": ratio(2 * tp, 2 * tp + fp + fn),
        "fwb": ratio(t["fsum"], t["fcnt"]),
    }
    keep = [c for c in range(C) if c != background]
    out = {}
    for m, v in per.items():
        sub = v[:, keep]
        k = np.sum(~np.isnan(sub), axis=1)
        mean = np.where(k > 0, np.nansum(sub, axis=1) / np.maximum(k, 1), np.nan)
        out[m] = np.concatenate([v, mean[:, None]], axis=1)
    return out


def golden_bins(run, occ, edges, names):
    """Bin k holds e_k <= x < e_{k+1}; the last bin also holds e_m."""
    m = len(edges) - 1
    members = [[] for _ in range(m)]
    outside = []
    for i, x in enumerate(occ):
        k = None
        for j in range(m):
            upper_ok = x < edges[j + 1] or (j == m - 1 and x == edges[j + 1])
            if edges[j] <= x and upper_ok:
                k = j
                break
        if k is None:
            outside.append(run["keys"][i])
        else:
            members[k].append(i)
    bins = []
    for j in range(m):
        idx = members[j]
        sub = {"keys": [run["keys"][i] for i in idx], "counts": run["counts"][idx], "fwb": run["fwb"][idx]}
        per, mean = point(sub) if idx else ([{mm: None for mm in METRICS}] * len(names), {mm: None for mm in METRICS})
        bins.append(
            {
                "lo": edges[j],
                "hi": edges[j + 1],
                "images": len(idx),
                "keys": sub["keys"],
                "values": {**{names[c]: per[c] for c in range(len(names))}, "mean": mean},
            }
        )
    return {"edges": edges, "bins": bins, "outside": outside}


# --------------------------------------------------------------------------


def exact(obj):
    """Floats as strings of their shortest round-trip repr: the Rust tests
    parse them with `str::parse::<f64>`, which is correctly rounded (serde_json's
    default float parser can be one ulp off)."""
    if isinstance(obj, float):
        if not math.isfinite(obj):
            raise ValueError(obj)
        return repr(float(obj))
    if isinstance(obj, dict):
        return {k: exact(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [exact(v) for v in obj]
    return obj


def dump(path, obj):
    with open(path, "w") as f:
        json.dump(exact(obj), f, indent=1, allow_nan=False)
        f.write("\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="fixtures/stats")
    ap.add_argument("--fixture", default="fixtures/umd-mini")
    args = ap.parse_args()
    out = args.out
    os.makedirs(os.path.join(out, "expected"), exist_ok=True)

    # UMD fixture: run A = the fixture's predictions; B = a noisy other
    # model; worse = a clearly worse copy.
    a = read_umd_fixture(args.fixture)
    rng = np.random.default_rng(20240930)
    C = len(UMD)
    b = perturbed(a, rng, np.array([0, -0.05, 0.03, 0, -0.02, 0, 0, 0.01]), np.full(C, 1.0), np.array([0, -0.03, 0.02, 0, 0, -0.01, 0, 0.0]), 0.05)
    worse = perturbed(a, rng, np.full(C, -0.3), np.full(C, 2.0), np.full(C, -0.3), 0.0)
    write_long_csv(os.path.join(out, "umd_a.csv"), a, UMD)
    write_long_csv(os.path.join(out, "umd_b.csv"), b, UMD)
    write_long_csv(os.path.join(out, "umd_worse.csv"), worse, UMD)
    occ = umd_occupancy(args.fixture, a["keys"])
    with open(os.path.join(out, "umd_occupancy.csv"), "w") as f:
        f.write("image,occupancy\n")
        for k, x in zip(a["keys"], occ):
            f.write(f"{k},{x!r}\n")

    # Synthetic CHOC-like set of 300 images, with occupancies on the edges
    # and outside the bins to exercise the inclusion rules.
    rng = np.random.default_rng(20240931)
    sa, socc = synthetic_run(rng, 300, len(CHOC))
    sb = perturbed(sa, rng, np.array([0, -0.01, 0.02, 0.0]), np.array([1.0, 1.1, 0.95, 1.0]), np.array([0, -0.01, 0.015, 0.0]), 0.04)
    socc = [float(x) for x in socc]
    for i, x in enumerate([0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 50.5, -1.0, float("nan")]):
        socc[i] = x
    write_long_csv(os.path.join(out, "synth_a.csv"), sa, CHOC)
    write_long_csv(os.path.join(out, "synth_b.csv"), sb, CHOC)
    with open(os.path.join(out, "synth_occupancy.csv"), "w") as f:
        f.write("image,occupancy\n")
        for k, x in zip(sa["keys"], socc):
            f.write(f"{k},{'NaN' if math.isnan(x) else repr(x)}\n")

    e = os.path.join(out, "expected")
    dump(os.path.join(e, "bootstrap_umd_a.json"), golden_bootstrap(a, UMD, 1))
    dump(os.path.join(e, "bootstrap_synth_a.json"), golden_bootstrap(sa, CHOC, 2))
    dump(os.path.join(e, "paired_umd.json"), golden_paired(a, b, UMD, 3))
    dump(os.path.join(e, "paired_synth.json"), golden_paired(sa, sb, CHOC, 4))
    dump(os.path.join(e, "bins_umd.json"), golden_bins(a, occ, [0, 1, 2, 5, 10, 20, 100], UMD))
    dump(os.path.join(e, "bins_synth.json"), golden_bins(sa, socc, [0, 1, 2, 5, 10, 20, 50], CHOC))
    print(f"wrote {out} (numpy {np.__version__}, Python {sys.version.split()[0]})")


if __name__ == "__main__":
    main()
