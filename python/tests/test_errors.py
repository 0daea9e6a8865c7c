"""Bad input is a ValueError that gives the CLI's facts (which key or batch
index, which ids, how many pixels); nothing is added by a failed update; a
Rust panic is a Python exception, never an abort."""

from __future__ import annotations

import re

import numpy as np
import pytest

import affmetrics

GT = np.array([[0, 1, 1], [0, 2, 2]], dtype=np.uint8)


def ev3(**kw):
    return affmetrics.Evaluator(num_classes=3, **kw)


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.complex64])
def test_float_arrays_refused(dtype):
    ev = ev3()
    with pytest.raises(ValueError, match=r"key 'a'.*prediction has dtype .*not an integer dtype.*argmax"):
        ev.update(GT.astype(dtype), GT, key="a")
    assert ev.num_images == 0


def test_bool_and_object_arrays_refused():
    with pytest.raises(ValueError, match="annotation has dtype .*boolean"):
        ev3().update(GT, GT.astype(bool), key="a")
    with pytest.raises(ValueError, match="not an integer dtype"):
        ev3().update(GT.astype(object), GT, key="a")


def test_shape_mismatch_names_both_shapes():
    with pytest.raises(ValueError, match=r"key 'a': shape mismatch: the prediction has shape \(2, 2\) but the annotation \(2, 3\)"):
        ev3().update(GT[:, :2], GT, key="a")


@pytest.mark.parametrize("shape", [(6,), (1, 2, 3, 1), (2, 1, 2, 3)])
def test_1d_and_4d_refused(shape):
    a = np.zeros(shape, dtype=np.uint8)
    with pytest.raises(ValueError, match=r"expected a 2-D \(H, W\) array or a 3-D \(N, H, W\) batch"):
        ev3().update(a, a, key="a")


def test_labels_out_of_range_list_ids_and_pixels():
    pred = np.array([[0, 9, 9], [0, 200, 2]], dtype=np.uint8)
    with pytest.raises(ValueError) as e:
        ev3().update(pred, GT, key="img7")
    msg = str(e.value)
    assert "key 'img7'" in msg and "prediction" in msg
    assert "id 9 (2 px), id 200 (1 px)" in msg
    assert "3 classes (valid: 0..=2)" in msg


def test_annotation_reported_first_with_ignore_index():
    gt = np.array([[0, 255, 5]], dtype=np.int32)
    pred = np.array([[7, 0, 0]], dtype=np.int32)
    with pytest.raises(ValueError, match=r"annotation holds label ids out of range for 3 classes \(valid: 0..=2, ignore 255\): id 5 \(1 px\)$"):
        affmetrics.Evaluator(num_classes=3, ignore_index=255).update(pred, gt, key="k")


def test_negative_and_huge_labels():
    gt = np.array([[0, -1, -1], [1, 2, 2]], dtype=np.int64)
    with pytest.raises(ValueError, match=r"annotation holds .*: id -1 \(2 px\)"):
        ev3().update(GT, gt, key="neg")
    pred = np.array([[0, 70000, 1], [0, 2, 2]], dtype=np.int32)
    with pytest.raises(ValueError, match=r"prediction holds .*: id 70000 \(1 px\)"):
        ev3().update(pred, GT, key="big")


def test_batch_error_names_index_and_key_and_adds_nothing():
    preds = np.stack([GT, GT, GT])
    preds[2, 0, 0] = 5
    ev = ev3()
    with pytest.raises(ValueError, match=r"batch item 2 \(key 'c'\): the prediction holds .*id 5 \(1 px\)"):
        ev.update(preds, np.stack([GT] * 3), keys=["a", "b", "c"])
    assert ev.num_images == 0
    with pytest.raises(ValueError, match=r"batch item 2: "):
        ev.update(preds, np.stack([GT] * 3))
    assert ev.num_images == 0 and ev.per_image() == []


def test_keys_checked():
    ev = ev3()
    with pytest.raises(ValueError, match="2 keys for a batch of 3"):
        ev.update(np.stack([GT] * 3), np.stack([GT] * 3), keys=["a", "b"])
    ev.update(GT, GT, key="a")
    with pytest.raises(ValueError, match="key 'a' was already counted"):
        ev.update(GT, GT, key="a")
    with pytest.raises(ValueError, match="key 'b' was already counted"):
        ev.update(np.stack([GT] * 2), np.stack([GT] * 2), keys=["b", "b"])
    assert ev.num_images == 1


def test_settings_checked():
    with pytest.raises(ValueError, match="say which classes"):
        affmetrics.Evaluator()
    with pytest.raises(ValueError, match="one of num_classes, class_names, preset"):
        affmetrics.Evaluator(3, preset="umd")
    with pytest.raises(ValueError, match="unknown preset"):
        affmetrics.Evaluator(preset="coco")
    # Every preset, with its conventions (checked in test_conventions).
    assert len(affmetrics.Evaluator(preset="cityscapes").class_names) == 19
    assert len(affmetrics.Evaluator(preset="ade20k").class_names) == 150
    with pytest.raises(ValueError, match="beta must be a positive number"):
        affmetrics.Evaluator(3, beta=0.0)
    with pytest.raises(ValueError, match="unknown measure 'accuracy'"):
        affmetrics.Evaluator(3, metrics="accuracy")
    with pytest.raises(ValueError):
        affmetrics.Evaluator(3, background=3)  # not a class id
    with pytest.raises(ValueError):
        affmetrics.Evaluator(class_names=["bg", "bg"])


def test_score_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="pred_dir"):
        affmetrics.score(tmp_path / "nope", tmp_path, num_classes=2)
    (tmp_path / "p").mkdir()
    (tmp_path / "g").mkdir()
    np.save(tmp_path / "p" / "a.npy", np.zeros((2, 2), dtype=np.uint8))
    np.save(tmp_path / "g" / "a.npy", np.zeros((2, 2), dtype=np.uint8))
    np.save(tmp_path / "g" / "b.npy", np.zeros((2, 2), dtype=np.uint8))
    with pytest.raises(ValueError, match=re.escape("b.npy")):
        affmetrics.score(tmp_path / "p", tmp_path / "g", num_classes=2)
    res = affmetrics.score(tmp_path / "p", tmp_path / "g", num_classes=2, allow_missing=True)
    assert res["images"] == 1 and res["unpaired"] == {"predictions": 0, "annotations": 1}
    np.save(tmp_path / "g" / "a.npy", np.full((2, 2), 4, dtype=np.uint8))
    with pytest.raises(ValueError, match=r"a\.npy: label ids out of range for 2 classes .*id 4 \(4 px\)"):
        affmetrics.score(tmp_path / "p", tmp_path / "g", num_classes=2, allow_missing=True)


def test_rust_panic_is_a_python_exception():
    with pytest.raises(RuntimeError, match="internal error.*deliberate test panic"):
        affmetrics._affmetrics._panic_for_tests()
    # The interpreter is still fine afterwards.
    ev = ev3()
    ev.update(GT, GT)
    assert ev.num_images == 1
