"""Chunked parallel map through joblib: loky locally, dask or ray on a cluster.

>>> results = map_chunks(work, n_items=10_000, args=(spec,), compute=cfg.compute,
...                      seed=chunk_seed_base, desc="ikcd nextage/ttube", progress=True)

``work(lo, hi, seed, *args)`` handles items ``lo:hi`` and returns anything picklable; results come
back in chunk order whatever the backend or worker count, so tables built from them are
byte-identical with 1 or N workers. Each chunk gets its own integer seed derived from ``seed`` and
the chunk index. Ship configs and arrays in ``args``, never pinocchio/coal/OMPL objects: workers
rebuild heavy models and cache them per process (``functools.lru_cache`` in the loaders).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

import numpy as np
from joblib import Parallel, delayed, effective_n_jobs, parallel_config

from pipeline.config import ComputeConfig
from pipeline.errors import ConfigError
from pipeline.progress import Progress

log = logging.getLogger(__name__)
T = TypeVar("T")
BACKENDS = ("loky", "dask", "ray", "sequential")
# Backends whose joblib integration cannot stream results one by one, and the wave size there.
WAVE_BACKENDS = ("ray",)
WAVE_PER_WORKER = 4
# loky's check for leaking workers: a worker whose memory grew by more than 300 MB after its
# first task (loky.process_executor._MAX_MEMORY_LEAK_SIZE) is stopped and replaced, and loky
# warns "A worker stopped while some jobs were given to the executor. This can be caused by a
# too short worker timeout or by a memory leak." The hand-over stage's workers do hold that much
# by design (each pair's robot and seed tables, built once per process and cached): the
# replacement rebuilds them and the results are the same, so a normal run is quiet about it. A
# worker that dies is another matter (joblib raises TerminatedWorkerError) and is not hidden.
WORKER_REPLACED = "A worker stopped while some jobs were given to the executor"


def chunk_bounds(n_items: int, chunk_size: int) -> list[tuple[int, int]]:
    """``[(lo, hi), ...]`` covering ``range(n_items)`` in order."""
    if chunk_size <= 0:
        raise ConfigError(f"compute.chunk_size must be positive, got {chunk_size}")
    return [(lo, min(lo + chunk_size, n_items)) for lo in range(0, n_items, chunk_size)]


def chunk_seed(seed: int, index: int) -> int:
    """A 63-bit seed for chunk ``index`` of a run seeded with ``seed``."""
    digest = hashlib.sha256(f"{seed}/{index}".encode()).digest()
    return int.from_bytes(digest[:8], "little") >> 1


@contextlib.contextmanager
def backend(compute: ComputeConfig) -> Iterator[int]:
    """Activate the configured joblib backend; yields the number of jobs to ask for."""
    name = compute.backend
    if name not in BACKENDS:
        raise ConfigError(f"unknown compute.backend '{name}'; backends are: {', '.join(BACKENDS)}")
    if name in ("sequential",) or compute.n_jobs == 1:
        yield 1
        return
    if name == "loky":
        with parallel_config(backend="loky", n_jobs=compute.n_jobs):
            yield compute.n_jobs
        return
    if name == "dask":
        try:
            from dask.distributed import Client
        except ImportError:
            raise ConfigError(
                "compute=dask needs dask.distributed: pip install -e '.[cluster]'"
            ) from None
        client = Client(compute.address) if compute.address else Client(processes=True)
        try:
            with parallel_config(backend="dask", n_jobs=compute.n_jobs):
                yield compute.n_jobs
        finally:
            client.close()
        return
    try:
        import ray
        from ray.util.joblib import register_ray
    except ImportError:
        raise ConfigError("compute=ray needs ray: pip install -e '.[cluster]'") from None
    register_ray()
    started = not ray.is_initialized()
    if started:
        ray.init(address=compute.address, include_dashboard=False, log_to_driver=False)
    try:
        with parallel_config(backend="ray", n_jobs=compute.n_jobs):
            yield compute.n_jobs
    finally:
        if started:
            ray.shutdown()


def map_chunks(
    fn: Callable[..., T],
    n_items: int,
    *,
    compute: ComputeConfig,
    seed: int,
    args: Sequence[Any] = (),
    desc: str = "",
    progress: bool = False,
    chunk_size: int | None = None,
    skip: Callable[[int], T | None] | None = None,
    on_result: Callable[[int, T], None] | None = None,
) -> list[T]:
    """Run ``fn(lo, hi, chunk_seed, *args)`` over chunks of ``range(n_items)``, in order.

    ``progress``: report ``done/total, rate, ETA`` (:class:`pipeline.progress.Progress`: a bar on a
    terminal, a plain line every 30 s in a log). ``skip(index)`` may return an already-finished
    chunk's result (resuming a killed run); such chunks are not recomputed.
    ``on_result(index, result)`` sees each computed chunk as it arrives (to store it for resuming).
    """
    bounds = chunk_bounds(n_items, chunk_size or compute.chunk_size)
    results: list[T | None] = [None] * len(bounds)
    todo = []
    for i in range(len(bounds)):
        done = skip(i) if skip is not None else None
        if done is None:
            todo.append(i)
        else:
            results[i] = done
    n_done = len(bounds) - len(todo)
    bar = Progress(len(bounds), desc, enabled=progress, initial=n_done, unit="chunks")
    with bar, backend(compute) as n_jobs, _quiet_worker_replacement():
        calls = [delayed(fn)(*bounds[i], chunk_seed(seed, i), *args) for i in todo]
        if n_jobs == 1:
            outputs: Iterator[T] = (f(*a, **kw) for f, a, kw in calls)
        else:
            outputs = _stream(calls, n_jobs, waves=compute.backend in WAVE_BACKENDS)
        for i, out in zip(todo, outputs, strict=True):
            results[i] = out
            if on_result is not None:
                on_result(i, out)
            bar.update(1)
    log.debug("%s: %d chunks (%d computed)", desc, len(bounds), len(todo))
    return results  # type: ignore[return-value]  # every slot is filled above


@contextlib.contextmanager
def _quiet_worker_replacement() -> Iterator[None]:
    """Ignore loky's warning that it replaced a worker (:data:`WORKER_REPLACED`) inside the
    block. Warnings filters are process-wide, so this also covers loky's manager thread, which
    issues it."""
    with warnings.catch_warnings():
        warnings.filterwarnings(
            "ignore", message=WORKER_REPLACED, category=UserWarning, module="joblib.externals.loky"
        )
        yield


def _stream(calls: list[Any], n_jobs: int, *, waves: bool) -> Iterator[Any]:
    """Results of ``calls`` in order, each as soon as it (or its wave) is done.

    joblib streams results from loky and dask; its ray backend cannot (``return_as="generator"``
    is refused), so there the calls run in waves of a few per worker, and finished chunks still
    reach ``on_result`` long before the end.
    """
    if not waves:
        yield from Parallel(n_jobs=n_jobs, return_as="generator")(calls)
        return
    size = WAVE_PER_WORKER * max(1, effective_n_jobs(n_jobs))
    with Parallel(n_jobs=n_jobs) as parallel:  # one pool (one set of workers) for every wave
        for lo in range(0, len(calls), size):
            yield from parallel(calls[lo : lo + size])


def fingerprint(*parts: object) -> str:
    """A short hash of a run's inputs (arrays by bytes, the rest as JSON): names its chunks."""
    h = hashlib.sha256()
    for p in parts:
        if isinstance(p, np.ndarray):
            h.update(np.ascontiguousarray(p).tobytes())
        else:
            h.update(json.dumps(p, sort_keys=True, default=str).encode())
    return h.hexdigest()[:16]
