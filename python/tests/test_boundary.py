"""score(metrics=[..., "boundary"]) gives `affmetrics score --metrics
all,boundary`'s numbers exactly, on fixtures/boundary (thin parts, borders,
empty masks, ignore pixels); the Evaluator refuses the boundary measures it
does not compute, with a message that says where they are."""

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


def test_evaluator_refuses_boundary_and_names_score():
    with pytest.raises(ValueError, match=r"affmetrics\.score\(\.\.\., metrics=\['all', 'boundary'\]\)"):
        affmetrics.Evaluator(num_classes=4, metrics=["all", "boundary"])
    with pytest.raises(ValueError, match="unknown measure 'boundry'"):
        affmetrics.score(PRED, GT, num_classes=4, metrics=["boundry"])
