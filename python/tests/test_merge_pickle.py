"""Evaluators pickle, merge exactly (equal to one evaluator that saw every
pair, in any grouping), refuse double counting, and reset."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import affmetrics


def split_evaluators(umd_masks, parts, keys=True):
    evs = [affmetrics.Evaluator(preset="umd") for _ in range(parts)]
    for i, (key, pred, gt) in enumerate(umd_masks):
        evs[i % parts].update(pred, gt, key=key if keys else None)
    return evs


def whole(umd_masks, order=None):
    ev = affmetrics.Evaluator(preset="umd")
    for key, pred, gt in umd_masks if order is None else [umd_masks[i] for i in order]:
        ev.update(pred, gt, key=key)
    return ev


def test_pickle_round_trip(umd_masks):
    ev = whole(umd_masks)
    back = pickle.loads(pickle.dumps(ev))
    assert back.compute() == ev.compute()
    assert back.per_image_csv() == ev.per_image_csv()
    assert back.num_images == 20 and back.class_names == list(affmetrics.UMD)
    # It keeps accumulating after unpickling.
    key, pred, gt = umd_masks[0]
    back.update(pred, gt, key="again")
    assert back.num_images == 21


@pytest.mark.parametrize("parts", [2, 3, 7])
def test_merged_equals_one_evaluator(umd_masks, parts):
    evs = split_evaluators(umd_masks, parts)
    # As torch.distributed.all_gather_object hands them over: pickled.
    gathered = [pickle.loads(pickle.dumps(e)) for e in evs]
    total = affmetrics.Evaluator.merged(gathered)
    ref = whole(umd_masks)
    # Bit-identical numbers: integer counts and exact F-beta sums.
    assert total.compute() == ref.compute()
    rows = sorted(total.per_image(), key=lambda r: (r["image"], r["class"]))
    assert rows == sorted(ref.per_image(), key=lambda r: (r["image"], r["class"]))
    assert [e.num_images for e in evs] == [e.num_images for e in gathered]  # inputs unchanged


def test_fwb_mean_is_order_independent_bit_for_bit(umd_masks):
    ref = whole(umd_masks).compute()
    rev = whole(umd_masks, order=list(range(19, -1, -1))).compute()
    assert rev["mean"]["fwb"] == ref["mean"]["fwb"]
    assert [c["fwb"] for c in rev["classes"]] == [c["fwb"] for c in ref["classes"]]


def test_merge_in_place_and_auto_keys(umd_masks):
    a, b = split_evaluators(umd_masks, 2, keys=False)
    assert a.merge(b) is a
    assert a.compute() == whole(umd_masks).compute()
    images = {r["image"] for r in a.per_image()}
    assert len(images) == 20  # made-up keys were renumbered, not repeated


def test_merge_refuses_double_counting_and_mismatches(umd_masks):
    a, b = split_evaluators(umd_masks, 2)
    key, pred, gt = umd_masks[0]  # counted by `a`
    b.update(pred, gt, key=key)
    with pytest.raises(ValueError, match="counted by both evaluators"):
        a.merge(b)
    assert a.num_images == 10  # unchanged
    with pytest.raises(ValueError, match="different classes"):
        a.merge(affmetrics.Evaluator(num_classes=8))
    with pytest.raises(ValueError, match="different measures"):
        a.merge(affmetrics.Evaluator(preset="umd", metrics="jaccard"))
    with pytest.raises(TypeError):
        a.merge("not an evaluator")


def test_corrupt_state_refused():
    ev = affmetrics.Evaluator(num_classes=2)
    ev.update(np.zeros((2, 2), np.uint8), np.ones((2, 2), np.uint8), key="a")
    state = ev.__getstate__()["state"]
    bad = state.replace(b'"tp":0', b'"tp":7', 1)
    assert bad != state
    with pytest.raises(ValueError, match="not an affmetrics evaluator state"):
        affmetrics._affmetrics._Evaluator.from_state(bad)
    with pytest.raises(ValueError, match="not an affmetrics evaluator state"):
        affmetrics._affmetrics._Evaluator.from_state(b"{}")


def test_reset_and_aliases(umd_masks):
    ev = affmetrics.Evaluator(preset="umd")
    key, pred, gt = umd_masks[0]
    ev.step(pred, gt, key=key)
    first = ev.get_results()
    ev.reset()
    assert ev.num_images == 0 and ev.compute()["images"] == 0
    ev.update(pred, gt, key=key)  # the key may be counted again after reset
    assert ev.compute() == first
    assert len(ev) == 1 and "1 images" in repr(ev)


def test_keep_per_image_false(umd_masks):
    ev = affmetrics.Evaluator(preset="umd", keep_per_image=False)
    for key, pred, gt in umd_masks:
        ev.update(pred, gt, key=key)
    assert ev.compute() == whole(umd_masks).compute()
    with pytest.raises(ValueError, match="not kept"):
        ev.per_image()
    with pytest.raises(ValueError, match="keep_per_image=True"):
        ev.compute(bootstrap=100)
    # Keys are checked without records too: the same pair twice is refused,
    # another key merges.
    with pytest.raises(ValueError, match="counted by both"):
        whole(umd_masks[:1]).merge(pickle.loads(pickle.dumps(ev)))
    _, pred, gt = umd_masks[0]
    full = affmetrics.Evaluator(preset="umd")
    full.update(pred, gt, key="another")
    full.merge(pickle.loads(pickle.dumps(ev)))
    assert full.num_images == 21


def test_keys_of_any_type_become_text(umd_masks):
    _, pred, gt = umd_masks[0]
    ev = affmetrics.Evaluator(preset="umd")
    ev.update(pred, gt, key=7)
    ev.update(pred, gt, key=np.int64(8))
    ev.update(np.stack([pred, pred]), np.stack([gt, gt]), key=np.array([9, 10]))
    ev.update(np.stack([pred]), np.stack([gt]), keys=(np.int32(11),))
    assert [r["image"] for r in ev.per_image()[::8]] == ["7", "8", "9", "10", "11"]
    with pytest.raises(ValueError, match="key '7' was already counted"):
        ev.update(pred, gt, key="7")
