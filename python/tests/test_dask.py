"""Evaluators on a real distributed engine: a dask.distributed LocalCluster
with two worker processes scores the shards of a set (each worker builds an
Evaluator from arrays), the evaluators come back pickled, and their merge
equals one evaluator that saw every pair, bit for bit.

Needs dask[distributed] (a test dependency: pip install ./python[test]);
skipped without it unless AFFMETRICS_REQUIRE_DASK=1 (as CI sets)."""

from __future__ import annotations

import logging
import os

import pytest

import affmetrics

if os.environ.get("AFFMETRICS_REQUIRE_DASK") == "1":
    import distributed
else:
    distributed = pytest.importorskip("distributed")


def test_a_dask_cluster_scores_shards_that_merge_into_one_evaluator(umd_masks):
    # Defined here, so that dask ships it to the workers by value (the test
    # module is not importable there).
    def score_shard(pairs):
        ev = affmetrics.Evaluator(preset="umd")
        for key, pred, gt in pairs:
            ev.update(pred, gt, key=key)
        return os.getpid(), ev

    shards = [umd_masks[k::4] for k in range(4)]
    with distributed.LocalCluster(
        n_workers=2,
        processes=True,
        threads_per_worker=1,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        futures = client.map(score_shard, shards, pure=False)
        results = client.gather(futures)

    pids = {pid for pid, _ in results}
    assert os.getpid() not in pids, "the shards were scored in this process"
    gathered = [ev for _, ev in results]
    assert [ev.num_images for ev in gathered] == [len(s) for s in shards]
    total = affmetrics.Evaluator.merged(gathered)

    one = affmetrics.Evaluator(preset="umd")
    for key, pred, gt in umd_masks:
        one.update(pred, gt, key=key)
    assert total.num_images == 20
    assert total.compute() == one.compute()
    order = lambda rows: sorted(rows, key=lambda r: (r["image"], r["class"]))  # noqa: E731
    assert order(total.per_image()) == order(one.per_image())
    # A shard gathered twice is refused, not counted twice.
    with pytest.raises(Exception, match="twice|more than once|already"):
        affmetrics.Evaluator.merged(gathered + gathered[:1])
