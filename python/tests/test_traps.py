"""Silent traps: calls that gave a wrong number (or a misleading hint)
without an error. Each test failed on the package as it was before."""

import pickle

import numpy as np
import pytest

import affmetrics


def zeros(shape, dtype=np.uint8):
    return np.zeros(shape, dtype)


# -- weighted_fbeta takes one class, never a label mask ---------------------

def test_weighted_fbeta_refuses_label_masks_instead_of_binarising_them():
    sevens, threes = np.full((4, 4), 7), np.full((4, 4), 3)
    with pytest.raises(ValueError, match=r"annotation holds values other than 0 and 1: 3 \(16 px\).*pred == c"):
        affmetrics.weighted_fbeta(sevens, threes)
    with pytest.raises(ValueError, match=r"prediction holds values other than 0 and 1: 7 \(16 px\)"):
        affmetrics.weighted_fbeta(sevens, threes == 3)
    with pytest.raises(ValueError, match=r"annotation holds values other than 0 and 1: -1 \(2 px\)"):
        gt = np.ones((4, 4), np.int64)
        gt[0, :2] = -1
        affmetrics.weighted_fbeta(np.ones((4, 4), np.int64), gt)
    big = np.ones((3, 3), np.uint64)
    big[1, 1] = 2**64 - 1
    with pytest.raises(ValueError, match="18446744073709551615"):
        affmetrics.weighted_fbeta(big, np.ones((3, 3), bool))


def test_weighted_fbeta_still_takes_booleans_and_0_1_integers_of_any_width():
    gt = np.zeros((5, 6), bool)
    gt[1:4, 2:5] = True
    pred = np.roll(gt, 1, axis=1)
    want = affmetrics.weighted_fbeta(pred, gt)
    assert want is not None and 0 < want < 1
    for dt in (np.uint8, np.uint16, np.uint32, np.uint64, np.int8, np.int16, np.int32, np.int64):
        assert affmetrics.weighted_fbeta(pred.astype(dt), gt.astype(dt)) == want
    # Layout does not matter either.
    assert affmetrics.weighted_fbeta(np.asfortranarray(pred), gt[:, ::-1][:, ::-1]) == want


# -- mean_classes: which classes a mean covers ------------------------------

def test_compute_states_the_classes_of_the_mean():
    gt = np.array([[0, 0, 1, 1], [0, 2, 2, 2]], np.uint8)
    pred = np.array([[0, 1, 1, 1], [0, 2, 2, 0]], np.uint8)
    by_default = affmetrics.Evaluator(num_classes=3)
    every = affmetrics.Evaluator(num_classes=3, background=None)
    for ev in (by_default, every):
        ev.update(pred, gt)
    res, res_all = by_default.compute(), every.compute()
    assert res["mean_classes"] == [1, 2]
    assert res_all["mean_classes"] == [0, 1, 2]
    j = [c["jaccard"] for c in res_all["classes"]]
    assert res["mean"]["jaccard"] == pytest.approx((j[1] + j[2]) / 2, abs=1e-15)
    # torchmetrics' / mmseg's mean over every class is background=None's.
    assert res_all["mean"]["jaccard"] == pytest.approx(sum(j) / 3, abs=1e-15)
    assert res_all["mean"]["jaccard"] != res["mean"]["jaccard"]


def test_compute_states_the_classes_chosen_by_the_preset_and_names():
    assert affmetrics.Evaluator(preset="umd").compute()["mean_classes"] == list(range(1, 8))
    names = affmetrics.Evaluator(class_names=["bg", "a", "b"], background=2)
    assert names.compute()["mean_classes"] == [0, 1]


# -- float scores: argmax, not squeeze --------------------------------------

def test_float_logits_are_told_to_take_the_argmax_not_to_squeeze():
    ev = affmetrics.Evaluator(num_classes=3)
    logits = np.zeros((2, 3, 4, 4), np.float32)
    with pytest.raises(ValueError) as e:
        ev.update(logits, zeros((2, 4, 4)))
    assert "argmax over the class axis" in str(e.value)
    assert "squeeze" not in str(e.value)
    with pytest.raises(ValueError, match="argmax over the class axis"):
        affmetrics.confusion(np.zeros((3, 4, 4)), zeros((4, 4)), 3)
    # An integer (N, 1, H, W) batch is the one that needs the squeeze.
    with pytest.raises(ValueError, match="squeeze the size-1 channel axis"):
        ev.update(zeros((2, 1, 4, 4)), zeros((2, 4, 4)))
    # One-hot integer (N, C, H, W): no size-1 axis to squeeze.
    with pytest.raises(ValueError, match="argmax over the class axis") as e:
        ev.update(zeros((2, 3, 4, 4)), zeros((2, 4, 4)))
    assert "squeeze" not in str(e.value)
    assert ev.num_images == 0


# -- masks without pixels ---------------------------------------------------

@pytest.mark.parametrize("shape", [(0, 4), (4, 0), (0, 0), (2, 0, 4), (2, 4, 0)])
def test_update_refuses_masks_without_pixels(shape):
    ev = affmetrics.Evaluator(num_classes=3)
    with pytest.raises(ValueError, match="an empty mask has no pixels to score"):
        ev.update(zeros(shape), zeros(shape))
    assert ev.num_images == 0 and ev.per_image() == []


def test_confusion_and_weighted_fbeta_refuse_masks_without_pixels():
    with pytest.raises(ValueError, match="confusion: the annotation has shape \\(0, 3\\): an empty mask"):
        affmetrics.confusion(zeros((0, 3)), zeros((0, 3)), 3)
    with pytest.raises(ValueError, match="weighted_fbeta: the annotation has shape \\(3, 0\\): an empty mask"):
        affmetrics.weighted_fbeta(zeros((3, 0), bool), zeros((3, 0), bool))


# -- automatic keys never meet given ones -----------------------------------

def keys_of(ev):
    return [r["image"] for r in ev.per_image() if r["class"] == ev.class_names[0]]


def test_automatic_keys_skip_the_keys_given():
    ev = affmetrics.Evaluator(num_classes=2)
    m = zeros((2, 2))
    ev.update(m, m, key="000000")
    ev.update(m, m)
    ev.update(m, m, key="000002")
    ev.update(np.stack([m, m]), np.stack([m, m]))
    assert keys_of(ev) == ["000000", "000001", "000002", "000003", "000004"]
    # The state reads back, and numbering goes on past every key.
    back = pickle.loads(pickle.dumps(ev))
    back.update(m, m)
    assert keys_of(back) == keys_of(ev) + ["000005"]


@pytest.mark.parametrize("keep", [True, False])
def test_a_given_key_equal_to_an_earlier_automatic_key_is_refused(keep):
    ev = affmetrics.Evaluator(num_classes=2, keep_per_image=keep)
    m = zeros((2, 2))
    ev.update(m, m)
    with pytest.raises(ValueError, match="'000000' is the automatic key of an earlier pair"):
        ev.update(m, m, key="000000")
    with pytest.raises(ValueError, match="automatic key"):
        ev.update(np.stack([m, m]), np.stack([m, m]), keys=["a", "000000"])
    assert ev.num_images == 1
    # Keys that only look numeric, and numbers not handed out, are fine.
    ev.update(m, m, key="0")
    ev.update(m, m, key="000001")
    assert ev.num_images == 3


def test_merging_never_repeats_a_key():
    m = zeros((2, 2))
    a, b = affmetrics.Evaluator(num_classes=2), affmetrics.Evaluator(num_classes=2)
    a.update(m, m, key="000001")
    a.update(m, m)                  # 000000 in a
    b.update(m, m, key="000000")
    b.update(m, m)                  # 000001 in b
    b.update(m, m)                  # 000002 in b
    a.merge(b)
    keys = keys_of(a)
    # The automatic keys are numbered again past both evaluators' given keys.
    assert keys == ["000001", "000002", "000000", "000003", "000004"]
    a.update(m, m)
    assert keys_of(a)[-1] == "000005"
    assert pickle.loads(pickle.dumps(a)).per_image() == a.per_image()


def test_a_state_whose_automatic_key_repeats_a_given_one_is_refused():
    import json

    m = zeros((2, 2))
    ev = affmetrics.Evaluator(num_classes=2)
    ev.update(m, m, key="x")
    ev.update(m, m)
    doc = json.loads(ev.__getstate__()["state"])
    doc["records"][0]["key"] = "000000"
    doc["keys"] = ["000000"]
    bad = {"state": json.dumps(doc).encode(), "max_pixels": affmetrics.MAX_PIXELS}
    with pytest.raises(ValueError, match="key '000000' appears twice"):
        affmetrics.Evaluator.__new__(affmetrics.Evaluator).__setstate__(bad)


# -- found by a hostile pass ------------------------------------------------

def test_beta_true_is_not_beta_one():
    m = np.ones((2, 2), bool)
    for call in (lambda: affmetrics.Evaluator(num_classes=2, beta=True),
                 lambda: affmetrics.weighted_fbeta(m, m, beta=True)):
        with pytest.raises(TypeError, match="beta must be a number, not bool"):
            call()
    assert affmetrics.weighted_fbeta(m, m, beta=np.float32(0.5)) == pytest.approx(1.0)


class _Crafted:
    """Pickles as an Evaluator whose state is `state`."""

    def __init__(self, state):
        self.state = state

    def __reduce__(self):
        return (affmetrics.Evaluator.__new__, (affmetrics.Evaluator,), self.state)


@pytest.mark.parametrize("state", [{}, {"state": "text"}, {"state": 5}, {"max_pixels": 1}])
def test_a_crafted_pickle_is_a_value_error_naming_the_state(state):
    data = pickle.dumps(_Crafted(state))
    with pytest.raises(ValueError, match="not an affmetrics evaluator state"):
        pickle.loads(data)


def test_a_state_whose_record_holds_a_negative_fbeta_is_a_value_error_not_a_panic():
    import json

    m = np.zeros((4, 4), np.uint8)
    m[1:3, 1:3] = 1
    ev = affmetrics.Evaluator(num_classes=2)
    ev.update(m, m, key="a")
    doc = json.loads(ev.__getstate__()["state"])
    doc["records"][0]["fwb"][1]["fbeta"] = -1.0
    bad = {"state": json.dumps(doc).encode(), "max_pixels": affmetrics.MAX_PIXELS}
    with pytest.raises(ValueError, match="not an affmetrics evaluator state: the record of key 'a'"):
        affmetrics.Evaluator.__new__(affmetrics.Evaluator).__setstate__(bad)


def test_merged_refuses_the_same_evaluator_twice():
    m = zeros((2, 2))
    ev = affmetrics.Evaluator(num_classes=2)
    ev.update(m, m)
    with pytest.raises(ValueError, match=r"evaluators\[1\] is an evaluator listed earlier"):
        affmetrics.Evaluator.merged([ev, ev])
    other = affmetrics.Evaluator(num_classes=2)
    other.update(m, m)
    assert affmetrics.Evaluator.merged([ev, other]).num_images == 2


def test_a_confidence_level_outside_0_1_is_refused_even_without_bootstrap():
    ev = affmetrics.Evaluator(num_classes=2)
    for level in (7, 0.0, 1.0, float("nan")):
        with pytest.raises(ValueError, match="level="):
            ev.compute(level=level)
    with pytest.raises(TypeError, match="level must be a number"):
        ev.compute(level="0.9")
