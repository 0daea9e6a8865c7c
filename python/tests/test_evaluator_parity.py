"""The Evaluator's CLI options beyond the label conventions give what
`affmetrics score` gives on the same masks: `mean_classes=` and
`class_names_file=` (resolved by the library as `--mean-classes` and
`--class-names-file`)."""

from __future__ import annotations

import json
import pickle
import subprocess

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
