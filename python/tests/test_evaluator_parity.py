"""The Evaluator's CLI options beyond the label conventions give what
`affmetrics score` gives on the same masks: `mean_classes=` and
`class_names_file=` (resolved by the library as `--mean-classes` and
`--class-names-file`), `compute(average=)` (the JSON's `mean_over_images`
and frequency-weighted IoU) and `confusion_matrix(normalize=)` (what
`--confusion` writes)."""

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


@pytest.fixture(scope="module")
def cli_json(cli, tmp_path_factory):
    """`affmetrics score PRED GT ARGS --json` as a document."""

    def run(pred, gt, *args: str):
        out = tmp_path_factory.mktemp("parity") / "s.json"
        cmd = [cli, "score", str(pred), str(gt), "-q", "--json", str(out), *args]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        return json.loads(out.read_text())

    return run


def mask_pairs(pred, gt):
    """[(key, pred, gt)] as arrays, paired by relative path without
    extension (as `score` pairs files), sorted by key."""

    def files(root):
        return {p.relative_to(root).with_suffix("").as_posix(): p for p in root.rglob("*") if p.is_file()}

    preds, gts = files(pred), files(gt)
    assert sorted(preds) == sorted(gts)
    return [(k, affmetrics.read_mask(preds[k]), affmetrics.read_mask(gts[k])) for k in sorted(preds)]


def evaluated(pred, gt, **kwargs):
    ev = affmetrics.Evaluator(**kwargs)
    for key, p, g in mask_pairs(pred, gt):
        ev.update(p, g, key=key)
    return ev


# -- mean_classes= and class_names_file= ------------------------------------


def test_mean_classes_equal_the_cli_and_survive_a_pickle(cli_json):
    theirs = cli_json(CITY / "pred", CITY / "gt", "--preset", "cityscapes", "--mean-classes", "road,2,car")
    ev = evaluated(CITY / "pred", CITY / "gt", preset="cityscapes", mean_classes=["road", 2, "car"])
    ours = ev.compute()
    assert numbers(ours) == numbers(theirs)
    assert ours["mean_classes"] == theirs["mean_classes"] == [0, 2, 13]
    assert ours["config"]["classes"] == theirs["config"]["classes"]
    again = pickle.loads(pickle.dumps(ev))
    assert again.compute() == ours
    # Prefixed items say which is meant, as --mean-classes takes them.
    ev2 = evaluated(CITY / "pred", CITY / "gt", preset="cityscapes", mean_classes=["name:road", "id:2", " car "])
    assert ev2.compute() == ours


def test_mean_classes_refuse_an_ambiguous_bare_item_as_the_cli(cli, tmp_path):
    names = ["bg", "cup", "1"]
    with pytest.raises(ValueError) as e:
        affmetrics.Evaluator(class_names=names, mean_classes=["1"])
    msg = str(e.value)
    assert msg.startswith("mean_classes: ")
    assert '"1" is both class id 1 (named "cup") and the name of class 2: write id:1 or name:1' in msg
    assert "--" not in msg
    # The CLI refuses it in the same words, after its own flag.
    p = subprocess.run(
        [cli, "score", str(UMD_MINI / "pred"), str(UMD_MINI / "gt"), "--class-names", ",".join(names),
         "--mean-classes", "1"],
        capture_output=True, text=True,
    )
    assert p.returncode == 2
    assert msg.removeprefix("mean_classes: ") in p.stderr
    assert affmetrics.Evaluator(class_names=names, mean_classes=["id:1"]).compute()["mean_classes"] == [1]
    assert affmetrics.Evaluator(class_names=names, mean_classes=["name:1"]).compute()["mean_classes"] == [2]
    # An int is an id, never a name.
    assert affmetrics.Evaluator(class_names=names, mean_classes=[1]).compute()["mean_classes"] == [1]


@pytest.mark.parametrize(
    "items, words",
    [
        ([9], '"id:9" is neither a class id (0..=2) nor a class name'),
        (["plate"], '"plate" is neither a class id (0..=2) nor a class name'),
        ([1, "cup"], "mean class 1 is listed twice"),
        ([], "the mean needs at least one class"),
    ],
)
def test_mean_classes_errors_name_the_argument(items, words):
    with pytest.raises(ValueError) as e:
        affmetrics.Evaluator(class_names=["bg", "cup", "bowl"], mean_classes=items)
    assert str(e.value) == f"mean_classes: {words}"


def test_mean_classes_types():
    with pytest.raises(TypeError, match="list of class ids or names, not one string"):
        affmetrics.Evaluator(num_classes=3, mean_classes="1,2")
    with pytest.raises(TypeError, match="must be an integer"):
        affmetrics.Evaluator(num_classes=3, mean_classes=[True])
    with pytest.raises(ValueError, match=r"outside 0..=65535"):
        affmetrics.Evaluator(num_classes=3, mean_classes=[70000])


@pytest.mark.parametrize("form", ["txt", "json"])
def test_class_names_file_equals_the_cli(cli_json, tmp_path, form):
    names = ["background", "grasp", "cut", "scoop", "contain", "pound", "support", "wrap-grasp"]
    path = tmp_path / f"names.{form}"
    path.write_text(json.dumps(names) if form == "json" else "\ufeff" + "\r\n".join(names) + "\n\n")
    theirs = cli_json(UMD_MINI / "pred", UMD_MINI / "gt", "--class-names-file", str(path))
    ev = evaluated(UMD_MINI / "pred", UMD_MINI / "gt", class_names_file=path)
    assert ev.class_names == names
    ours = ev.compute()
    assert numbers(ours) == numbers(theirs)
    assert ours["config"]["classes"] == theirs["config"]["classes"]
    # With mean_classes by name.
    theirs = cli_json(UMD_MINI / "pred", UMD_MINI / "gt", "--class-names-file", str(path), "--mean-classes",
                      "grasp,cut")
    ours = evaluated(UMD_MINI / "pred", UMD_MINI / "gt", class_names_file=str(path),
                     mean_classes=["grasp", "cut"]).compute()
    assert numbers(ours) == numbers(theirs)


def test_class_names_file_errors_name_the_file(tmp_path):
    missing = tmp_path / "nope.txt"
    with pytest.raises(FileNotFoundError, match="nope.txt"):
        affmetrics.Evaluator(class_names_file=missing)
    blank = tmp_path / "blank.txt"
    blank.write_text("bg\n\ncup\n")
    with pytest.raises(ValueError, match=r"blank.txt.*line 2 is blank"):
        affmetrics.Evaluator(class_names_file=blank)
    bad_json = tmp_path / "n.json"
    bad_json.write_text('{"a": 1}')
    with pytest.raises(ValueError, match=r"n.json.*JSON list of class names"):
        affmetrics.Evaluator(class_names_file=bad_json)
    with pytest.raises(ValueError, match="class_names or class_names_file, not both"):
        affmetrics.Evaluator(class_names=["a", "b"], class_names_file=blank)
    good = tmp_path / "good.txt"
    good.write_text("bg\ncup\n")
    with pytest.raises(ValueError, match=r"one of num_classes, class_names, class_names_file, preset \(not several\)"):
        affmetrics.Evaluator(num_classes=2, class_names_file=good)
    with pytest.raises(ValueError, match=r"one of num_classes, class_names, class_names_file, preset"):
        affmetrics.Evaluator(preset="umd", class_names_file=blank)
    with pytest.raises(TypeError, match="class_names_file takes a path"):
        affmetrics.Evaluator(class_names_file=3)
    # A directory is no class name file.
    with pytest.raises(ValueError, match=rf"{tmp_path.name}: is a directory"):
        affmetrics.Evaluator(class_names_file=tmp_path)


# -- compute(average=...) ---------------------------------------------------

SUMMARY_NUMBERS = ("images", "pixel_accuracy", "frequency_weighted_jaccard", "micro_jaccard", "metrics",
                   "classes", "mean")


def summary_numbers(doc):
    return {k: doc.get(k) for k in SUMMARY_NUMBERS}


@pytest.mark.parametrize(
    "pred, gt, kwargs, args",
    [
        (UMD_MINI / "pred", UMD_MINI / "gt", {"preset": "umd"}, ["--preset", "umd"]),
        (CITY / "pred", CITY / "gt", {"preset": "cityscapes"}, ["--preset", "cityscapes"]),
        (ADE / "pred", ADE / "gt", {"preset": "ade20k"}, ["--preset", "ade20k"]),
    ],
    ids=["umd", "cityscapes", "ade20k"],
)
@pytest.mark.parametrize("average", ["dataset", "images", "both"])
def test_average_equals_the_cli_json(cli_json, pred, gt, kwargs, args, average):
    theirs = cli_json(pred, gt, *args, "--average", average)
    ev = evaluated(pred, gt, **kwargs)
    ours = ev.compute(average=average)
    assert summary_numbers(ours) == summary_numbers(theirs)
    over = average != "dataset"
    assert ("mean_over_images" in ours["mean"]) is over
    assert all(("mean_over_images" in c) is over for c in ours["classes"])
    assert theirs["frequency_weighted_jaccard"] is not None
    if average == "dataset":
        assert ours == ev.compute()
    # Merged halves and a pickle give the same means over images.
    pairs = mask_pairs(pred, gt)
    a, b = affmetrics.Evaluator(**kwargs), affmetrics.Evaluator(**kwargs)
    for i, (key, p, g) in enumerate(pairs):
        (a if i % 2 else b).update(p, g, key=key)
    merged = pickle.loads(pickle.dumps(a.merge(b)))
    assert summary_numbers(merged.compute(average=average)) == summary_numbers(ours)


def test_average_with_the_bootstrap_equals_the_cli(cli_json):
    theirs = cli_json(UMD_MINI / "pred", UMD_MINI / "gt", "--preset", "umd", "--average", "both",
                      "--bootstrap", "200", "--seed", "3")
    ours = evaluated(UMD_MINI / "pred", UMD_MINI / "gt", preset="umd").compute(
        average="both", bootstrap=200, seed=3)
    assert summary_numbers(ours) == summary_numbers(theirs)
    assert ours["bootstrap"] == theirs["bootstrap"]


def test_average_refusals():
    ev = affmetrics.Evaluator(num_classes=3)
    with pytest.raises(ValueError, match=r"average must be 'dataset', 'images' or 'both', not 'image'"):
        ev.compute(average="image")
    with pytest.raises(TypeError, match="average must be"):
        ev.compute(average=None)
    fwb_only = affmetrics.Evaluator(num_classes=3, metrics="fwb")
    with pytest.raises(ValueError, match=r"the means over images needs the confusion counts: include 'jaccard' in metrics="):
        fwb_only.compute(average="images")
    assert "mean_over_images" not in fwb_only.compute()["mean"]


def restored(name):
    """An Evaluator from a state an earlier version pickled (fixtures/session)."""
    data = (FIXTURES / "session" / name).read_bytes()
    ev = affmetrics.Evaluator.__new__(affmetrics.Evaluator)
    ev.__setstate__({"state": data, "max_pixels": affmetrics.MAX_PIXELS})
    return ev


def test_a_state_of_an_earlier_version_answers_what_it_counted_and_says_what_it_did_not():
    ev = restored("mixed.state")
    expected = json.loads((FIXTURES / "session" / "mixed.json").read_text())
    assert summary_numbers(ev.compute()) == summary_numbers(expected)
    for call in (lambda: ev.compute(average="both"), lambda: ev.confusion_matrix()):
        with pytest.raises(ValueError, match="was not counted: this evaluator was restored from"):
            call()
    # Merged with a new evaluator, it still cannot tell them.
    fresh = affmetrics.Evaluator(num_classes=4, ignore_index=255)
    fresh.update(np.zeros((2, 2), np.uint16), np.zeros((2, 2), np.uint16), key="new")
    with pytest.raises(ValueError, match="was not counted"):
        fresh.merge(ev).confusion_matrix()


# -- confusion_matrix(normalize=...) ----------------------------------------


def cli_confusion(cli, tmp_path, pred, gt, args, normalize):
    out = tmp_path / f"m-{normalize}.json"
    cmd = [cli, "score", str(pred), str(gt), "-q", *args, "--confusion", str(out),
           "--confusion-normalize", normalize]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return json.loads(out.read_text())


@pytest.mark.parametrize(
    "pred, gt, kwargs, args",
    [
        (UMD_MINI / "pred", UMD_MINI / "gt", {"preset": "umd"}, ["--preset", "umd"]),
        (UMD_MINI / "pred", UMD_MINI / "gt", {"preset": "umd", "ignore_index": 255},
         ["--preset", "umd", "--ignore-index", "255"]),
        (CITY / "pred", CITY / "gt", {"preset": "cityscapes"}, ["--preset", "cityscapes"]),
        (CITY / "pred", CITY / "gt_labelids", {"preset": "cityscapes", "label_map": CITY / "labelid_to_trainid.csv"},
         ["--preset", "cityscapes", "--label-map", str(CITY / "labelid_to_trainid.csv")]),
        (ADE / "pred", ADE / "gt", {"preset": "ade20k"}, ["--preset", "ade20k"]),
    ],
    ids=["umd", "umd-ignore", "cityscapes", "city-label-ids", "ade20k"],
)
def test_confusion_matrix_equals_the_cli(cli, tmp_path, pred, gt, kwargs, args):
    ev = evaluated(pred, gt, **kwargs)
    classes = len(ev.class_names)
    ignore = ev.compute()["config"]["ignore_index"]
    for normalize in ("none", "gt", "pred"):
        theirs = cli_confusion(cli, tmp_path, pred, gt, args, normalize)
        ours = ev.confusion_matrix(normalize=None if normalize == "none" else normalize)
        width = classes + (ignore is not None)
        assert ours.shape == (classes, width) == (len(theirs["rows"]), len(theirs["columns"]))
        assert (theirs["columns"][-1] == f"ignore:{ignore}") is (ignore is not None)
        if normalize == "none":
            assert ours.dtype == np.int64
            assert ours.tolist() == theirs["matrix"]
        else:
            assert ours.dtype == np.float64
            expected = np.array([[np.nan if v is None else v for v in row] for row in theirs["matrix"]])
            # Bit for bit, NaN where the CLI leaves the cell empty.
            assert np.array_equal(ours, expected, equal_nan=True)
    # The counts agree with the per-class counts of compute().
    m = ev.confusion_matrix()
    doc = ev.compute()
    for c, row in enumerate(doc["classes"]):
        assert row["tp"] == m[c, c]
        assert row["fn"] == m[c].sum() - m[c, c]
        assert row["fp"] == m[:, c].sum() - m[c, c]


def test_confusion_matrix_by_hand_with_an_ignore_column():
    ev = affmetrics.Evaluator(num_classes=3, ignore_index=255)
    gt = np.array([[0, 1, 1], [2, 2, 255]], np.uint16)
    pred = np.array([[0, 1, 255], [2, 0, 1]], np.uint16)
    ev.update(pred, gt)
    ev.update(pred, gt)
    m = ev.confusion_matrix()
    assert m.tolist() == [[2, 0, 0, 0], [0, 2, 0, 2], [2, 0, 2, 0]]
    g = ev.confusion_matrix(normalize="gt")
    assert g.tolist() == [[1.0, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.5], [0.5, 0.0, 0.5, 0.0]]
    p = ev.confusion_matrix(normalize="pred")
    # The ignore column holds 2 pixels (class 1); nothing predicted class 2 besides its own.
    assert p[:, 0].tolist() == [0.5, 0.0, 0.5] and p[:, 3].tolist() == [0.0, 1.0, 0.0]
    # A fresh evaluator: every row and column empty, NaN shares, zero counts.
    empty = affmetrics.Evaluator(num_classes=2)
    assert empty.confusion_matrix().tolist() == [[0, 0], [0, 0]]
    assert np.isnan(empty.confusion_matrix(normalize="gt")).all()
    # Reset forgets it; a pickle keeps it.
    again = pickle.loads(pickle.dumps(ev))
    assert again.confusion_matrix().tolist() == m.tolist()
    ev.reset()
    assert ev.confusion_matrix().sum() == 0


def test_confusion_matrix_refusals():
    ev = affmetrics.Evaluator(num_classes=2)
    with pytest.raises(ValueError, match=r"normalize must be None, 'gt' or 'pred', not 'all'"):
        ev.confusion_matrix(normalize="all")
    with pytest.raises(TypeError, match="normalize must be"):
        ev.confusion_matrix(normalize=True)
    with pytest.raises(ValueError, match=r"the confusion matrix needs the confusion counts: include 'jaccard' in metrics="):
        affmetrics.Evaluator(num_classes=2, metrics="fwb").confusion_matrix()


def test_a_matrix_cell_past_int64_is_refused_not_wrapped():
    m = np.zeros((1, 1), np.uint8)
    ev = affmetrics.Evaluator(num_classes=2, metrics="jaccard", keep_per_image=False)
    ev.update(m, m, key="big")
    state = ev.__getstate__()
    doc = json.loads(state["state"])
    big = 2**64 - 3
    doc["state"]["accumulator"]["confusion"]["counts"] = [
        {"tp": big, "fp": 0, "fn": 0, "tn": 0}, {"tp": 0, "fp": 0, "fn": 0, "tn": big}]
    doc["state"]["accumulator"]["matrix"]["cells"] = [big, 0, 0, 0, 0, 0]
    state["state"] = json.dumps(doc).encode()
    ev.__setstate__(state)
    with pytest.raises(ValueError, match=f"a confusion matrix cell of {big} pixels does not fit int64"):
        ev.confusion_matrix()
    # The shares are still defined.
    assert ev.confusion_matrix(normalize="gt")[0].tolist() == [1.0, 0.0]


# -- metrics=[..., "boundary"] ----------------------------------------------

BOUNDARY = FIXTURES / "boundary"
# fixtures/boundary: thin parts, border pixels, empty masks, an empty
# class and ignore pixels (scripts/make_boundary_fixtures.py).
BOUNDARY_CLASSES = dict(num_classes=4, ignore_index=255)
BOUNDARY_SETTINGS = [
    ({}, []),
    (dict(boundary_px=3, spacing=[0.5, 0.25], bf_tolerance=2),
     ["--boundary-px", "3", "--spacing", "0.5,0.25", "--bf-tolerance", "2"]),
    (dict(boundary_ratio=0.05, bf_tolerance=0.02), ["--boundary-ratio", "0.05", "--bf-tolerance", "0.02"]),
]
BOUNDARY_CONFIG = ("boundary", "spacing", "bf_tolerance")


def boundary_evaluator(metrics=("all", "boundary"), pairs=None, **kwargs):
    names = metrics if isinstance(metrics, str) else list(metrics)
    ev = affmetrics.Evaluator(metrics=names, **BOUNDARY_CLASSES, **kwargs)
    for key, p, g in pairs if pairs is not None else mask_pairs(BOUNDARY / "pred", BOUNDARY / "gt"):
        ev.update(p, g, key=key)
    return ev


@pytest.mark.parametrize("kwargs, args", BOUNDARY_SETTINGS, ids=["default", "px-spacing", "ratio"])
@pytest.mark.parametrize("metrics, flag", [(("all", "boundary"), "all,boundary"), (("jaccard", "boundary"), "jaccard,boundary")])
def test_evaluator_with_boundary_equals_the_cli_json_and_per_image_csv(run_cli, kwargs, args, metrics, flag):
    theirs, csv_text = run_cli(BOUNDARY / "pred", BOUNDARY / "gt", "--classes", "4", "--ignore-index", "255",
                               "--metrics", flag, *args)
    ev = boundary_evaluator(metrics, **kwargs)
    ours = ev.compute()
    assert numbers(ours) == numbers(theirs)
    assert ours["classes"][1]["boundary_iou"] is not None and "hd95" in ours["mean"]
    for k in BOUNDARY_CONFIG:
        assert ours["config"][k] == theirs["config"][k], k
    # Byte for byte what --per-image writes, the boundary columns included.
    assert ev.per_image_csv() == csv_text
    assert ev.per_image_csv().splitlines()[0].endswith(",biou,bf,hd95,assd")


def test_evaluator_with_boundary_averages_and_bootstrap_equal_the_cli(cli_json):
    args = ["--classes", "4", "--ignore-index", "255", "--metrics", "all,boundary"]
    ev = boundary_evaluator()
    both = cli_json(BOUNDARY / "pred", BOUNDARY / "gt", *args, "--average", "both")
    assert summary_numbers(ev.compute(average="both")) == summary_numbers(both)
    boot = cli_json(BOUNDARY / "pred", BOUNDARY / "gt", *args, "--bootstrap", "200", "--seed", "5")
    ours = ev.compute(bootstrap=200, seed=5)
    assert summary_numbers(ours) == summary_numbers(boot)
    assert ours["mean"]["boundary_iou_ci"] == boot["mean"]["boundary_iou_ci"]
    assert ours["classes"][1]["hd95_ci"] == boot["classes"][1]["hd95_ci"]


def test_evaluator_with_boundary_pickles_and_merges_exactly():
    pairs = mask_pairs(BOUNDARY / "pred", BOUNDARY / "gt")
    one = boundary_evaluator(pairs=pairs, boundary_px=2)
    again = pickle.loads(pickle.dumps(one))
    assert again.__getstate__() == one.__getstate__()
    assert again.compute() == one.compute()
    assert again.per_image_csv() == one.per_image_csv()
    a = boundary_evaluator(pairs=pairs[:4], boundary_px=2)
    b = boundary_evaluator(pairs=pairs[4:], boundary_px=2)
    merged = affmetrics.Evaluator.merged([a, b])
    assert merged.__getstate__() == one.__getstate__()
    assert merged.compute() == one.compute()
    assert merged.per_image_csv() == one.per_image_csv()
    # A merge through pickles, as DDP's all_gather_object does.
    merged = pickle.loads(pickle.dumps(a)).merge(pickle.loads(pickle.dumps(b)))
    assert merged.compute() == one.compute()
    rows = merged.per_image(as_frame=True)
    assert list(rows.columns[-4:]) == ["biou", "bf", "hd95", "assd"]
    assert len(rows) == len(pairs) * 4


def test_merging_other_boundary_settings_is_refused_naming_the_setting():
    pairs = mask_pairs(BOUNDARY / "pred", BOUNDARY / "gt")
    a = boundary_evaluator(pairs=pairs[:2])
    cases = [
        (dict(bf_tolerance=3), "bf_tolerance=0.008 and bf_tolerance=3"),
        (dict(boundary_px=3), "boundary_ratio=0.02 and boundary_px=3"),
        (dict(spacing=[1, 2]), "spacing=None and spacing=[1.0, 2.0]"),
    ]
    before = a.__getstate__()
    for kwargs, words in cases:
        b = boundary_evaluator(pairs=pairs[2:4], **kwargs)
        with pytest.raises(ValueError) as e:
            a.merge(b)
        assert str(e.value) == f"cannot merge evaluators of different boundary settings: {words}"
    with pytest.raises(ValueError, match=r"cannot merge evaluators that compute different measures"):
        a.merge(boundary_evaluator(metrics=["all"], pairs=pairs[2:4]))
    assert a.__getstate__() == before


def test_the_confusion_matrix_with_boundary_is_the_one_without():
    pairs = mask_pairs(BOUNDARY / "pred", BOUNDARY / "gt")
    with_b = boundary_evaluator(pairs=pairs)
    without = boundary_evaluator(metrics=["all"], pairs=pairs)
    assert with_b.confusion_matrix().tolist() == without.confusion_matrix().tolist()
    # The numbers without boundary are those of an evaluator without it.
    plain, full = without.compute(), with_b.compute()
    for ours, theirs in zip(full["classes"], plain["classes"]):
        assert {k: ours[k] for k in theirs} == theirs
    assert "boundary" not in plain["config"] and "biou" not in without.per_image_csv()


# -- metrics=[..., "boundary-iou"]: Boundary IoU alone ------------------------

@pytest.mark.parametrize(
    "metrics, flag",
    [(["all", "boundary-iou"], "all,boundary-iou"), ("jaccard,biou", "jaccard,biou"), (["boundary-iou"], "boundary-iou")],
)
def test_boundary_iou_alone_equals_the_cli(run_cli, tmp_path, metrics, flag):
    args = ["--classes", "4", "--ignore-index", "255", "--metrics", flag, "--boundary-px", "2"]
    theirs, csv_text = run_cli(BOUNDARY / "pred", BOUNDARY / "gt", *args)
    ev = affmetrics.Evaluator(metrics=metrics, boundary_px=2, **BOUNDARY_CLASSES)
    for key, p, g in mask_pairs(BOUNDARY / "pred", BOUNDARY / "gt"):
        ev.update(p, g, key=key)
    ours = ev.compute()
    assert numbers(ours) == numbers(theirs)
    assert ours["config"]["boundary_iou_only"] is True
    assert ours["classes"][1]["boundary_iou"] is not None and ours["classes"][1]["hd95"] is None
    assert ev.per_image_csv() == csv_text
    doc = affmetrics.score(BOUNDARY / "pred", BOUNDARY / "gt", num_classes=4, ignore_index=255,
                           metrics=metrics, boundary_px=2, per_image=tmp_path / "pi.csv")
    assert numbers(doc) == numbers(theirs)
    assert (tmp_path / "pi.csv").read_text() == csv_text


def test_boundary_iou_alone_refuses_what_only_the_others_read_and_merges_only_with_its_own():
    for kwargs in (dict(spacing=[1, 1]), dict(bf_tolerance=2)):
        name = next(iter(kwargs))
        with pytest.raises(ValueError, match=rf"^{name} sets HD95, ASSD or the boundary F"):
            affmetrics.Evaluator(metrics=["all", "boundary-iou"], **BOUNDARY_CLASSES, **kwargs)
        with pytest.raises(ValueError, match=rf"^{name} sets HD95, ASSD or the boundary F"):
            affmetrics.score(BOUNDARY / "pred", BOUNDARY / "gt", num_classes=4, metrics="boundary-iou", **kwargs)
    pairs = mask_pairs(BOUNDARY / "pred", BOUNDARY / "gt")
    a = boundary_evaluator(pairs=pairs[:2])
    with pytest.raises(ValueError) as e:
        a.merge(boundary_evaluator(metrics=["all", "boundary-iou"], pairs=pairs[2:4]))
    assert str(e.value) == (
        "cannot merge evaluators of different boundary settings: metrics 'boundary' and metrics 'boundary-iou'"
    )


def test_metrics_names_are_the_cli_s_in_a_list_or_a_comma_string():
    pairs = mask_pairs(BOUNDARY / "pred", BOUNDARY / "gt")
    as_list = boundary_evaluator(metrics=["all", "boundary"], pairs=pairs).compute()
    for metrics in ("all,boundary", " ALL , boundary", ["iou", "fbeta", "boundary"]):
        assert boundary_evaluator(metrics=metrics, pairs=pairs).compute() == as_list
    with pytest.raises(ValueError, match=r"^metrics: unknown measure 'boundry': say 'jaccard', "):
        affmetrics.Evaluator(num_classes=3, metrics="all,boundry")
