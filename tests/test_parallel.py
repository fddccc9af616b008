"""Chunked parallel map: order, per-chunk seeds, identical results for any worker count."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import ConfigError
from pipeline.parallel import chunk_bounds, chunk_seed, map_chunks
from tests.conftest import section


def _work(lo: int, hi: int, seed: int, scale: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.arange(lo, hi) * scale + rng.random(hi - lo)


def test_chunk_bounds_cover_in_order():
    assert chunk_bounds(7, 3) == [(0, 3), (3, 6), (6, 7)]
    assert chunk_bounds(0, 3) == []
    with pytest.raises(ConfigError):
        chunk_bounds(5, 0)


def test_seeds_differ_per_chunk_and_are_stable():
    assert chunk_seed(0, 1) != chunk_seed(0, 2)
    assert chunk_seed(0, 1) == chunk_seed(0, 1)


@pytest.mark.parametrize("backend", ["loky", "sequential"])
def test_same_result_for_one_or_two_workers(backend):
    one = map_chunks(
        _work, 1000, compute=section("compute", n_jobs=1, chunk_size=64), seed=3, args=(2.0,)
    )
    two = map_chunks(
        _work,
        1000,
        compute=section("compute", backend=backend, n_jobs=2, chunk_size=64),
        seed=3,
        args=(2.0,),
    )
    np.testing.assert_array_equal(np.concatenate(one), np.concatenate(two))
    assert len(one) == 16


def test_skip_reuses_finished_chunks():
    calls = []
    done = {0: np.array([-1.0])}
    out = map_chunks(
        _work,
        10,
        compute=section("compute", n_jobs=1, chunk_size=5),
        seed=0,
        args=(1.0,),
        skip=lambda i: (calls.append(i), done.get(i))[1],
    )
    assert calls == [0, 1]
    assert out[0].tolist() == [-1.0] and len(out[1]) == 5


def test_unknown_backend():
    with pytest.raises(ConfigError, match="backends are"):
        bad = section("compute", backend="mpi", n_jobs=2)
        map_chunks(_work, 10, compute=bad, seed=0, args=(1.0,))


def test_local_dask_cluster_matches_loky():
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    try:
        compute = section(
            "compute", backend="dask", n_jobs=2, chunk_size=64, address=cluster.scheduler_address
        )
        dask_out = map_chunks(_work, 500, compute=compute, seed=9, args=(3.0,))
    finally:
        cluster.close()
    loky_out = map_chunks(
        _work, 500, compute=section("compute", n_jobs=2, chunk_size=64), seed=9, args=(3.0,)
    )
    np.testing.assert_array_equal(np.concatenate(dask_out), np.concatenate(loky_out))


_HELD: list[np.ndarray] = []  # a worker's memory, grown on its later tasks


def _grow(lo: int, hi: int, seed: int) -> int:
    """Hold 400 MB more from a worker's second task on, and outlast loky's 1 s between checks."""
    import os
    import time

    if _HELD:
        _HELD.append(np.ones(50_000_000))
        time.sleep(1.2)
    _HELD.append(np.zeros(0))
    return os.getpid()


@pytest.mark.slow
def test_a_worker_replaced_for_its_memory_is_not_a_warning():
    """loky replaces a worker whose memory grew by more than 300 MB since its first task and
    warns; map_chunks keeps that quiet (the results are the same), and only that warning."""
    import warnings

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        pids = map_chunks(_grow, 8, compute=section("compute", n_jobs=2, chunk_size=1), seed=0)
        warnings.warn("another warning", UserWarning, stacklevel=1)
    assert len(set(pids)) > 2, "a worker must have been replaced for the test to mean much"
    assert [str(w.message) for w in seen] == ["another warning"]
