"""score(metrics=[..., "boundary"]) gives `affmetrics score --metrics
all,boundary`'s numbers exactly, on fixtures/boundary (thin parts, borders,
empty masks, ignore pixels); the Evaluator's boundary keywords are checked
as score()'s are, in the same words (its numbers: test_evaluator_parity.py)."""

from __future__ import annotations

import csv
import io

import pytest

import affmetrics
from conftest import FIXTURES, numbers

BOUNDARY = FIXTURES / "boundary"
PRED, GT = BOUNDARY / "pred", BOUNDARY / "gt"
FIELDS = ("boundary_iou", "boundary_intersection", "boundary_union", "bf",
          "bf_images", "hd95", "assd", "distance_images")


@pytest.mark.parametrize("metrics,flag", [(["all", "boundary"], "all,boundary"),
                                          ("boundary", "boundary")])
def test_score_equals_cli_with_boundary(run_cli, metrics, flag):
    cli_doc, cli_csv = run_cli(PRED, GT, "--classes", "4", "--ignore-index", "255",
                               "--metrics", flag)
    doc, rows = affmetrics.score(PRED, GT, num_classes=4, ignore_index=255,
                                 metrics=metrics, per_image=True)
    assert numbers(doc) == numbers(cli_doc)
    for ours, theirs in zip(doc["classes"], cli_doc["classes"]):
        for k in FIELDS:
            assert ours[k] == theirs[k], (ours["id"], k)
    for k in ("boundary_iou", "bf", "hd95", "assd"):
        assert doc["mean"][k] == cli_doc["mean"][k]
    assert doc["config"]["boundary"] == cli_doc["config"]["boundary"]
    cli_rows = list(csv.DictReader(io.StringIO(cli_csv)))
    assert len(rows) == len(cli_rows) == 9 * 4
    for ours, theirs in zip(rows, cli_rows):
        for k in ("biou", "bf", "hd95", "assd"):
            want = None if theirs[k] == "" else float(theirs[k])
            assert ours[k] == want, (ours["image"], ours["class"], k)


def test_score_without_boundary_is_unchanged():
    doc = affmetrics.score(PRED, GT, num_classes=4, ignore_index=255)
    assert "boundary_iou" not in doc["mean"]
    assert "boundary" not in doc["config"]


def test_a_misspelt_measure_is_refused_naming_it():
    with pytest.raises(ValueError, match="unknown measure 'boundry'"):
        affmetrics.score(PRED, GT, num_classes=4, metrics=["boundry"])
    with pytest.raises(ValueError, match="unknown measure 'boundry'"):
        affmetrics.Evaluator(num_classes=4, metrics=["all", "boundry"])


@pytest.mark.parametrize(
    "kwargs,words,error",
    [
        (dict(boundary_px=2), "boundary_ratio, boundary_px, spacing and bf_tolerance set the boundary measures: add boundary to metrics", ValueError),
        (dict(metrics=["all", "boundary"], spacing=[0.5]), "spacing takes two positive numbers", ValueError),
        (dict(metrics=["all", "boundary"], boundary_px=0), "boundary_px must be at least 1", ValueError),
        (dict(metrics=["all", "boundary"], boundary_ratio=1.5), "boundary_ratio must be a fraction of the diagonal in (0, 1], not 1.5", ValueError),
        (dict(metrics=["all", "boundary"], boundary_ratio=0.1, boundary_px=2), "boundary_ratio and boundary_px both set", ValueError),
        (dict(metrics=["all", "boundary"], bf_tolerance=1.5), "bf_tolerance must be a fraction of the diagonal in (0, 1) or a whole number of pixels, not 1.5", ValueError),
        (dict(metrics=["all", "boundary"], spacing=[1.0, -2.0]), "spacing takes two positive numbers", ValueError),
        (dict(metrics=["all", "boundary"], boundary_px=-1), "boundary_px=-1 is outside", ValueError),
        (dict(metrics=["all", "boundary"], boundary_ratio="0.1"), "boundary_ratio must be a number", TypeError),
        (dict(metrics=["all", "boundary"], spacing=["a", 1]), "spacing[] must be a number", TypeError),
    ],
)
def test_bad_boundary_keywords_of_the_evaluator_name_the_keyword_as_score_does(kwargs, words, error):
    with pytest.raises(error) as e:
        affmetrics.Evaluator(num_classes=4, ignore_index=255, **kwargs)
    assert words in str(e.value), str(e.value)
    # score() says the same of the same keywords.
    score_kwargs = dict(kwargs)
    with pytest.raises(error) as s:
        affmetrics.score(PRED, GT, num_classes=4, ignore_index=255, **score_kwargs)
    assert str(s.value) == str(e.value)
