#!/usr/bin/env python3
"""Independent NumPy reference for the sequence-aware statistics
(`--group-by`; docs/statistics.md "Correlated images"): the block (cluster)
bootstrap, the paired block bootstrap and the group-wise permutation test,
and the same image-level methods for comparison.

Run from the repository root (numpy, scipy, Pillow; scripts/requirements.txt):

    python3 scripts/make_sequences.py --out fixtures/sequences
    python3 scripts/golden_block_bootstrap.py --fixture fixtures/sequences

It reads the masks itself (gt/, pred_a/, pred_b/; key = relative path
without extension, group = its first directory), counts TP/FP/FN/TN per
image and class with one boolean map per class, computes the per-image
weighted F-beta with scripts/golden_fbeta.py (SciPy), and writes
<fixture>/expected/{block,frame}_bootstrap_a.json and
{block,frame}_paired.json with the tolerances the Rust tests use
(tests/cli/groups_golden.rs). Nothing comes from affmetrics' outputs.

Resamples: a block bootstrap replicate draws G group indices uniformly with
replacement (NumPy's PCG64), each image weighted by its group's count, and
recomputes every value as on the full set (matrix products of the weight
matrix with the per-image counts); the permutation test swaps the A and B
records of each group with probability 1/2. The tolerances are those of
scripts/golden_bootstrap.py (fixtures/stats/README.md): interval ends must
lie in the band of NumPy replicate quantiles whose ranks are within
Z = 4.5 standard errors, sqrt(2 q (1 - q) / N), of the level; p-values
within Z standard errors of a difference of two binomial estimates.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import golden_bootstrap as gb  # noqa: E402  (tolerances, statistics, output)
from golden_fbeta import label_pair_scores  # noqa: E402

NAMES = ["background", "object", "hand"]
N = 20_000


def scan(root: str) -> dict[str, str]:
    out = {}
    for d, _, files in os.walk(root):
        for f in files:
            if f.endswith(".png"):
                p = os.path.join(d, f)
                out[os.path.relpath(p, root)[: -len(".png")].replace(os.sep, "/")] = p
    return out


def read_run(fixture: str, pred: str) -> dict:
    gts, preds = scan(os.path.join(fixture, "gt")), scan(os.path.join(fixture, pred))
    assert sorted(gts) == sorted(preds)
    keys = sorted(gts)
    C = len(NAMES)
    counts = np.zeros((len(keys), C, 4), dtype=np.int64)
    fwb = np.full((len(keys), C), np.nan)
    for i, k in enumerate(keys):
        g = np.asarray(Image.open(gts[k]), dtype=np.int64)
        p = np.asarray(Image.open(preds[k]), dtype=np.int64)
        for c in range(C):
            y, yh = g == c, p == c
            counts[i, c] = [
                np.count_nonzero(y & yh),
                np.count_nonzero(~y & yh),
                np.count_nonzero(y & ~yh),
                np.count_nonzero(~y & ~yh),
            ]
            r = label_pair_scores(g, p, c, None)
            if r is not None:
                fwb[i, c] = r[5]
    return {"keys": keys, "counts": counts, "fwb": fwb}


def groups_of(keys: list[str]) -> tuple[list[str], np.ndarray]:
    names = sorted({k.split("/")[0] for k in keys})
    return names, np.array([names.index(k.split("/")[0]) for k in keys])


def draws(rng, R: int, units: int) -> np.ndarray:
    idx = rng.integers(0, units, size=(R, units))
    return np.stack([np.bincount(r, minlength=units) for r in idx]).astype(np.float64)


def image_weights(Wu: np.ndarray, member: np.ndarray | None) -> np.ndarray:
    """Unit weights (R x units) to image weights (R x n)."""
    return Wu if member is None else Wu[:, member]


def bootstrap(run, member, units, seed) -> dict:
    rng = np.random.default_rng(seed)
    W = image_weights(draws(rng, N, units), member)
    S = gb.stat_matrix(W, run)
    per, mean = gb.point(run)
    return {
        "resamples": N,
        "level": gb.LEVEL,
        "images": len(run["keys"]),
        "units": units,
        "values": gb.entries(lambda m, c, v: gb.interval_entry(S[m][:, c], v, N), per, mean, NAMES),
    }


def paired(a, b, member, units, seed) -> dict:
    rng = np.random.default_rng(seed)
    W = image_weights(draws(rng, N, units), member)
    SA, SB = gb.stat_matrix(W, a), gb.stat_matrix(W, b)
    swap_u = rng.random((N, units)) < 0.5
    swap = swap_u if member is None else swap_u[:, member]
    keep, sw = (~swap).astype(np.float64), swap.astype(np.float64)
    PA, PB = gb.perm_stats(keep, sw, a, b), gb.perm_stats(sw, keep, a, b)
    pa, ma = gb.point(a)
    pb, mb = gb.point(b)
    ones = np.ones((1, len(a["keys"])))
    OA, OB = gb.stat_matrix(ones, a), gb.stat_matrix(ones, b)

    def entry(m, c, _):
        va = ma[m] if c == len(NAMES) else pa[c][m]
        vb = mb[m] if c == len(NAMES) else pb[c][m]
        diff = None if va is None or vb is None else vb - va
        d = SB[m][:, c] - SA[m][:, c]
        e = {"a": va, "b": vb, "diff": gb.interval_entry(d, diff, N)}
        ok = d[~np.isnan(d)]
        e["p_bootstrap"] = None
        if diff is not None and len(ok):
            f = min(np.mean(ok <= 0), np.mean(ok >= 0))
            e["p_bootstrap"] = min(1.0, 2 * float(f))
            e["p_bootstrap_tol"] = 2 * gb.share_tol(float(f), len(ok))
        dp = PB[m][:, c] - PA[m][:, c]
        okp = dp[~np.isnan(dp)]
        obs = OB[m][0, c] - OA[m][0, c]
        e["p_permutation"] = None
        if diff is not None and len(okp):
            p = (1 + int(np.sum(np.abs(okp) >= abs(obs) - 1e-12))) / (1 + len(okp))
            e["p_permutation"] = p
            e["p_permutation_tol"] = gb.share_tol(p, len(okp)) + 2.0 / len(okp)
        return e

    return {
        "resamples": N,
        "permutations": N,
        "level": gb.LEVEL,
        "images": len(a["keys"]),
        "units": units,
        "values": gb.entries(entry, pa, ma, NAMES),
    }


def width(doc, name, m) -> float:
    e = doc["values"][name][m]
    e = e.get("diff", e)
    return e["hi"] - e["lo"]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fixture", default="fixtures/sequences")
    args = ap.parse_args(argv)
    a, b = read_run(args.fixture, "pred_a"), read_run(args.fixture, "pred_b")
    groups, member = groups_of(a["keys"])
    n, G = len(a["keys"]), len(groups)
    out = os.path.join(args.fixture, "expected")
    os.makedirs(out, exist_ok=True)
    docs = {
        "block_bootstrap_a.json": bootstrap(a, member, G, 1),
        "frame_bootstrap_a.json": bootstrap(a, None, n, 2),
        "block_paired.json": paired(a, b, member, G, 3),
        "frame_paired.json": paired(a, b, None, n, 4),
    }
    for name, doc in docs.items():
        gb.dump(os.path.join(out, name), doc)
    bb, fb = docs["block_bootstrap_a.json"], docs["frame_bootstrap_a.json"]
    bp, fp = docs["block_paired.json"], docs["frame_paired.json"]
    print(f"{n} frames in {G} groups (numpy {np.__version__}, Python {sys.version.split()[0]})")
    for m in ("jaccard", "fwb"):
        print(
            f"mean {m}: 95% interval width {width(fb, 'mean', m):.4f} by frame, "
            f"{width(bb, 'mean', m):.4f} by group; B - A p_bootstrap "
            f"{fp['values']['mean'][m]['p_bootstrap']:.4g} by frame, "
            f"{bp['values']['mean'][m]['p_bootstrap']:.4g} by group; p_permutation "
            f"{fp['values']['mean'][m]['p_permutation']:.4g} by frame, "
            f"{bp['values']['mean'][m]['p_permutation']:.4g} by group"
        )


if __name__ == "__main__":
    main()
