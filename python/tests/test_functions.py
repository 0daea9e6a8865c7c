"""confusion, weighted_fbeta, rescale_mask, occupancy, read_mask against
independent NumPy code and the golden files of fixtures/ (SciPy/NumPy)."""

from __future__ import annotations

import csv
import json
from fractions import Fraction

import numpy as np
import pytest

import affmetrics
from conftest import FIXTURES, UMD_MINI, fixture_pairs


def test_confusion_equals_numpy_bincount():
    r = np.random.default_rng(5)
    for c in (1, 2, 5, 9):
        gt = r.integers(0, c, size=(37, 53))
        pred = r.integers(0, c, size=(37, 53))
        want = np.bincount(gt.ravel() * c + pred.ravel(), minlength=c * c).reshape(c, c)
        got = affmetrics.confusion(pred, gt, num_classes=c)
        assert got.dtype == np.int64 and got.shape == (c, c)
        assert np.array_equal(got, want)


def test_confusion_rows_are_annotation_and_ignore():
    gt = np.array([[1, 1, 255]], dtype=np.uint8)
    pred = np.array([[0, 1, 1]], dtype=np.uint8)
    m = affmetrics.confusion(pred, gt, 2, ignore_index=255)
    # One class-1 pixel predicted as 0; annotated 255 counts nowhere. With an
    # ignore id the last column counts pixels predicted as it (none here).
    assert m.tolist() == [[0, 0, 0], [1, 1, 0]]
    assert affmetrics.confusion(pred[:, :2], gt[:, :2], 2).tolist() == [[0, 0], [1, 1]]
    with pytest.raises(ValueError, match=r"id 2 \(1 px\)"):
        affmetrics.confusion(np.array([[2]]), np.array([[0]]), 2)
    with pytest.raises(ValueError, match="shape mismatch"):
        affmetrics.confusion(np.zeros((2, 2), int), np.zeros((2, 3), int), 2)


def test_confusion_agrees_with_evaluator_counts(umd_masks):
    total = sum(affmetrics.confusion(p, g, 8) for _, p, g in umd_masks)
    ev = affmetrics.Evaluator(num_classes=8)
    for k, p, g in umd_masks:
        ev.update(p, g, key=k)
    for c in ev.compute()["classes"]:
        i = c["id"]
        assert c["tp"] == total[i, i]
        assert c["fn"] == total[i].sum() - total[i, i]
        assert c["fp"] == total[:, i].sum() - total[i, i]


def rle(runs, h, w):
    vals = np.repeat(np.array(runs[0::2], dtype=np.int64), np.array(runs[1::2], dtype=np.int64))
    return vals.reshape(h, w)


def test_weighted_fbeta_matches_scipy_golden_cases():
    """fixtures/fbeta: 221 cases scored by scripts/golden_fbeta.py (SciPy EDT
    and convolve2d, written from docs/metrics.md, not from our code)."""
    expected = {}
    with open(FIXTURES / "fbeta" / "expected.csv") as f:
        for row in csv.DictReader(f):
            expected[(row["id"], int(row["class"]), float(row["beta"]), row["legacy"] == "true")] = float(row["fbeta"])
    checked = 0
    with open(FIXTURES / "fbeta" / "cases.jsonl") as f:
        for line in f:
            case = json.loads(line)
            if case["ignore"] is not None or "pred" not in case:
                continue  # ignore-id and score-map cases need the evaluator's extras
            h, w = case["height"], case["width"]
            gt, pred = rle(case["gt"], h, w), rle(case["pred"], h, w)
            for beta, legacy in case["params"]:
                for c in range(case["classes"]):
                    want = expected.get((case["id"], c, float(beta), legacy))
                    got = affmetrics.weighted_fbeta(pred == c, gt == c, beta=beta, fwb_legacy_beta=legacy)
                    if want is None:
                        assert got is None or not (gt == c).any()
                        if not (gt == c).any():
                            assert got is None
                        continue
                    assert abs(got - want) <= 1e-9, (case["id"], c, beta)
                    checked += 1
    assert checked > 300


def test_weighted_fbeta_edges():
    a = np.zeros((5, 5), bool)
    assert affmetrics.weighted_fbeta(a, a) is None  # no annotated pixel: undefined
    b = a.copy()
    b[1:3, 1:4] = True
    assert affmetrics.weighted_fbeta(b, b) == pytest.approx(1.0, abs=1e-9)
    # An empty prediction is not 0 on a small object (the Gaussian smoothing of
    # the errors; cases "nopred" of the golden file), but well below perfect.
    assert affmetrics.weighted_fbeta(a, b) < 0.9
    assert affmetrics.weighted_fbeta(b.astype(np.uint8), b) == affmetrics.weighted_fbeta(b, b)
    with pytest.raises(ValueError, match="threshold scores"):
        affmetrics.weighted_fbeta(b.astype(float), b)


def test_rescale_mask_matches_golden():
    """fixtures/rescale: masks rescaled by scripts/golden_rescale.py
    (fractions.Fraction and NumPy index vectors)."""
    sets = {"x0.5": "0.5", "x0.667": "2/3", "x1": "1", "x1.5": "1.5", "x2": "2"}
    inputs = FIXTURES / "rescale" / "input" / "masks"
    checked = 0
    for src in sorted(inputs.iterdir()):
        mask = affmetrics.read_mask(src)
        for name, factor in sets.items():
            want = affmetrics.read_mask(FIXTURES / "rescale" / "expected" / "masks" / "centre" / name / (src.stem + ".png"))
            got = affmetrics.rescale_mask(mask, factor)
            assert np.array_equal(got, want), (src.name, name)
            checked += 1
    assert checked == 25
    m8 = np.array([[1, 2], [3, 4]], dtype=np.uint8)
    assert affmetrics.rescale_mask(m8, "2").dtype == np.uint8
    assert np.array_equal(affmetrics.rescale_mask(m8, 1), m8)
    with pytest.raises(ValueError, match="factor"):
        affmetrics.rescale_mask(m8, "-1")


def test_occupancy_matches_golden_and_numpy():
    rows = {}
    with open(FIXTURES / "rescale" / "expected" / "umd-mini" / "occupancy.csv") as f:
        for row in csv.DictReader(f):
            if row["set"] == "original":
                rows[row["image"]] = float(row["occupancy"])
    assert rows
    for image, want in rows.items():
        mask = affmetrics.read_mask(UMD_MINI / "gt" / image)
        assert affmetrics.occupancy(mask) == pytest.approx(want, rel=1e-12)
        assert affmetrics.occupancy(mask) == pytest.approx(100.0 * np.mean(mask != 0), rel=1e-12)
        objs = [1, 2]
        assert affmetrics.occupancy(mask, object_classes=objs) == pytest.approx(100.0 * np.isin(mask, objs).mean(), rel=1e-12)


def test_read_mask_reads_what_score_reads():
    key, pred, gt = fixture_pairs()[0]
    m = affmetrics.read_mask(gt)
    assert m.dtype == np.uint16 and m.shape == (120, 160)
    with pytest.raises(FileNotFoundError):
        affmetrics.read_mask(UMD_MINI / "nope.png")


def test_dir_lists_the_public_names_only():
    import affmetrics

    names = dir(affmetrics)
    assert names == sorted(affmetrics.__all__)
    assert "Evaluator" in names and "score" in names
    assert not any(n.startswith("_") and n != "__version__" for n in names)
    assert "Optional" not in names
