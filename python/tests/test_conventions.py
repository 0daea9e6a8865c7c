"""The label conventions (presets, label maps, reduce-zero-label) give the
same documents through `affmetrics.score()` and `affmetrics.Evaluator` as
through `affmetrics score`, on the semantic-segmentation fixtures
(fixtures/semseg) and UMD; their errors name Python arguments."""

from __future__ import annotations

import json
import pickle
import subprocess

import numpy as np
import pytest

import affmetrics
from conftest import FIXTURES, UMD_MINI, numbers

SEMSEG = FIXTURES / "semseg"
CITY = SEMSEG / "cityscapes"
ADE = SEMSEG / "ade20k"
CITY_MAP = CITY / "labelid_to_trainid.csv"


def city_map_dict():
    rows = CITY_MAP.read_text().splitlines()[1:]
    return {int(a): int(b) for a, b in (r.split(",") for r in rows if r.strip())}


@pytest.fixture(scope="module")
def cli_json(cli, tmp_path_factory):
    """`affmetrics score PRED GT ARGS --json` as a document."""

    def run(pred, gt, *args: str):
        out = tmp_path_factory.mktemp("conv") / "s.json"
        cmd = [cli, "score", str(pred), str(gt), "-q", "--json", str(out), *args]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        return json.loads(out.read_text())

    return run


@pytest.mark.parametrize(
    "pred, gt, kwargs, args",
    [
        (CITY / "pred", CITY / "gt", {"preset": "cityscapes"}, ["--preset", "cityscapes"]),
        (
            CITY / "pred",
            CITY / "gt_labelids",
            {"preset": "cityscapes", "label_map": CITY_MAP},
            ["--preset", "cityscapes", "--label-map", str(CITY_MAP)],
        ),
        (
            CITY / "pred",
            CITY / "gt_labelids",
            {"preset": "cityscapes", "label_map": str(CITY_MAP), "label_map_on": "gt", "label_map_strict": True},
            ["--preset", "cityscapes", "--label-map", str(CITY_MAP), "--label-map-on", "gt", "--label-map-strict"],
        ),
        (ADE / "pred", ADE / "gt", {"preset": "ade20k"}, ["--preset", "ade20k"]),
        (
            ADE / "pred",
            ADE / "gt",
            {"num_classes": 150, "background": None, "ignore_index": 255, "reduce_zero_label": True},
            ["--classes", "150", "--background", "none", "--ignore-index", "255", "--reduce-zero-label"],
        ),
        (UMD_MINI / "pred", UMD_MINI / "gt", {"preset": "umd"}, ["--preset", "umd"]),
        (
            UMD_MINI / "pred",
            UMD_MINI / "gt",
            {"preset": "umd", "label_map": {7: 0}, "label_map_on": "both"},
            None,  # a dict has no file for the CLI: compared by numbers below
        ),
        (
            UMD_MINI / "pred",
            UMD_MINI / "gt",
            {"preset": "umd", "background": None, "ignore_index": 255},
            ["--preset", "umd", "--background", "none", "--ignore-index", "255"],
        ),
    ],
    ids=["city-train-ids", "city-label-ids", "city-strict", "ade20k", "ade-explicit", "umd", "umd-dict",
         "umd-no-bg"],
)
def test_score_and_evaluator_equal_cli_for_each_convention(cli_json, tmp_path, pred, gt, kwargs, args):
    check_evaluator(pred, gt, kwargs)
    if args is None:
        # The dict written as the map file the CLI reads.
        mapfile = tmp_path / "m.json"
        mapfile.write_text(json.dumps({str(k): v for k, v in kwargs["label_map"].items()}))
        args = ["--preset", "umd", "--label-map", str(mapfile), "--label-map-on", "both"]
        theirs = cli_json(pred, gt, *args)
        ours = affmetrics.score(pred, gt, **kwargs)
        assert ours["config"]["label_map"]["file"] == "<dict>"
        assert ours["config"]["label_map"] | {"file": None} == theirs["config"]["label_map"] | {"file": None}
        assert ours | {"config": None} == theirs | {"config": None}
        return
    theirs = cli_json(pred, gt, *args)
    ours = affmetrics.score(pred, gt, **kwargs)
    # Everything equal: every float, the config (label map and
    # reduce_zero_label included), the fingerprint.
    assert ours == theirs


def mask_pairs(pred, gt):
    """[(key, pred, gt)] as arrays, paired by relative path without
    extension (as `score` pairs files), sorted by key."""

    def files(root):
        return {p.relative_to(root).with_suffix("").as_posix(): p for p in root.rglob("*") if p.is_file()}

    preds, gts = files(pred), files(gt)
    assert sorted(preds) == sorted(gts)
    return [(k, affmetrics.read_mask(preds[k]), affmetrics.read_mask(gts[k])) for k in sorted(preds)]


def check_evaluator(pred, gt, kwargs):
    """The Evaluator fed the same masks (read as the CLI reads them, in key
    order) gives score()'s numbers and config, and keeps its conventions
    through a pickle."""
    doc = affmetrics.score(pred, gt, **kwargs)
    pairs = mask_pairs(pred, gt)
    assert len(pairs) == doc["images"]
    ev = affmetrics.Evaluator(**kwargs)
    half = None
    for i, (key, p, g) in enumerate(pairs):
        ev.update(p, g, key=key)
        if i == 1:
            half = pickle.loads(pickle.dumps(ev))
    res = ev.compute()
    assert numbers(res) == numbers(doc)
    for k in ("classes", "background", "ignore_index", "metrics", "fwb", "reduce_zero_label", "label_map"):
        assert res["config"].get(k) == doc["config"].get(k), k
    # A pickled evaluator goes on applying them.
    assert half is not None
    rest = affmetrics.Evaluator(**kwargs)
    for key, p, g in pairs[2:]:
        rest.update(p, g, key=key)
    assert half.merge(rest).compute() == res


def test_evaluator_applies_the_conventions_to_any_integer_dtype():
    ev = affmetrics.Evaluator(num_classes=3, background=None, ignore_index=255, reduce_zero_label=True)
    ev.update(np.array([[0, 1], [2, 2]], np.int64), np.array([[1, 2], [3, 0]], np.int64))
    by_hand = affmetrics.Evaluator(num_classes=3, background=None, ignore_index=255)
    by_hand.update(np.array([[0, 1], [2, 2]], np.uint16), np.array([[0, 1], [2, 255]], np.uint16))
    assert ev.compute()["classes"] == by_hand.compute()["classes"]
    # The prediction is not rewritten: its ids are still checked.
    with pytest.raises(ValueError, match="prediction"):
        ev.update(np.array([[3]], np.int64), np.array([[1]], np.int64))
    with pytest.raises(ValueError, match=r"id 70000|65535|out of range"):
        ev.update(np.array([[0]], np.int64), np.array([[70000]], np.int64))
    # An annotation id the strict map does not list names the pair.
    strict = affmetrics.Evaluator(num_classes=3, label_map={7: 0, 8: 1}, label_map_strict=True)
    with pytest.raises(ValueError, match=r"key 'k'.*annotation holds id 9 \(1 px\).*strict label map"):
        strict.update(np.array([[0, 1]]), np.array([[7, 9]]), key="k")
    assert strict.num_images == 0
    # Evaluators of other conventions do not merge.
    with pytest.raises(ValueError, match="label conventions"):
        ev.merge(by_hand)


def test_evaluator_convention_errors_name_python_arguments():
    with pytest.raises(ValueError, match="ignore_index=") as e:
        affmetrics.Evaluator(num_classes=150, background=None, reduce_zero_label=True)
    assert "--" not in str(e.value)
    with pytest.raises(ValueError, match="give label_map= too"):
        affmetrics.Evaluator(num_classes=3, label_map_strict=True)
    with pytest.raises(ValueError, match="label_map_on must be"):
        affmetrics.Evaluator(num_classes=3, label_map={1: 2}, label_map_on="left")


def test_a_dict_label_map_equals_its_file(tmp_path):
    by_file = affmetrics.score(CITY / "pred", CITY / "gt_labelids", preset="cityscapes", label_map=CITY_MAP)
    by_dict = affmetrics.score(CITY / "pred", CITY / "gt_labelids", preset="cityscapes", label_map=city_map_dict())
    assert by_dict["config"]["label_map"]["pairs"] == by_file["config"]["label_map"]["pairs"]
    assert by_dict | {"config": None} == by_file | {"config": None}
    # And the label ids, mapped, score as the train ids do.
    train = affmetrics.score(CITY / "pred", CITY / "gt", preset="cityscapes")
    assert [c["jaccard"] for c in by_dict["classes"]] == [c["jaccard"] for c in train["classes"]]


def test_preset_background_and_ignore_apply_when_not_given():
    doc = affmetrics.score(CITY / "pred", CITY / "gt", preset="cityscapes")
    assert doc["config"]["background"] is None and doc["config"]["ignore_index"] == 255
    # Given explicitly, 0 is a background (not the preset's "none").
    doc = affmetrics.score(CITY / "pred", CITY / "gt", preset="cityscapes", background=0)
    assert doc["config"]["background"] == 0
    ade = affmetrics.score(ADE / "pred", ADE / "gt", preset="ade20k")
    assert ade["config"]["reduce_zero_label"] is True and ade["config"]["ignore_index"] == 255
    umd = affmetrics.score(UMD_MINI / "pred", UMD_MINI / "gt", preset="umd")
    assert umd["config"]["background"] == 0 and "reduce_zero_label" not in umd["config"]


def test_convention_errors_name_python_arguments(tmp_path):
    pred, gt = ADE / "pred", ADE / "gt"
    with pytest.raises(ValueError, match=r"ignore_index=") as e:
        affmetrics.score(pred, gt, num_classes=150, background=None, reduce_zero_label=True)
    assert "--" not in str(e.value)
    with pytest.raises(ValueError, match="label_map_on must be 'gt', 'pred' or 'both'"):
        affmetrics.score(CITY / "pred", CITY / "gt_labelids", preset="cityscapes", label_map=CITY_MAP,
                         label_map_on="annotations")
    for kwargs in ({"label_map_strict": True}, {"label_map_on": "both"}):
        with pytest.raises(ValueError, match="give label_map= too"):
            affmetrics.score(CITY / "pred", CITY / "gt", preset="cityscapes", **kwargs)
    with pytest.raises(TypeError, match="label_map takes a dict"):
        affmetrics.score(CITY / "pred", CITY / "gt", preset="cityscapes", label_map=[(7, 0)])
    with pytest.raises(ValueError, match="label_map"):
        affmetrics.score(CITY / "pred", CITY / "gt", preset="cityscapes", label_map={7: 70000})
    with pytest.raises(ValueError, match="lists no ids"):
        affmetrics.score(CITY / "pred", CITY / "gt", preset="cityscapes", label_map={})
    with pytest.raises(TypeError, match="reduce_zero_label must be True or False"):
        affmetrics.score(pred, gt, preset="ade20k", reduce_zero_label="yes")
    with pytest.raises(ValueError, match="unknown preset.*cityscapes, ade20k"):
        affmetrics.score(pred, gt, preset="coco")
    # A strict map missing an id the annotations hold names the file and the map.
    partial = tmp_path / "partial.csv"
    partial.write_text(CITY_MAP.read_text().replace("\n0,255\n", "\n"))
    with pytest.raises(ValueError, match=r"(?s)gt_labelids.*label id 0.*partial\.csv"):
        affmetrics.score(CITY / "pred", CITY / "gt_labelids", preset="cityscapes", label_map=partial,
                         label_map_strict=True)
    # The same from a dict names the dict.
    with pytest.raises(ValueError, match=r"label id 0.*<dict>"):
        affmetrics.score(CITY / "pred", CITY / "gt_labelids", preset="cityscapes",
                         label_map={k: v for k, v in city_map_dict().items() if k != 0}, label_map_strict=True)
    # A map file that does not exist, or is malformed, names it.
    with pytest.raises(FileNotFoundError, match="nope.csv"):
        affmetrics.score(CITY / "pred", CITY / "gt", preset="cityscapes", label_map=tmp_path / "nope.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("7,x\n")
    with pytest.raises(ValueError, match=r"bad\.csv.*line 1"):
        affmetrics.score(CITY / "pred", CITY / "gt", preset="cityscapes", label_map=bad)
