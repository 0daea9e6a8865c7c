"""The label conventions (presets, label maps, reduce-zero-label) give the
same documents through `affmetrics.score()` as through `affmetrics score`,
on the semantic-segmentation fixtures (fixtures/semseg) and UMD; their
errors name Python arguments."""

from __future__ import annotations

import json
import subprocess

import pytest

import affmetrics
from conftest import FIXTURES, UMD_MINI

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
def test_score_equals_cli_for_each_convention(cli_json, tmp_path, pred, gt, kwargs, args):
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
