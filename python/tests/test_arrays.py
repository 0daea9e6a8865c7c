"""Every integer dtype and memory layout gives the same numbers; uint16
C-contiguous arrays are read in place; the GIL is released while computing;
batches are deterministic."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import affmetrics
from conftest import numbers


def random_pairs(n=6, h=48, w=64, classes=5, seed=1):
    r = np.random.default_rng(seed)
    gt = r.integers(0, classes, size=(n, h, w))
    # Blocky annotations (F-beta needs regions, not noise) with noisy predictions.
    gt = np.repeat(np.repeat(gt[:, : h // 8, : w // 8], 8, axis=1), 8, axis=2)
    pred = np.where(r.random(gt.shape) < 0.15, r.integers(0, classes, size=gt.shape), gt)
    return pred, gt


def result(pred, gt, classes=5):
    ev = affmetrics.Evaluator(num_classes=classes)
    for i in range(len(pred)):
        ev.update(pred[i], gt[i], key=str(i))
    return ev


@pytest.mark.parametrize("dtype", [np.uint8, np.int8, np.int16, np.uint16, np.int32, np.uint32, np.int64, np.uint64])
def test_every_integer_dtype_same_numbers(dtype):
    pred, gt = random_pairs()
    ref = result(pred.astype(np.uint16), gt.astype(np.uint16))
    ev = result(pred.astype(dtype), gt.astype(dtype))
    assert ev.compute() == ref.compute()
    assert ev.per_image_csv() == ref.per_image_csv()


def test_non_contiguous_layouts_same_numbers():
    pred, gt = random_pairs()
    ref = result(pred.astype(np.uint16), gt.astype(np.uint16)).compute()
    # Fortran order, transposed twice, a strided view of a bigger array.
    f_pred, f_gt = np.asfortranarray(pred.astype(np.uint16)), np.asfortranarray(gt.astype(np.uint16))
    assert result(f_pred, f_gt).compute() == ref
    big_p = np.zeros((pred.shape[0], pred.shape[1] * 2, pred.shape[2]), dtype=np.uint16)
    big_g = big_p.copy()
    big_p[:, ::2], big_g[:, ::2] = pred, gt
    assert result(big_p[:, ::2], big_g[:, ::2]).compute() == ref
    t_p = np.ascontiguousarray(pred.astype(np.int32).transpose(0, 2, 1)).transpose(0, 2, 1)
    t_g = np.ascontiguousarray(gt.astype(np.int32).transpose(0, 2, 1)).transpose(0, 2, 1)
    assert not t_p.flags.c_contiguous
    assert result(t_p, t_g).compute() == ref


def test_uint16_c_contiguous_is_read_in_place():
    pred, gt = random_pairs(n=1)
    inner = affmetrics.Evaluator(num_classes=5)._inner
    assert inner.update(pred[0].astype(np.uint16), gt[0].astype(np.uint16)) is True
    assert inner.update(pred[0].astype(np.uint8), gt[0].astype(np.uint16)) is False
    assert inner.update(np.asfortranarray(pred[0].astype(np.uint16)), gt[0].astype(np.uint16)) is False
    # The caller's array is left untouched.
    p = pred[0].astype(np.uint16)
    before = p.copy()
    inner.update(p, gt[0].astype(np.uint16))
    assert np.array_equal(p, before)


def test_array_likes_are_accepted():
    class TensorLike:
        def __init__(self, a):
            self.a = a

        def __array__(self, dtype=None, copy=None):
            return self.a

    pred, gt = random_pairs(n=1)
    ev = affmetrics.Evaluator(num_classes=5)
    ev.update(TensorLike(pred[0]), gt[0].tolist(), key="x")
    assert numbers(ev.compute()) == numbers(result(pred, gt).compute())


def test_batch_is_deterministic_and_equals_pairwise():
    pred, gt = random_pairs(n=16)
    ref = result(pred, gt)
    for _ in range(3):
        ev = affmetrics.Evaluator(num_classes=5)
        ev.update(pred.astype(np.uint16), gt.astype(np.uint16), keys=[str(i) for i in range(16)])
        assert ev.compute() == ref.compute()
        assert ev.per_image_csv() == ref.per_image_csv()


def test_gil_is_released_during_update():
    pred, gt = random_pairs(n=24, h=240, w=320, classes=8)
    pred, gt = pred.astype(np.uint16), gt.astype(np.uint16)
    ev = affmetrics.Evaluator(num_classes=8)
    ticks = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            ticks[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        time.sleep(0.05)
        start_ticks = ticks[0]
        t0 = time.perf_counter()
        ev.update(pred, gt)
        elapsed = time.perf_counter() - t0
        during = ticks[0] - start_ticks
    finally:
        stop.set()
        t.join()
    # With the GIL held for the whole call the other thread could not run.
    assert elapsed > 0.02, "the call is too short to tell"
    assert during > 1000, (during, elapsed)


def _forked_batch(queue):
    pred, gt = random_pairs(n=4)
    ev = affmetrics.Evaluator(num_classes=5)
    ev.update(pred, gt)  # a parallel batch inside the forked child
    queue.put(ev.compute()["mean"]["jaccard"])


def test_batch_in_a_forked_child_after_the_parent_ran_one():
    import multiprocessing as mp

    if "fork" not in mp.get_all_start_methods():
        pytest.skip("no fork start method on this platform")
    pred, gt = random_pairs(n=4)
    ev = affmetrics.Evaluator(num_classes=5)
    ev.update(pred, gt)  # the parent's pool threads exist now
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=_forked_batch, args=(q,))
    p.start()
    p.join(timeout=60)
    if p.is_alive():
        p.kill()
        pytest.fail("the forked child hung in a batch update")
    assert p.exitcode == 0
    assert q.get(timeout=5) == ev.compute()["mean"]["jaccard"]
