"""Regressions from a hostile review: each of these misbehaved before
(aborted the process, hung, double-counted, or gave silently wrong numbers)."""

import pickle
import threading

import numpy as np
import pytest

import affmetrics


def pair(seed=0, shape=(6, 7), classes=3):
    rng = np.random.default_rng(seed)
    return (rng.integers(0, classes, shape, dtype=np.uint16),
            rng.integers(0, classes, shape, dtype=np.uint16))


def test_broadcast_views_above_the_pixel_limit_are_refused_before_allocating():
    huge = np.broadcast_to(np.zeros((1, 1), np.uint16), (100_000, 100_000))
    huge_bool = np.broadcast_to(np.zeros((1, 1), bool), huge.shape)
    ev = affmetrics.Evaluator(num_classes=3)
    with pytest.raises(ValueError, match="above the limit"):
        ev.update(huge, huge, key="x")
    assert ev.num_images == 0
    for call in (lambda: affmetrics.confusion(huge, huge, 3),
                 lambda: affmetrics.weighted_fbeta(huge_bool, huge_bool),
                 lambda: affmetrics.occupancy(huge),
                 lambda: affmetrics.rescale_mask(huge, "1/2")):
        with pytest.raises(ValueError, match="above the limit"):
            call()
    small = affmetrics.Evaluator(num_classes=3, max_pixels=10)
    p, g = pair()
    with pytest.raises(ValueError, match="42 pixels is above the limit of 10"):
        small.update(p, g)


def test_resamples_and_jobs_have_the_clis_bounds():
    ev = affmetrics.Evaluator(num_classes=3)
    ev.update(*pair())
    for b in (1, 5, 99, 10**8, -5):
        with pytest.raises(ValueError, match="bootstrap"):
            ev.compute(bootstrap=b)
    gt = affmetrics.__file__  # any existing path; the check comes first
    with pytest.raises(ValueError, match="jobs"):
        affmetrics.score(gt, gt, num_classes=3, jobs=10**9)
    with pytest.raises(ValueError, match="seed"):
        ev.compute(bootstrap=100, seed=-1)


def test_big_endian_arrays_give_the_native_numbers():
    p, g = pair(1)
    a, b = affmetrics.Evaluator(num_classes=3), affmetrics.Evaluator(num_classes=3)
    a.update(p, g, key="k")
    b.update(p.astype(">u2"), g.astype(">i4"), key="k")
    assert a.compute() == b.compute()
    assert affmetrics.weighted_fbeta(p.astype(">u2") == 1, g == 1) == affmetrics.weighted_fbeta(p == 1, g == 1)


def test_repeated_keys_are_refused_without_per_image_records_too():
    p, g = pair()
    e = affmetrics.Evaluator(num_classes=3, keep_per_image=False)
    e.update(p, g, key="a")
    with pytest.raises(ValueError, match="already counted"):
        e.update(p, g, key="a")
    a = affmetrics.Evaluator(num_classes=3)
    b = affmetrics.Evaluator(num_classes=3, keep_per_image=False)
    a.update(p, g, key="x")
    b.update(p, g, key="x")
    with pytest.raises(ValueError, match="counted by both"):
        a.merge(b)
    # The keys survive pickling and a merge without records.
    c = pickle.loads(pickle.dumps(e))
    with pytest.raises(ValueError, match="already counted"):
        c.update(p, g, key="a")
    b2 = affmetrics.Evaluator(num_classes=3, keep_per_image=False)
    b2.update(p, g, key="y")
    a.merge(b2)
    with pytest.raises(ValueError, match="already counted"):
        a.update(p, g, key="y")


def test_merging_an_evaluator_with_itself_is_a_value_error():
    ev = affmetrics.Evaluator(num_classes=3)
    ev.update(*pair())
    with pytest.raises(ValueError, match="itself"):
        ev.merge(ev)
    assert ev.num_images == 1


def test_one_evaluator_shared_by_threads_loses_no_update():
    ev = affmetrics.Evaluator(num_classes=3)
    batch = np.stack([pair(i)[0] for i in range(8)])
    errors = []

    def work(t):
        try:
            for i in range(10):
                ev.update(batch, batch, keys=[f"{t}-{i}-{j}" for j in range(8)])
                ev.compute()
        except Exception as e:  # noqa: BLE001 - the test reports any
            errors.append(e)

    threads = [threading.Thread(target=work, args=(t,)) for t in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert ev.num_images == 160


def tampered(ev, change):
    import json
    state = ev.__getstate__()
    doc = json.loads(state["state"])
    change(doc)
    state["state"] = json.dumps(doc).encode()
    fresh = affmetrics.Evaluator.__new__(affmetrics.Evaluator)
    return lambda: fresh.__setstate__(state)


@pytest.mark.parametrize("change", [
    lambda d: d["records"][0]["counts"].pop(),                       # a class missing
    lambda d: d["records"][0]["fwb"].pop(),
    lambda d: d["records"][0]["counts"][1].__setitem__("tp", 10**6),  # records ≠ totals
    lambda d: d["fbeta"].__setitem__("beta", -1.0),
    lambda d: d["fbeta"].__setitem__("kernel_size", 0),
    lambda d: d["fbeta"].__setitem__("sigma", -5.0),
    lambda d: d.__setitem__("next_auto", 2**64 - 1),
    lambda d: d.__setitem__("keys", ["a", "a"]),
])
def test_tampered_states_are_refused(change):
    ev = affmetrics.Evaluator(num_classes=3)
    p, g = pair(2)
    ev.update(p, g)
    ev.update(g, p, key="a")
    with pytest.raises(ValueError, match="not an affmetrics evaluator state"):
        tampered(ev, change)()


def test_honest_states_after_merges_still_load():
    parts = []
    for r in range(3):
        e = affmetrics.Evaluator(num_classes=3)
        for i in range(4):
            e.update(*pair(10 * r + i), key=None if i % 2 else f"{r}-{i}")
        parts.append(e)
    total = affmetrics.Evaluator.merged(parts)
    back = pickle.loads(pickle.dumps(total))
    assert back.compute() == total.compute()
    assert back.per_image() == total.per_image()


def test_confusion_rows_hold_every_annotated_pixel_and_the_ignore_id_is_no_class():
    p = np.array([[0, 1, 2], [255, 1, 0]], np.uint16)
    q = np.array([[0, 1, 1], [1, 255, 0]], np.uint16)
    m = affmetrics.confusion(p, q, 3, ignore_index=255)
    assert m.shape == (3, 4)
    assert m[1].sum() == (q == 1).sum() == 3
    assert m[1, 3] == 1  # annotated 1, predicted the ignore id
    ev = affmetrics.Evaluator(num_classes=3, ignore_index=255)
    ev.update(p, q)
    assert ev.compute()["classes"][1]["fn"] == m[1].sum() - m[1, 1]
    with pytest.raises(ValueError, match="ignore_index 1 is also class 1"):
        affmetrics.confusion(p % 3, q % 3, 3, ignore_index=1)


def test_strings_are_not_split_into_characters_and_ints_are_range_checked():
    p, g = pair()
    ev = affmetrics.Evaluator(num_classes=3)
    with pytest.raises(TypeError, match="keys= takes a list"):
        ev.update(np.stack([p] * 4), np.stack([g] * 4), keys="abcd")
    with pytest.raises(TypeError, match="class_names takes a list"):
        affmetrics.Evaluator(class_names="abc")
    for kwargs, word in ((dict(background=-1), "background"), (dict(ignore_index=65536), "ignore_index"),
                         (dict(max_pixels=-1), "max_pixels")):
        with pytest.raises(ValueError, match=word):
            affmetrics.Evaluator(num_classes=3, **kwargs)
    with pytest.raises(ValueError, match="pad_label"):
        affmetrics.rescale_mask(p, "1/2", pad_label=70000)
    with pytest.raises(ValueError, match="object_classes"):
        affmetrics.occupancy(p, object_classes=[-1])


def test_a_batch_whose_second_pair_would_overflow_the_counts_counts_nothing():
    import json
    m = np.zeros((1, 1), np.uint8)
    ev = affmetrics.Evaluator(num_classes=2, metrics="jaccard", keep_per_image=False)
    ev.update(m, m, key="big")
    state = ev.__getstate__()
    doc = json.loads(state["state"])
    big = 2**64 - 3
    doc["state"]["accumulator"]["confusion"]["counts"] = [
        {"tp": big, "fp": 0, "fn": 0, "tn": 0}, {"tp": 0, "fp": 0, "fn": 0, "tn": big}]
    # The confusion matrix the counts imply (the state is checked against it).
    doc["state"]["accumulator"]["matrix"]["cells"] = [big, 0, 0, 0, 0, 0]
    state["state"] = json.dumps(doc).encode()
    ev.__setstate__(state)
    before = ev.__getstate__()
    pair = np.zeros((2, 1, 2), np.uint8)
    with pytest.raises(ValueError, match="key '000001': "):
        ev.update(pair, pair)
    assert ev.num_images == 1 and ev.__getstate__() == before
