"""group_by= (the CLI's --group-by): the bootstrap resamples whole groups of
keys, on fixtures/sequences (12 sequences x 8 near-duplicate frames); the
numbers equal the CLI's, and bad specs or keys are clear errors."""

from __future__ import annotations

import pytest

import affmetrics
from conftest import FIXTURES

SEQ = FIXTURES / "sequences"
NAMES = ["background", "object", "hand"]


def evaluator():
    ev = affmetrics.Evaluator(class_names=NAMES)
    gt = {p.relative_to(SEQ / "gt").with_suffix("").as_posix(): p for p in (SEQ / "gt").rglob("*.png")}
    for key in sorted(gt):
        pred = SEQ / "pred_a" / (key + ".png")
        ev.update(affmetrics.read_mask(pred), affmetrics.read_mask(gt[key]), key=key)
    return ev


def width(doc):
    lo, hi = doc["mean"]["jaccard_ci"]
    return hi - lo


def test_compute_resamples_sequences(run_cli):
    ev = evaluator()
    grouped = ev.compute(bootstrap=2000, seed=5, group_by="dir:1")
    assert grouped["bootstrap"]["resampling_unit"] == "group (dir:1)"
    assert grouped["bootstrap"]["groups"] == 12
    frames = ev.compute(bootstrap=2000, seed=5)
    assert "resampling_unit" not in frames["bootstrap"]
    assert width(grouped) > 2 * width(frames)
    cli_doc, _ = run_cli(SEQ / "pred_a", SEQ / "gt", "--class-names", ",".join(NAMES),
                         "--bootstrap", "2000", "--seed", "5", "--group-by", "dir:1")
    assert grouped["classes"] == cli_doc["classes"] and grouped["mean"] == cli_doc["mean"]
    assert grouped["bootstrap"] == cli_doc["bootstrap"]


def test_score_group_by_equals_cli(run_cli):
    args = ["--class-names", ",".join(NAMES), "--bootstrap", "500", "--seed", "2"]
    cli_doc, _ = run_cli(SEQ / "pred_a", SEQ / "gt", *args, "--group-by", "regex:^(seq[0-9]+)/")
    res = affmetrics.score(SEQ / "pred_a", SEQ / "gt", class_names=NAMES, bootstrap=500, seed=2,
                           group_by="regex:^(seq[0-9]+)/")
    assert res == cli_doc


def test_bad_specs_and_keys_are_errors():
    ev = evaluator()
    with pytest.raises(ValueError, match="give bootstrap=B too"):
        ev.compute(group_by="dir:1")
    with pytest.raises(ValueError, match="directories count from 1"):
        ev.compute(bootstrap=200, group_by="dir:0")
    with pytest.raises(ValueError, match="no capture group"):
        ev.compute(bootstrap=200, group_by="regex:seq")
    with pytest.raises(TypeError, match="group_by must be a string"):
        ev.compute(bootstrap=200, group_by=1)
    with pytest.raises(ValueError, match='image "seq01/0001" has only 1 directory'):
        ev.compute(bootstrap=200, group_by="dir:2")
    with pytest.raises(ValueError, match="in 1 group"):
        ev.compute(bootstrap=200, group_by="regex:^(seq)")
    with pytest.raises(ValueError, match='image "seq01/0001" has only 1 directory'):
        affmetrics.score(SEQ / "pred_a", SEQ / "gt", class_names=NAMES, bootstrap=200, group_by="dir:2")
