"""Every error the Evaluator and score() raise speaks Python: it names
Python arguments (`allow_missing=True`, `ignore_index=255`), never
command-line options (`--allow-missing`), and never shows Rust's debug
forms (`Some(0)`, `[2, 3]` shapes, `"…"` strings); a pair of a batch is
"batch item N". Each test provokes one error path and asserts its text."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import affmetrics
from conftest import UMD_MINI


def python_words(msg: str) -> str:
    """The message, checked to hold no CLI option and no Rust debug form."""
    assert not re.search(r"(^|[\s(`])--[a-z]", msg), msg
    assert "Some(" not in msg, msg
    assert not re.search(r"shape \[", msg), msg
    return msg


def raised(exc, f, *args, **kwargs) -> str:
    with pytest.raises(exc) as e:
        f(*args, **kwargs)
    return python_words(str(e.value))


def z(*shape, dtype=np.uint8):
    return np.zeros(shape, dtype)


# -- the Evaluator -----------------------------------------------------------


def test_merging_other_classes_shows_python_values():
    a = affmetrics.Evaluator(num_classes=3)
    b = affmetrics.Evaluator(class_names=["bg", "it's"], background=None, ignore_index=255)
    msg = raised(ValueError, a.merge, b)
    assert msg == (
        "cannot merge evaluators of different classes: ['class0', 'class1', 'class2'] "
        "(background=0, ignore_index=None) and ['bg', \"it's\"] (background=None, ignore_index=255)"
    )


def test_shapes_are_python_tuples():
    ev = affmetrics.Evaluator(num_classes=3)
    msg = raised(ValueError, ev.update, z(2, 2), z(2, 3), key="a")
    assert msg == "key 'a': shape mismatch: the prediction has shape (2, 2) but the annotation (2, 3)"
    msg = raised(ValueError, ev.update, z(0, 3), z(0, 3))
    assert msg == "pair 0: the annotation has shape (0, 3): an empty mask has no pixels to score"
    msg = raised(ValueError, ev.update, z(2, 3, 4, 4), z(2, 4, 4))
    assert msg.startswith("pair 0: the prediction has shape (2, 3, 4, 4) (4-D)")
    msg = raised(ValueError, ev.update, z(2, 4, 4, 4, dtype=np.float32), z(2, 4, 4), argmax=True)
    assert "(axis 1 of shape (2, 4, 4, 4))" in msg


def test_a_pair_of_a_batch_is_a_batch_item():
    ev = affmetrics.Evaluator(num_classes=3)
    bad = z(3, 2, 2)
    bad[1, 0, 0] = 7
    msg = raised(ValueError, ev.update, bad, z(3, 2, 2), keys=["a", "b", "c"])
    assert msg.startswith("batch item 1 (key 'b'): the prediction holds label ids out of range for 3 classes")
    msg = raised(ValueError, ev.update, bad, z(3, 2, 2))
    assert msg.startswith("batch item 1: the prediction holds")


def test_keys_are_quoted_as_python_quotes_them():
    ev = affmetrics.Evaluator(num_classes=3)
    for key, shown in [("a'b", "\"a'b\""), ("a\\b", "'a\\\\b'"), ("a\nb", "'a\\nb'")]:
        ev.update(z(2, 2), z(2, 2), key=key)
        msg = raised(ValueError, ev.update, z(2, 2), z(2, 2), key=key)
        assert msg == f"key {shown} was already counted: each pair is counted once (keys must be unique)"
        assert shown == repr(key)


def test_floats_name_argmax_and_settings_name_their_arguments():
    ev = affmetrics.Evaluator(num_classes=3, keep_per_image=False)
    msg = raised(ValueError, ev.update, z(2, 2, dtype=np.float32), z(2, 2))
    assert "pass argmax=True" in msg
    msg = raised(ValueError, ev.compute, bootstrap=100)
    assert msg == "the bootstrap needs the per-image values: keep_per_image=True"
    msg = raised(ValueError, affmetrics.Evaluator, num_classes=150, background=None, reduce_zero_label=True)
    assert "ignore_index=" in msg
    msg = raised(ValueError, affmetrics.Evaluator, num_classes=3, label_map={1: 2}, label_map_on="left")
    assert msg == "label_map_on must be 'gt', 'pred' or 'both', not 'left'"
    msg = raised(ValueError, affmetrics.Evaluator, preset="coco")
    assert msg.startswith("unknown preset 'coco':")
    msg = raised(ValueError, ev.compute, average="image")
    assert msg == "average must be 'dataset', 'images' or 'both', not 'image'"
    msg = raised(ValueError, ev.confusion_matrix, normalize="all")
    assert msg == "normalize must be None, 'gt' or 'pred', not 'all'"


def test_group_by_errors_name_group_by():
    ev = affmetrics.Evaluator(num_classes=3)
    for key in ("a/1", "a/2", "b/1"):
        ev.update(z(2, 2), z(2, 2), key=key)
    msg = raised(ValueError, ev.compute, bootstrap=100, group_by="dir:x")
    assert msg.startswith("group_by='dir:x': "), msg
    one = affmetrics.Evaluator(num_classes=3)
    for key in ("a/1", "a/2"):
        one.update(z(2, 2), z(2, 2), key=key)
    msg = raised(ValueError, one.compute, bootstrap=100, group_by="dir:1")
    assert msg.startswith("group_by='dir:1': 2 image(s) in 1 group(s)"), msg


def test_a_state_of_another_format_is_named_as_python_shows_it():
    ev = affmetrics.Evaluator(num_classes=3)
    state = ev.__getstate__()
    doc = json.loads(state["state"])
    doc["format"] = "other"
    msg = raised(ValueError, ev.__setstate__, {"state": json.dumps(doc).encode(), "max_pixels": 10})
    assert msg == "not an affmetrics evaluator state: format 'other' version 1"


def test_the_pixel_limit_names_max_pixels():
    ev = affmetrics.Evaluator(num_classes=3, max_pixels=10)
    msg = raised(ValueError, ev.update, z(4, 4), z(4, 4))
    assert msg == "prediction: 4x4 = 16 pixels is above the limit of 10 (raise it with max_pixels=)"


# -- score() -----------------------------------------------------------------


def folders(tmp_path, preds, gts, gt_value=0):
    p, g = tmp_path / "run--seed-3" / "pred", tmp_path / "gt"
    p.mkdir(parents=True)
    g.mkdir()
    for name in preds:
        np.save(p / f"{name}.npy", z(2, 2))
    for name in gts:
        np.save(g / f"{name}.npy", np.full((2, 2), gt_value, np.uint8))
    return p, g


def test_score_unpaired_files_name_allow_missing_and_the_suffixes(tmp_path):
    p, g = folders(tmp_path, ["a", "b"], ["a"])
    msg = raised(ValueError, affmetrics.score, p, g, num_classes=3)
    assert msg.startswith(
        "unpaired files (use allow_missing=True to score only the pairs; if names differ by a suffix "
        "such as `_label`, use gt_suffix= / pred_suffix=):"
    ), msg
    # A `--` inside a path stays as it is.
    assert "run--seed-3" in msg
    doc = affmetrics.score(p, g, num_classes=3, allow_missing=True)
    assert doc["images"] == 1


def test_score_a_suffix_matching_nothing_names_it_as_python(tmp_path):
    p, g = folders(tmp_path, ["a"], ["a"])
    msg = raised(ValueError, affmetrics.score, p, g, num_classes=3, pred_suffix="_nope")
    assert msg.startswith("pred_suffix='_nope' matches no file name in "), msg
    assert msg.endswith("(no stem ends with it): check the option (or pass allow_missing=True to score anyway)")


def test_score_an_id_past_the_classes_suggests_ignore_index(tmp_path):
    p, g = folders(tmp_path, ["a"], ["a"], gt_value=255)
    msg = raised(ValueError, affmetrics.score, p, g, num_classes=3)
    assert msg.endswith("; if 255 marks pixels to ignore (void, boundary), pass ignore_index=255"), msg


def test_score_the_pixel_limit_names_max_pixels():
    msg = raised(ValueError, affmetrics.score, UMD_MINI / "pred", UMD_MINI / "gt", preset="umd", max_pixels=100)
    assert "(a corrupt header, or a real image that big: raise the limit with max_pixels=N)" in msg


def test_score_group_by_errors_name_group_by():
    msg = raised(ValueError, affmetrics.score, UMD_MINI / "pred", UMD_MINI / "gt", preset="umd",
                 bootstrap=100, group_by="dir:x")
    assert msg.startswith("group_by='dir:x': "), msg
