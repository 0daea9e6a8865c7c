"""affmetrics.sod.Evaluator: PySODMetrics' numbers and dict shapes (against
pysodmetrics itself when it is installed, else against the goldens it wrote
in fixtures/sod), batches, pickling, merging and refused inputs."""

from __future__ import annotations

import json
import pickle
import warnings

import numpy as np
import pytest

import affmetrics
from affmetrics.sod import Evaluator

from conftest import FIXTURES

SOD = FIXTURES / "sod"
TOL = 1e-12


def _pairs():
    """The fixture pairs in key order, as the arrays a PySODMetrics user
    hands over: uint8 / uint16 maps, float NPY maps, uint8 annotations."""
    out = []
    for gt_path in sorted((SOD / "gt").glob("*.png")):
        key = gt_path.stem
        gt = affmetrics.read_mask(str(gt_path)).astype(np.uint8)
        npy = SOD / "pred" / f"{key}.npy"
        if npy.exists():
            pred = np.load(npy)
        else:
            raw = affmetrics.read_mask(str(SOD / "pred" / f"{key}.png"))
            pred = raw if key.endswith("16bit") else raw.astype(np.uint8)
        out.append((key, pred, gt))
    return out


def _golden():
    return json.loads((SOD / "golden.json").read_text())


def _evaluator(pairs):
    ev = Evaluator()
    for _, pred, gt in pairs:
        ev.step(pred, gt)
    return ev


def test_get_results_has_pysodmetrics_shapes_and_values():
    g = _golden()["results"]
    res = _evaluator(_pairs()).get_results()
    assert set(res) == {"fm", "pr", "em", "sm", "wfm", "mae"}
    assert set(res["fm"]) == {"adp", "curve"} and set(res["pr"]) == {"p", "r"}
    for k in ("sm", "wfm", "mae"):
        assert abs(res[k] - g[k]) <= TOL, k
    for m in ("fm", "em"):
        assert abs(res[m]["adp"] - g[m]["adp"]) <= TOL
        assert res[m]["curve"].shape == (256,)
        np.testing.assert_allclose(res[m]["curve"], g[m]["curve"], rtol=0, atol=TOL)
    for k in ("p", "r"):
        np.testing.assert_allclose(res["pr"][k], g["pr"][k], rtol=0, atol=TOL)


def test_compute_is_the_cli_document():
    s = _golden()["summary"]
    doc = _evaluator(_pairs()).compute()
    assert set(doc) == {"mae", "smeasure", "wfmeasure", "fmeasure", "emeasure", "images", "config"}
    for k in ("mae", "smeasure", "wfmeasure"):
        assert abs(doc[k] - s[k]) <= TOL
    for m in ("fmeasure", "emeasure"):
        for k in ("adaptive", "mean", "max"):
            assert abs(doc[m][k] - s[m][k]) <= TOL, (m, k)


def test_against_pysodmetrics_itself_on_random_maps():
    pysod = pytest.importorskip("py_sod_metrics")
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(3)
    ours = Evaluator()
    theirs = [pysod.MAE(), pysod.Smeasure(), pysod.Emeasure(), pysod.Fmeasure(), pysod.WeightedFmeasure()]
    for _ in range(6):
        gt = np.zeros((40, 50), np.uint8)
        gt[rng.integers(0, 20):rng.integers(21, 40), rng.integers(0, 25):rng.integers(26, 50)] = 255
        pred = np.clip(gt * 0.7 + rng.uniform(0, 90, gt.shape), 0, 255).astype(np.uint8)
        ours.step(pred, gt)
        for m in theirs:
            m.step(pred, gt)
    expected = {}
    for m in theirs:
        expected.update(m.get_results())
    res = ours.get_results()
    for k in ("sm", "wfm", "mae"):
        assert abs(res[k] - expected[k]) <= TOL, k
    for m in ("fm", "em"):
        assert abs(res[m]["adp"] - expected[m]["adp"]) <= TOL
        np.testing.assert_allclose(res[m]["curve"], expected[m]["curve"], rtol=0, atol=TOL)
    np.testing.assert_allclose(res["pr"]["p"], expected["pr"]["p"], rtol=0, atol=TOL)


def test_a_batch_equals_single_steps_and_pickle_and_merge_are_exact():
    rng = np.random.default_rng(5)
    preds = rng.integers(0, 256, (5, 16, 20)).astype(np.uint8)
    gts = (rng.uniform(size=(5, 16, 20)) > 0.6).astype(np.uint8) * 255
    one = Evaluator()
    for p, g in zip(preds, gts):
        one.step(p, g)
    batch = Evaluator()
    batch.step(preds, gts)
    assert batch.compute() == one.compute()
    a, b = Evaluator(), Evaluator()
    a.step(preds[:2], gts[:2])
    b.step(preds[2:], gts[2:])
    assert Evaluator.merged([b, a]).compute() == one.compute()
    again = pickle.loads(pickle.dumps(a))
    again.merge(b)
    assert again.compute() == one.compute()
    assert again.images == 5


def test_float_bool_and_uint16_inputs():
    gt = np.zeros((8, 8), bool)
    gt[2:6, 2:6] = True
    levels = np.arange(64, dtype=np.uint16).reshape(8, 8) * 1000
    a, b = Evaluator(), Evaluator()
    a.step(levels, gt)
    b.step(levels / 65535.0, gt.astype(np.uint8) * 255)
    assert a.compute() == b.compute()


def test_refused_inputs_say_what_is_wrong():
    ev = Evaluator()
    gt = np.zeros((4, 4), np.uint8)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        ev.step(np.full((4, 4), 1.5), gt)
    with pytest.raises(ValueError, match="NaN|nan"):
        ev.step(np.full((4, 4), np.nan), gt)
    with pytest.raises(ValueError, match="shape mismatch"):
        ev.step(np.zeros((4, 5)), gt)
    with pytest.raises(ValueError, match="uint8"):
        ev.step(np.zeros((4, 4), np.int64), gt)
    with pytest.raises(ValueError, match="dimensions"):
        ev.step(np.zeros(4), np.zeros(4, np.uint8))
    with pytest.raises(ValueError, match="no image"):
        ev.get_results()
    with pytest.raises(ValueError):
        Evaluator(wfm_empty_gt="maybe")
    with pytest.raises(ValueError):
        pickle.loads(pickle.dumps(ev)).merge(Evaluator(normalize=False))
    assert ev.images == 0  # nothing refused was added


def test_integer_maps_give_the_cli_numbers_bit_for_bit(cli, tmp_path):
    # uint8 / uint16 arrays are measured from their levels as the command
    # line measures PNGs: the same sums, so the same bits, not just 1e-12.
    import shutil
    import subprocess

    pairs = [(k, p, g) for k, p, g in _pairs() if p.dtype != np.float64 and p.dtype != np.float32]
    for side in ("pred", "gt"):
        (tmp_path / side).mkdir()
    for k, _, _ in pairs:
        shutil.copy(SOD / "pred" / f"{k}.png", tmp_path / "pred" / f"{k}.png")
        shutil.copy(SOD / "gt" / f"{k}.png", tmp_path / "gt" / f"{k}.png")
    doc = _evaluator(pairs).compute()
    out = subprocess.run(
        [cli, "sod", str(tmp_path / "pred"), str(tmp_path / "gt"), "--format", "json", "-q"],
        check=True, capture_output=True, text=True,
    )
    ref = json.loads(out.stdout)
    assert ref["images"] == doc["images"] == len(pairs) >= 10
    for k in ("mae", "smeasure", "wfmeasure"):
        assert doc[k] == ref[k], k
    for m in ("fmeasure", "emeasure"):
        assert doc[m] == ref[m], m
