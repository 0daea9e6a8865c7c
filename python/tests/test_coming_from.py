"""docs/python.md's "Coming from torchmetrics or mmseg" table: each row's
affmetrics spelling gives the number the other tool's convention gives, as
an independent NumPy re-implementation of mmseg's IoUMetric computes it
(scripts/golden_mmseg.py → fixtures/semseg/*/expected*.json). The table
and the tests are held to each other: a row naming no test fails."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import affmetrics
from conftest import FIXTURES, REPO

SEMSEG = FIXTURES / "semseg"
CITY = SEMSEG / "cityscapes"
ADE = SEMSEG / "ade20k"


def golden(path):
    return json.loads(path.read_text())


def pairs(root, gt="gt"):
    preds = sorted((root / "pred").glob("*.png"))
    assert preds
    return [(affmetrics.read_mask(p), affmetrics.read_mask(root / gt / p.name)) for p in preds]


def evaluate(root, gt="gt", **kwargs):
    ev = affmetrics.Evaluator(**kwargs)
    for p, g in pairs(root, gt):
        ev.update(p, g)
    return ev


def close(a, b):
    return a == pytest.approx(b, rel=1e-12, abs=1e-15)


def test_reduce_zero_label():
    want = golden(ADE / "expected.json")["dataset_mean"]
    for kwargs in (
        {"preset": "ade20k"},
        {"num_classes": 150, "background": None, "ignore_index": 255, "reduce_zero_label": True},
    ):
        mean = evaluate(ADE, **kwargs).compute()["mean"]
        assert close(mean["jaccard"], want["iou"]), kwargs
        assert close(mean["recall"], want["acc"]), kwargs


def test_ignore_index():
    want = golden(CITY / "expected.json")
    doc = evaluate(CITY, num_classes=19, background=None, ignore_index=255).compute()
    assert close(doc["mean"]["jaccard"], want["dataset_mean"]["iou"])
    # Without it the 255 pixels are no class: refused, not counted.
    with pytest.raises(ValueError, match="255"):
        evaluate(CITY, num_classes=19, background=None)


def test_label_map():
    want = golden(CITY / "expected_labelids.json")["dataset_mean"]
    table = CITY / "labelid_to_trainid.csv"
    rows = [r.split(",") for r in table.read_text().splitlines()[1:] if r.strip()]
    as_dict = {int(a): int(b) for a, b in rows}
    for label_map in (as_dict, str(table)):
        mean = evaluate(CITY, "gt_labelids", preset="cityscapes", label_map=label_map).compute()["mean"]
        assert close(mean["jaccard"], want["iou"]), type(label_map)


def test_miou_macc_aacc():
    want = golden(CITY / "expected.json")
    doc = evaluate(CITY, preset="cityscapes").compute()
    assert close(doc["mean"]["jaccard"], want["dataset_mean"]["iou"])
    assert close(doc["mean"]["recall"], want["dataset_mean"]["acc"])
    assert close(doc["pixel_accuracy"], want["aAcc"])


def test_every_class():
    # The preset counts every class; so does background=None on a plain
    # class count, and the default background 0 gives another mean.
    want = golden(CITY / "expected.json")["dataset_mean"]["iou"]
    every = evaluate(CITY, num_classes=19, background=None, ignore_index=255).compute()
    assert close(every["mean"]["jaccard"], want)
    assert every["mean_classes"] == list(range(19))
    default = evaluate(CITY, num_classes=19, ignore_index=255).compute()
    assert 0 not in default["mean_classes"]
    assert not close(default["mean"]["jaccard"], want)


def test_zero_division():
    # On ADE20K some classes are predicted but never annotated: their
    # recall is 0/0, which torchmetrics counts as 0 and the default leaves out.
    for root, preset in ((CITY, "cityscapes"), (ADE, "ade20k")):
        want = golden(root / "expected.json")["torchmetrics_macro_zero_division"]
        ev = evaluate(root, preset=preset)
        doc = ev.compute(undefined_as="zero")
        assert close(doc["mean"]["precision"], want["precision"]), preset
        assert close(doc["mean"]["recall"], want["recall"]), preset
        assert doc["config"]["undefined_as"] == "zero"
        assert "undefined_as" not in ev.compute()["config"]
    skip = ev.compute()
    assert not close(skip["mean"]["recall"], want["recall"])
    for bad in ({"bootstrap": 100}, {"average": "images"}):
        with pytest.raises(ValueError, match="undefined_as='zero'"):
            ev.compute(undefined_as="zero", **bad)
    with pytest.raises(ValueError, match="'skip' or 'zero'"):
        ev.compute(undefined_as="nan")
    with pytest.raises(TypeError, match="undefined_as must be 'skip' or 'zero', not NoneType"):
        ev.compute(undefined_as=None)


def test_micro():
    want = golden(CITY / "expected.json")["micro_iou"]
    assert close(evaluate(CITY, preset="cityscapes").compute()["micro_jaccard"], want)


def test_fw_iou():
    want = golden(CITY / "expected.json")["fwIoU"]
    assert close(evaluate(CITY, preset="cityscapes").compute()["frequency_weighted_jaccard"], want)


def test_mfscore():
    for root in (CITY, ADE):
        want = golden(root / "expected.json")["mFscore"]
        preset = "cityscapes" if root == CITY else "ade20k"
        classes = evaluate(root, preset=preset).compute()["classes"]
        dice = [c["dice"] for c in classes if c["tp"] > 0]
        assert close(math.fsum(dice) / len(dice), want), preset


def test_over_images():
    want = golden(CITY / "expected.json")["over_images_mean"]
    mean = evaluate(CITY, preset="cityscapes").compute(average="images")["mean"]["mean_over_images"]
    assert close(mean["jaccard"], want["iou"])
    assert close(mean["recall"], want["acc"])
    assert close(mean["precision"], want["precision"])
    assert close(mean["dice"], want["dice"])


def test_confusion_matrix():
    want = np.array(golden(CITY / "expected.json")["confusion"], dtype=np.int64)
    got = evaluate(CITY, preset="cityscapes").confusion_matrix()
    assert got.dtype == np.int64 and got.shape == (19, 20)
    np.testing.assert_array_equal(got, want)


def test_logits():
    # One-hot scores of the predicted ids (a tie-free argmax): the same
    # numbers as the label masks; a tie goes to the lower class.
    want = golden(CITY / "expected.json")["dataset_mean"]["iou"]
    ev = affmetrics.Evaluator(preset="cityscapes")
    for p, g in pairs(CITY):
        scores = np.zeros((1, 19, *p.shape), dtype=np.float32)
        rows, cols = np.indices(p.shape)
        scores[0, p.astype(np.int64), rows, cols] = 1.0
        ev.update(scores, g[None], argmax=True)
    assert close(ev.compute()["mean"]["jaccard"], want)
    tie = affmetrics.Evaluator(num_classes=3, background=None)
    tie.update(np.ones((3, 1, 1), dtype=np.float64), np.zeros((1, 1), dtype=np.uint8), argmax=True)
    assert tie.compute()["classes"][0]["tp"] == 1


def test_every_row_of_the_table_names_a_test():
    text = (REPO / "docs" / "python.md").read_text()
    section = text.split("## Coming from torchmetrics or mmseg", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ") and "---" not in line]
    named = [re.findall(r"`([a-z_]+)`\s*\|\s*$", row) for row in rows[1:]]
    assert len(rows) > 10
    for row, name in zip(rows[1:], named):
        assert name, f"a row names no test: {row}"
        assert f"test_{name[0]}" in globals(), f"no test_{name[0]} for: {row}"
