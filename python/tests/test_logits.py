"""`Evaluator.update(scores, gt, argmax=True)`: float scores of shape
(C, H, W) or (N, C, H, W) measured as their argmax over C, exactly as
`numpy.argmax(scores, axis=-3)` gives it (ties to the lowest index, NaN as
the maximum); floats are never taken for ids otherwise."""

from __future__ import annotations

import numpy as np
import pytest

import affmetrics


def by_labels(labels, gts, keys=None, **kwargs):
    """The evaluator fed numpy's argmax labels (the reference)."""
    ev = affmetrics.Evaluator(**kwargs)
    ev.update(labels.astype(np.uint16), gts, keys=keys)
    return ev


def same(a, b):
    assert a.compute() == b.compute()
    assert a.per_image_csv() == b.per_image_csv()


def scores(rng, shape, dtype, ties=False, nans=0.0):
    x = rng.integers(0, 3, size=shape).astype(dtype) if ties else rng.standard_normal(shape).astype(dtype)
    if nans:
        x[rng.random(shape) < nans] = np.nan
    return x


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("ties, nans", [(False, 0.0), (True, 0.0), (True, 0.05), (False, 0.3)],
                         ids=["distinct", "ties", "ties-nan", "many-nan"])
def test_a_batch_of_scores_equals_numpys_argmax(dtype, ties, nans):
    rng = np.random.default_rng(7)
    logits = scores(rng, (5, 4, 9, 11), dtype, ties, nans)
    gts = rng.integers(0, 4, size=(5, 9, 11)).astype(np.uint8)
    keys = [f"img{i}" for i in range(5)]
    ev = affmetrics.Evaluator(num_classes=4, background=None)
    ev.update(logits, gts, keys=keys, argmax=True)
    same(ev, by_labels(np.argmax(logits, axis=1), gts, keys, num_classes=4, background=None))


def test_nan_is_the_maximum_and_ties_go_to_the_lowest_index_as_numpy():
    nan = np.nan
    # One pixel per column; classes on axis 0.
    s = np.array([
        [1.0, 0.0, 5.0, nan, 2.0, -np.inf, nan],
        [1.0, 2.0, nan, 9.0, 2.0, -np.inf, nan],
        [0.5, 2.0, nan, nan, np.inf, -np.inf, nan],
    ], np.float32)[:, None, :]
    expected = np.argmax(s, axis=0)
    assert expected.tolist() == [[0, 1, 1, 0, 2, 0, 0]]
    gt = np.zeros((1, 7), np.uint16)
    ev = affmetrics.Evaluator(num_classes=3, background=None)
    ev.update(s, gt, key="a", argmax=True)
    ref = affmetrics.Evaluator(num_classes=3, background=None)
    ref.update(expected.astype(np.uint16), gt, key="a")
    same(ev, ref)
    # The predicted ids are those numpy gives: the confusion row of class 0.
    assert ev.confusion_matrix()[0].tolist() == [4, 2, 1]


def test_one_pair_of_scores_and_any_layout():
    rng = np.random.default_rng(3)
    nhwc = rng.standard_normal((2, 6, 8, 3))
    logits = nhwc.transpose(0, 3, 1, 2)  # (N, C, H, W), not contiguous
    assert not logits.flags.c_contiguous
    gts = rng.integers(0, 3, size=(2, 6, 8))
    ev = affmetrics.Evaluator(num_classes=3)
    ev.update(logits[0], gts[0], key="first", argmax=True)  # (C, H, W)
    ev.update(logits[1:], gts[1:], keys=["second"], argmax=True)
    ref = affmetrics.Evaluator(num_classes=3)
    ref.update(np.argmax(logits[0], axis=0).astype(np.uint16), gts[0], key="first")
    ref.update(np.argmax(logits[1:], axis=1).astype(np.uint16), gts[1:], keys=["second"])
    same(ev, ref)


def test_big_endian_scores_are_read_as_their_values():
    rng = np.random.default_rng(11)
    logits = rng.standard_normal((2, 3, 4, 5)).astype(">f8")
    gts = rng.integers(0, 3, size=(2, 4, 5))
    ev = affmetrics.Evaluator(num_classes=3)
    ev.update(logits, gts, argmax=True)
    same(ev, by_labels(np.argmax(logits, axis=1), gts, num_classes=3))


def test_a_label_map_on_the_prediction_takes_any_number_of_channels():
    rng = np.random.default_rng(5)
    logits = rng.standard_normal((2, 6, 4, 4)).astype(np.float32)
    gts = rng.integers(0, 3, size=(2, 4, 4))
    kwargs = dict(num_classes=3, label_map={3: 0, 4: 1, 5: 2}, label_map_on="pred")
    ev = affmetrics.Evaluator(**kwargs)
    ev.update(logits, gts, argmax=True)
    same(ev, by_labels(np.argmax(logits, axis=1), gts, **kwargs))


def test_floats_without_argmax_are_refused_naming_it():
    ev = affmetrics.Evaluator(num_classes=3)
    gt = np.zeros((2, 3, 4, 4), np.uint8)[:, 0]
    for pred in (np.zeros((2, 3, 4, 4), np.float32), np.zeros((4, 4), np.float64), np.zeros((2, 4, 4))):
        with pytest.raises(ValueError, match=r"not an integer dtype: for float scores .* pass argmax=True"):
            ev.update(pred, gt if pred.ndim != 2 else gt[0])
    assert ev.num_images == 0


@pytest.mark.parametrize(
    "pred, words",
    [
        (np.zeros((2, 3, 4, 4), np.int64), r"has dtype int64: argmax=True takes float scores .*without argmax=True"),
        (np.zeros((2, 3, 4, 4), bool), r"argmax=True takes float scores"),
        (np.zeros((2, 3, 4, 4), np.float16), r"argmax=True takes float32 or float64 scores"),
        (np.zeros((2, 4, 4, 4), np.float32), r"has 4 channels on its class axis \(axis 1 of shape \(2, 4, 4, 4\)\); argmax=True needs one per class: 3"),
        (np.zeros((4, 4), np.float32), r"has shape \(4, 4\) \(2-D\); argmax=True takes scores of shape \(C, H, W\) or \(N, C, H, W\)"),
        (np.zeros((1, 2, 3, 4, 4), np.float32), r"argmax=True takes scores of shape"),
    ],
    ids=["int", "bool", "float16", "channels", "2-d", "5-d"],
)
def test_argmax_refusals_say_what_to_pass(pred, words):
    ev = affmetrics.Evaluator(num_classes=3)
    gt = np.zeros((2, 4, 4), np.uint8)
    with pytest.raises(ValueError, match=words):
        ev.update(pred, gt, argmax=True)
    assert ev.num_images == 0


def test_argmax_is_a_flag_and_an_invalid_batch_adds_nothing():
    ev = affmetrics.Evaluator(num_classes=3)
    logits = np.zeros((2, 3, 4, 4), np.float32)
    with pytest.raises(TypeError, match="argmax must be True or False"):
        ev.update(logits, np.zeros((2, 4, 4), np.uint8), argmax=1)
    bad_gt = np.zeros((2, 4, 4), np.uint8)
    bad_gt[1, 0, 0] = 9
    with pytest.raises(ValueError, match="annotation holds label ids out of range"):
        ev.update(logits, bad_gt, argmax=True)
    with pytest.raises(ValueError, match="shape mismatch"):
        ev.update(logits, np.zeros((2, 4, 5), np.uint8), argmax=True)
    assert ev.num_images == 0


def test_torch_logits_when_torch_is_installed():
    torch = pytest.importorskip("torch")
    g = torch.Generator().manual_seed(0)
    logits = torch.randn(3, 4, 5, 6, generator=g)
    gts = torch.randint(0, 4, (3, 5, 6), generator=g)
    ev = affmetrics.Evaluator(num_classes=4)
    ev.update(logits, gts, argmax=True)
    same(ev, by_labels(logits.argmax(1).numpy(), gts.numpy(), num_classes=4))


def test_hostile_shapes_and_channel_counts():
    ev = affmetrics.Evaluator(num_classes=3)
    # The labels are (4, 4); the message says what the scores were.
    with pytest.raises(ValueError) as e:
        ev.update(np.zeros((3, 4, 4), np.float32), np.zeros((2, 4, 4), np.uint8), argmax=True)
    assert str(e.value) == (
        "pair 0: shape mismatch: the prediction has shape (4, 4) but the annotation (2, 4, 4) "
        "(the prediction's labels: the argmax over the class axis of scores of shape (3, 4, 4))"
    )
    with pytest.raises(ValueError, match=r"the annotation has shape \(2, 0, 4\): an empty mask"):
        ev.update(np.zeros((2, 3, 0, 4), np.float32), np.zeros((2, 0, 4), np.uint8), argmax=True)
    # An empty batch counts nothing.
    ev.update(np.zeros((0, 3, 4, 4), np.float32), np.zeros((0, 4, 4), np.uint8), argmax=True)
    assert ev.num_images == 0
    # Read-only scores are read in place.
    x = np.zeros((3, 4, 4), np.float32)
    x.flags.writeable = False
    ev.update(x, np.zeros((4, 4), np.uint8), argmax=True)
    assert ev.num_images == 1
    # With a label map on the prediction, at most 65536 channels (ids fit 16 bits).
    mapped = affmetrics.Evaluator(num_classes=3, label_map={0: 0}, label_map_on="pred")
    with pytest.raises(ValueError, match=r"has 65537 channels on its class axis .*argmax=True needs 1 to 65536"):
        mapped.update(np.zeros((1, 65537, 1, 1), np.float32), np.zeros((1, 1, 1), np.uint8), argmax=True)
    with pytest.raises(ValueError, match=r"dtype complex64: argmax=True takes float scores"):
        ev.update(np.zeros((3, 4, 4), np.complex64), np.zeros((4, 4), np.uint8), argmax=True)
