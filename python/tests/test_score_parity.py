"""score() takes the `affmetrics score` options: for each, the document
score() returns equals the CLI's --json, and every file it writes equals
the CLI's byte for byte; its output files get the CLI's guarantees
(checked against the inputs before any work, none written on error)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

import affmetrics
from conftest import UMD_MINI

PRED, GT = UMD_MINI / "pred", UMD_MINI / "gt"

# Output files: (score() keyword, CLI flag, file name).
FILES = {
    "per_image": ("--per-image", "per_image.csv"),
    "per_image_legacy": ("--per-image-legacy", "legacy.csv"),
    "save_state": ("--save-state", "state.json"),
    "bins_csv": ("--bins-csv", "bins.csv"),
    "confusion": ("--confusion", "matrix.csv"),
}


def cli_score(cli, tmp: Path, pred, gt, args, files=()):
    """The CLI's JSON document and the bytes of each output file asked for."""
    tmp.mkdir(parents=True, exist_ok=True)
    js = tmp / "summary.json"
    cmd = [cli, "score", str(pred), str(gt), "-q", "--json", str(js), *args]
    for k in files:
        flag, name = FILES[k]
        cmd += [flag, str(tmp / name)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return json.loads(js.read_text()), {k: (tmp / FILES[k][1]).read_bytes() for k in files}


def py_score(tmp: Path, pred, gt, kwargs, files=()):
    tmp.mkdir(parents=True, exist_ok=True)
    paths = {k: tmp / FILES[k][1] for k in files}
    doc = affmetrics.score(pred, gt, **kwargs, **paths)
    return doc, {k: p.read_bytes() for k, p in paths.items()}


CASES = [
    # (score() keywords, CLI arguments, files both write)
    (dict(preset="umd"), ["--preset", "umd"], ["per_image", "per_image_legacy"]),
    (dict(preset="umd", shard="2/3"), ["--preset", "umd", "--shard", "2/3"], ["per_image", "save_state"]),
    (dict(preset="umd", worst=3), ["--preset", "umd", "--worst", "3"], []),
    (dict(preset="umd", metrics="jaccard", worst=2), ["--preset", "umd", "--metrics", "jaccard", "--worst", "2"], []),
    (dict(preset="umd", bootstrap=200, seed=4, ci=0.9, group_by="dir:1"),
     ["--preset", "umd", "--bootstrap", "200", "--seed", "4", "--ci", "0.9", "--group-by", "dir:1"], []),
    (dict(preset="umd", average="both"), ["--preset", "umd", "--average", "both"], []),
    (dict(preset="umd", average="images", metrics="jaccard"), ["--preset", "umd", "--average", "images", "--metrics", "jaccard"], []),
    (dict(preset="umd", undefined_as="zero"), ["--preset", "umd", "--undefined-as", "zero"], []),
    (dict(preset="umd", occupancy_bins=[0, 2, 5, 100], object_classes=[1, 2]),
     ["--preset", "umd", "--occupancy-bins", "0,2,5,100", "--object-classes", "1,2"], ["bins_csv"]),
    (dict(preset="umd", occupancy_bins="0,1,10,100"), ["--preset", "umd", "--occupancy-bins", "0,1,10,100"], ["bins_csv"]),
    (dict(preset="umd", confusion_normalize="gt"), ["--preset", "umd", "--confusion-normalize", "gt"], ["confusion"]),
    (dict(num_classes=8, ignore_index=255), ["--classes", "8", "--ignore-index", "255"], ["confusion"]),
    (dict(preset="umd", mean_classes=[1, "cut"]), ["--preset", "umd", "--mean-classes", "1,cut"], []),
    (dict(preset="umd", metrics="all,boundary", boundary_px=2, spacing=[0.5, 0.25], bf_tolerance=3),
     ["--preset", "umd", "--metrics", "all,boundary", "--boundary-px", "2", "--spacing", "0.5,0.25", "--bf-tolerance", "3"],
     ["per_image"]),
    (dict(preset="umd", metrics=["jaccard", "boundary"], boundary_ratio=0.01),
     ["--preset", "umd", "--metrics", "jaccard,boundary", "--boundary-ratio", "0.01"], []),
    (dict(preset="umd", metrics="none"), ["--preset", "umd", "--metrics", "none"], []),
    (dict(preset="umd", max_pixels=1 << 20, jobs=1), ["--preset", "umd", "--max-pixels", str(1 << 20), "--jobs", "1"], []),
]


@pytest.mark.parametrize("kwargs, args, files", CASES, ids=[" ".join(c[1][2:]) or "plain" for c in CASES])
def test_score_option_equals_cli(cli, tmp_path, kwargs, args, files):
    want_doc, want_files = cli_score(cli, tmp_path / "cli", PRED, GT, args, files)
    got_doc, got_files = py_score(tmp_path / "py", PRED, GT, kwargs, files)
    assert got_doc == want_doc
    for k in files:
        assert got_files[k] == want_files[k], k


def test_confusion_json_and_state_equal_cli(cli, tmp_path):
    out_c, out_p = tmp_path / "c", tmp_path / "p"
    out_c.mkdir(), out_p.mkdir()
    subprocess.run([cli, "score", str(PRED), str(GT), "-q", "--preset", "umd", "--confusion",
                    str(out_c / "m.json"), "--confusion-normalize", "pred", "--save-state",
                    str(out_c / "s.json")], check=True, stdout=subprocess.DEVNULL)
    affmetrics.score(PRED, GT, preset="umd", confusion=out_p / "m.json", confusion_normalize="pred",
                     save_state=out_p / "s.json")
    assert (out_p / "m.json").read_bytes() == (out_c / "m.json").read_bytes()
    assert (out_p / "s.json").read_bytes() == (out_c / "s.json").read_bytes()


def suffixed_copy(root: Path, extra_gt: bool = False, hidden: bool = False) -> Path:
    """umd-mini with `_pred` / `_label` suffixes (and an unpaired annotation,
    or a hidden folder of predictions without annotations)."""
    for side, src, suffix in (("pred", PRED, "_pred"), ("gt", GT, "_label")):
        for p in (q for q in src.rglob("*") if q.is_file()):
            dest = root / side / p.relative_to(src).parent / (p.stem + suffix + p.suffix)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(p, dest)
    if extra_gt:
        first = next(GT.rglob("*.png"))
        shutil.copy(first, root / "gt" / "extra_label.png")
    if hidden:
        for side in ("pred", "gt"):
            d = root / side / ".cache"
            d.mkdir()
            first = next((PRED if side == "pred" else GT).rglob("*.png"))
            shutil.copy(first, d / f"x{'_pred' if side == 'pred' else '_label'}.png")
    return root


def test_suffixes_allow_missing_and_hidden_equal_cli(cli, tmp_path):
    root = suffixed_copy(tmp_path / "set", extra_gt=True, hidden=True)
    common = dict(preset="umd", pred_suffix="_pred", gt_suffix="_label")
    flags = ["--preset", "umd", "--pred-suffix", "_pred", "--gt-suffix", "_label"]
    # Unpaired without allow_missing: refused, by both.
    with pytest.raises(ValueError, match="extra"):
        affmetrics.score(root / "pred", root / "gt", **common)
    for kwargs, args in ((dict(allow_missing=True), ["--allow-missing"]),
                         (dict(allow_missing=True, hidden=True), ["--allow-missing", "--hidden"])):
        want, _ = cli_score(cli, tmp_path / ("c" + "".join(args)), root / "pred", root / "gt", flags + args)
        got = affmetrics.score(root / "pred", root / "gt", **common, **kwargs)
        assert got == want
        assert got["unpaired"]["annotations"] == 1
    assert got["images"] == 21  # the hidden pair counts with hidden=True


def test_class_names_file_equals_cli(cli, tmp_path):
    names = tmp_path / "names.txt"
    names.write_text("\n".join(affmetrics.UMD) + "\n")
    want, _ = cli_score(cli, tmp_path / "c", PRED, GT, ["--class-names-file", str(names), "--mean-classes", "name:grasp,id:2"])
    got = affmetrics.score(PRED, GT, class_names_file=names, mean_classes=["name:grasp", 2])
    assert got == want
    assert got["mean_classes"] == [1, 2]
    with pytest.raises(ValueError, match="one of num_classes, class_names, class_names_file, preset"):
        affmetrics.score(PRED, GT, class_names_file=names, preset="umd")


# --- errors name Python keywords -------------------------------------------

@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(average="images", metrics="fwb"), ['average="images"|"both"', "metrics"]),
        (dict(confusion="m.csv", metrics="fwb"), ["confusion needs the confusion counts", "metrics"]),
        (dict(undefined_as="zero", bootstrap=200), ['undefined_as="zero"', "drop bootstrap or undefined_as"]),
        (dict(undefined_as="zero", average="both"), ['undefined_as="zero"', 'average="images"|"both"']),
        (dict(group_by="dir:1"), ['group_by="dir:1"', "bootstrap=N"]),
        (dict(worst=0), ["worst=0", "between 1 and"]),
        (dict(worst=3, metrics="none"), ["worst ranks images", "metrics"]),
        (dict(object_classes=[9], occupancy_bins="0,100"), ["object_classes: 9 is not a class id"]),
        (dict(bins_csv="b.csv"), ["bins_csv", "occupancy_bins"]),
        (dict(boundary_px=2), ["boundary_px", "add boundary to metrics"]),
        (dict(metrics="all,boundary", boundary_px=2, boundary_ratio=0.1), ["boundary_ratio and boundary_px"]),
        (dict(metrics="all,boundary", boundary_px=0), ["boundary_px must be at least 1"]),
        (dict(metrics="all,boundary", spacing=[1.0]), ["spacing takes two positive numbers"]),
        (dict(metrics="all,boundary", bf_tolerance=1.5), ["bf_tolerance must be"]),
        (dict(shard="3/2"), ["shard: a shard is K/N"]),
        (dict(occupancy_bins="5,1"), ["occupancy_bins"]),
        (dict(mean_classes=["nope"]), ['mean_classes: "nope" is neither a class id']),
        (dict(max_pixels=0), ["max_pixels must be at least 1"]),
        (dict(confusion="m.txt"), ['confusion="', 'm.txt": name a .csv or .json file']),
        (dict(confusion_normalize="gt"), ["confusion_normalize", "confusion="]),
        (dict(average="mean"), ["average must be one of"]),
        (dict(per_image="-"), ["per_image='-'"]),
    ],
)
def test_option_errors_name_keywords(tmp_path, kwargs, words):
    kwargs = {k: (tmp_path / v if k in FILES and v != "-" else v) for k, v in kwargs.items()}
    with pytest.raises(ValueError) as e:
        affmetrics.score(PRED, GT, **{"preset": "umd", **kwargs})
    msg = str(e.value)
    for w in words:
        assert w in msg, msg
    assert "--" not in msg, msg
    assert not list(tmp_path.iterdir())  # nothing written


# --- output files: the CLI's guarantees -------------------------------------

def test_output_onto_an_input_is_refused_before_any_work(tmp_path):
    root = tmp_path / "set"
    shutil.copytree(UMD_MINI, root, ignore=shutil.ignore_patterns("expected", "README.md"))
    victim = next((root / "gt").rglob("*.png"))
    before = victim.read_bytes()
    with pytest.raises(ValueError, match="inside the input directory"):
        affmetrics.score(root / "pred", root / "gt", preset="umd", per_image=victim)
    # Through a symbolic link outside the inputs, too.
    link = tmp_path / "link.csv"
    os.symlink(victim, link)
    with pytest.raises(ValueError, match=r"link.csv \(it resolves to .*\) inside the input directory"):
        affmetrics.score(root / "pred", root / "gt", preset="umd", confusion=link)
    # Inside an input folder.
    with pytest.raises(ValueError, match="inside the input directory"):
        affmetrics.score(root / "pred", root / "gt", preset="umd", save_state=root / "gt" / "s.json")
    # Onto a label map or class-name file it reads.
    names = tmp_path / "names.csv"
    names.write_text("\n".join(affmetrics.UMD) + "\n")
    with pytest.raises(ValueError, match="refusing to overwrite the input"):
        affmetrics.score(root / "pred", root / "gt", class_names_file=names, per_image_legacy=names)
    assert victim.read_bytes() == before
    assert names.read_text().startswith("background")
    # Two outputs onto one file.
    with pytest.raises(ValueError, match="same file"):
        affmetrics.score(root / "pred", root / "gt", preset="umd", per_image=tmp_path / "a.csv",
                         per_image_legacy=tmp_path / "a.csv")
    assert not (tmp_path / "a.csv").exists()


def test_a_failed_run_writes_no_file(tmp_path):
    root = tmp_path / "set"
    shutil.copytree(UMD_MINI, root, ignore=shutil.ignore_patterns("expected", "README.md"))
    # The last pair by key is corrupt: every earlier pair was streamed into
    # the per-image files before the run failed.
    last = sorted((root / "pred").rglob("*.png"))[-1]
    last.write_bytes(b"\x89PNG\r\n\x1a\n broken")
    out = tmp_path / "out"
    out.mkdir()
    (out / "per_image.csv").write_text("kept\n")
    with pytest.raises(ValueError, match=last.name):
        affmetrics.score(root / "pred", root / "gt", preset="umd", per_image=out / "per_image.csv",
                         per_image_legacy=out / "legacy.csv", confusion=out / "m.csv",
                         save_state=out / "s.json")
    assert sorted(p.name for p in out.iterdir()) == ["per_image.csv"]
    assert (out / "per_image.csv").read_text() == "kept\n"  # not replaced, not truncated


def test_per_image_true_returns_rows_and_a_path_writes_the_file(tmp_path):
    doc, rows = affmetrics.score(PRED, GT, preset="umd", per_image=True)
    assert len(rows) == 20 * 8 and rows[0]["image"] == "hammer_01/hammer_01_00000001"
    doc2 = affmetrics.score(PRED, GT, preset="umd", per_image=tmp_path / "p.csv")
    assert doc2 == doc
    assert (tmp_path / "p.csv").read_text().count("\n") == 20 * 8 + 1
    _, brows = affmetrics.score(PRED, GT, preset="umd", metrics="all,boundary", per_image=True)
    assert "biou" in brows[0] and "biou" not in rows[0]
    assert all(r["biou"] is None or 0.0 <= r["biou"] <= 1.0 for r in brows)


def test_level_is_another_name_of_ci():
    a = affmetrics.score(PRED, GT, preset="umd", bootstrap=100, level=0.8)
    b = affmetrics.score(PRED, GT, preset="umd", bootstrap=100, ci=0.8)
    assert a == b and a["bootstrap"]["level"] == 0.8
    with pytest.raises(ValueError, match="one setting"):
        affmetrics.score(PRED, GT, preset="umd", bootstrap=100, level=0.8, ci=0.9)


def test_odd_argument_types_are_refused_by_name_or_taken_as_meant():
    import numpy as np

    assert affmetrics.score(PRED, GT, preset="umd", mean_classes=np.int64(2))["mean_classes"] == [2]
    for kwargs, name in ((dict(per_image=0), "per_image"), (dict(shard=2), "shard"),
                         (dict(worst=True), "worst"), (dict(confusion=3), "confusion"),
                         (dict(mean_classes=[True]), "mean_classes"), (dict(average=None), "average")):
        with pytest.raises(TypeError, match=name):
            affmetrics.score(PRED, GT, preset="umd", **kwargs)
