"""compute(), per_image() and score() give `affmetrics score`'s numbers
exactly (same floats), on the bundled fixtures; and the independent NumPy
golden values of fixtures/umd-mini/expected."""

from __future__ import annotations

import csv
import io
import json
import math
import shutil

import numpy as np
import pytest

import affmetrics
from conftest import FIXTURES, UMD_MINI, numbers

PRED, GT = UMD_MINI / "pred", UMD_MINI / "gt"


def evaluate(masks, **kwargs):
    ev = affmetrics.Evaluator(**kwargs)
    for key, pred, gt in masks:
        ev.update(pred, gt, key=key)
    return ev


def test_compute_equals_cli_json(umd_masks, run_cli):
    cli_doc, _ = run_cli(PRED, GT, "--preset", "umd")
    res = evaluate(umd_masks, preset="umd").compute()
    assert numbers(res) == numbers(cli_doc)
    assert res["images"] == 20
    # The config fields that do not name folders are the CLI's too.
    for k in ("classes", "background", "ignore_index", "metrics", "fwb"):
        assert res["config"][k] == cli_doc["config"][k]


def test_undefined_values_are_none(umd_masks):
    res = evaluate(umd_masks, preset="umd").compute()
    by_name = {c["name"]: c for c in res["classes"]}
    assert by_name["scoop"]["recall"] is None  # never annotated
    assert by_name["scoop"]["fwb"] is None and by_name["scoop"]["fwb_images"] == 0
    assert by_name["pound"]["precision"] is None  # never predicted
    for m in ("jaccard", "precision", "recall", "dice", "fwb"):
        assert by_name["support"][m] is None
    for c in res["classes"]:
        for v in c.values():
            assert not (isinstance(v, float) and (math.isnan(v) or v < 0))


def test_per_image_equals_cli_csv(umd_masks, run_cli):
    _, cli_csv = run_cli(PRED, GT, "--preset", "umd")
    ev = evaluate(umd_masks, preset="umd")
    assert ev.per_image_csv() == cli_csv
    rows = ev.per_image()
    cli_rows = list(csv.DictReader(io.StringIO(cli_csv)))
    assert len(rows) == len(cli_rows) == 20 * 8
    for ours, theirs in zip(rows, cli_rows):
        for k, v in theirs.items():
            if v == "":
                assert ours[k] is None, (k, ours)
            elif k in ("image", "class"):
                assert ours[k] == v
            elif k in ("tp", "fp", "fn", "tn"):
                assert ours[k] == int(v) and isinstance(ours[k], int)
            else:
                assert ours[k] == float(v)


def test_batch_update_equals_pairwise(umd_masks, run_cli):
    cli_doc, cli_csv = run_cli(PRED, GT, "--preset", "umd")
    preds = np.stack([p for _, p, _ in umd_masks])
    gts = np.stack([g for _, _, g in umd_masks])
    keys = [k for k, _, _ in umd_masks]
    ev = affmetrics.Evaluator(preset="umd")
    ev.update(preds[:7], gts[:7], keys=keys[:7])
    ev.update(preds[7:], gts[7:], key=keys[7:])  # a list as key is a batch too
    assert numbers(ev.compute()) == numbers(cli_doc)
    assert ev.per_image_csv() == cli_csv


def test_golden_values_of_independent_numpy_code(umd_masks):
    """fixtures/umd-mini/expected: counts and ratios by scripts/golden_scores.py
    and scripts/golden_fbeta.py (NumPy/SciPy, not our code)."""
    golden = json.loads((UMD_MINI / "expected" / "summary.json").read_text())
    golden_fwb = json.loads((UMD_MINI / "expected" / "fbeta_summary.json").read_text())
    res = evaluate(umd_masks, num_classes=8).compute()
    assert res["pixel_accuracy"] == golden["pixel_accuracy"]
    for ours, theirs in zip(res["classes"], golden["classes"]):
        for k in ("tp", "fp", "fn", "tn", "jaccard", "precision", "recall", "dice"):
            assert ours[k] == theirs[k], (ours["id"], k)
    for m in ("jaccard", "precision", "recall", "dice"):
        # The golden mean is math.fsum / n, ours a plain sum: one ulp apart at most.
        assert abs(res["mean"][m] - golden["mean"][m]) <= 4e-16
    fwb_by_id = {c["id"]: c for c in golden_fwb["classes"]}
    for c in res["classes"]:
        want = fwb_by_id[c["id"]]["fwb"]
        if want is None:
            assert c["fwb"] is None
        else:
            assert abs(c["fwb"] - want) <= 1e-9
    assert abs(res["mean"]["fwb"] - golden_fwb["mean"]["fwb"]) <= 1e-9


@pytest.mark.parametrize(
    "kwargs, args",
    [
        (dict(num_classes=8, background=None), ["--classes", "8", "--background", "none"]),
        (dict(num_classes=8, ignore_index=7), ["--classes", "8", "--ignore-index", "7"]),
        (dict(preset="umd", metrics="jaccard"), ["--preset", "umd", "--metrics", "jaccard"]),
        (dict(preset="umd", metrics="fwb", beta=0.5), ["--preset", "umd", "--metrics", "fwb", "--beta", "0.5"]),
    ],
)
def test_options_match_cli(umd_masks, run_cli, kwargs, args):
    masks = umd_masks
    if kwargs.get("ignore_index") == 7:
        # Class 7 becomes the ignore id: 8 ids, 7 classes.
        kwargs = dict(kwargs, num_classes=7)
        args = ["--classes", "7", "--ignore-index", "7"]
    cli_doc, cli_csv = run_cli(PRED, GT, *args)
    ev = evaluate(masks, **kwargs)
    assert numbers(ev.compute()) == numbers(cli_doc)
    assert ev.per_image_csv() == cli_csv


def test_compute_bootstrap_equals_cli(umd_masks, run_cli):
    cli_doc, _ = run_cli(PRED, GT, "--preset", "umd", "--bootstrap", "200", "--seed", "3")
    res = evaluate(umd_masks, preset="umd").compute(bootstrap=200, seed=3)
    assert numbers(res) == numbers(cli_doc)
    assert res["bootstrap"] == cli_doc["bootstrap"]
    assert "jaccard_ci" in res["classes"][1] and len(res["classes"][1]["jaccard_ci"]) == 2
    assert "recall_ci" not in res["classes"][3]  # undefined: no interval


def test_score_equals_cli(run_cli):
    cli_doc, cli_csv = run_cli(PRED, GT, "--preset", "umd", "--jobs", "2")
    res, rows = affmetrics.score(str(PRED), str(GT), preset="umd", jobs=2, per_image=True)
    assert res == cli_doc  # config, unpaired and the test set's fingerprint too
    assert len(rows) == len(list(csv.DictReader(io.StringIO(cli_csv))))
    assert res == affmetrics.score(PRED, GT, preset="umd", jobs=1) | {"config": res["config"]}


def test_score_bootstrap_and_suffix_equal_cli(run_cli, tmp_path):
    # A copy of the fixture whose annotations carry the UMD `_label` suffix.
    root = tmp_path / "umd"
    shutil.copytree(PRED, root / "pred")
    for p in GT.rglob("*.png"):
        dest = root / "gt" / p.relative_to(GT).parent / (p.stem + "_label.png")
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(p, dest)
    cli_doc, _ = run_cli(root / "pred", root / "gt", "--preset", "umd", "--gt-suffix", "_label",
                         "--bootstrap", "300", "--seed", "1")
    res = affmetrics.score(root / "pred", root / "gt", preset="umd", gt_suffix="_label",
                           jobs=2, bootstrap=300, seed=1)
    assert res == cli_doc
    assert res["classes"][1]["jaccard_ci"] == cli_doc["classes"][1]["jaccard_ci"]


@pytest.mark.parametrize(
    "kwargs, args",
    [
        (dict(num_classes=8, background=None, metrics="jaccard"), ["--classes", "8", "--background", "none", "--metrics", "jaccard"]),
        (dict(class_names=list(affmetrics.UMD), beta=2.0, fwb_legacy_beta=True), ["--class-names", ",".join(affmetrics.UMD), "--beta", "2", "--fwb-legacy-beta"]),
    ],
)
def test_score_options_match_cli(run_cli, kwargs, args):
    cli_doc, cli_csv = run_cli(PRED, GT, *args)
    res, rows = affmetrics.score(PRED, GT, per_image=True, **kwargs)
    assert res == cli_doc
    cli_rows = list(csv.DictReader(io.StringIO(cli_csv)))
    assert [r["fwb"] for r in rows] == [float(r["fwb"]) if r["fwb"] else None for r in cli_rows]


def test_per_image_as_frame(umd_masks):
    pd = pytest.importorskip("pandas")
    df = evaluate(umd_masks[:2], preset="umd").per_image(as_frame=True)
    assert isinstance(df, pd.DataFrame) and len(df) == 16
    assert list(df.columns) == ["image", "class", "tp", "fp", "fn", "tn", "iou", "tpw", "fpw", "fnw", "fwb"]
