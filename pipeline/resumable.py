"""The heavy stages' map: chunked, parallel, resumable after a kill, stopped early when it will
not fit in memory, and stopped with one line when nothing it found is feasible.

``ikcd`` and ``handover`` run for minutes to an hour at the paper's scale; they call it as::

    with resume_folder(out_dir) as partial:  # <out_dir>/.partial, removed once the block ends
        parts = resumable_map(solve_chunk, n, args=(spec,), resume=partial, key=(...inputs...),
                              compute=cfg.compute, seed=cfg.seed, chunk_size=..., desc=...)
        ...build the tables, require_feasible(counts, ...)...
        ...write the tables...

Each finished chunk (a dict of arrays) is saved under ``<partial>/<label>-<fingerprint(key)>/``
as it arrives, so a killed run resumes without recomputing it; the fingerprint of the run's
inputs keeps a changed run from picking up chunks of another. With a :class:`Budget` the map
projects, from the bytes of the chunks in so far, what the stage will hold at the end and stops
with a :class:`~pipeline.errors.ResourceError` (the chunks kept) before the kernel would kill it.
The results are those of :func:`~pipeline.parallel.map_chunks`: in chunk order, the same bytes
with any worker count, chunking or resume.
"""

from __future__ import annotations

import contextlib
import shutil
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pipeline import io
from pipeline.config import ComputeConfig
from pipeline.errors import ConfigError
from pipeline.memory import MemoryBudget, held_bytes
from pipeline.parallel import chunk_bounds, fingerprint, map_chunks
from pipeline.robot.diagnose import why_empty
from pipeline.vocab import OK

if TYPE_CHECKING:
    from pipeline.robot.robot import Robot

PARTIAL = ".partial"  # a stage's folder of finished chunks, inside its output folder

Chunk = dict[str, np.ndarray]


class ResumableChunks:
    """Finished chunks of one run as ``.npz`` files, so a killed run resumes without them."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder

    def _path(self, index: int) -> Path:
        return self.folder / f"chunk_{index:06d}.npz"

    def load(self, index: int) -> Chunk | None:
        path = self._path(index)
        if not path.exists():
            return None
        try:
            with np.load(path) as data:
                return {k: data[k] for k in data.files}
        except Exception:  # a chunk file cut short by a kill: recompute it
            return None

    def save(self, index: int, result: Chunk) -> None:
        with io.atomic_path(self._path(index)) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, **result)


@dataclass(frozen=True)
class Budget:
    """A stage that holds every chunk's arrays until it builds its tables: its peak memory per
    byte held (measured per stage), and what the user can do when that will not fit."""

    peak_per_held: float
    fix: str


@contextlib.contextmanager
def resume_folder(out_dir: Path) -> Iterator[Path]:
    """``out_dir/.partial``, for the chunks of the run inside the block; removed when the block
    ends without an error (the stage's tables written), kept for resuming when it raises."""
    folder = out_dir / PARTIAL
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


def resumable_map(
    fn: Callable[..., Chunk],
    n_items: int,
    *,
    compute: ComputeConfig,
    seed: int,
    chunk_size: int,
    args: Sequence[Any] = (),
    desc: str = "",
    progress: bool = False,
    resume: Path | None = None,
    key: Sequence[object] = (),
    label: str = "",
    budget: Budget | None = None,
) -> list[Chunk]:
    """:func:`~pipeline.parallel.map_chunks` of ``fn(lo, hi, chunk_seed, *args)`` (a dict of
    arrays per chunk), with its chunks kept under ``resume`` (None: not kept) in a folder
    named by ``label`` and :func:`~pipeline.parallel.fingerprint` of ``key`` (everything the
    chunks depend on), and reused from there. ``budget``: raise
    :class:`~pipeline.errors.ResourceError` (``desc``: needs about ... GB ...; ``budget.fix``)
    once the chunks in project past the memory available (``compute.memory_check=false``:
    never)."""
    chunks = None
    if resume is not None:
        name = fingerprint(*key)
        chunks = ResumableChunks(resume / (f"{label}-{name}" if label else name))
    memory = None
    if budget is not None:
        n_chunks = len(chunk_bounds(n_items, chunk_size))
        peak = budget.peak_per_held if compute.memory_check else 0.0
        memory = MemoryBudget(desc, n_chunks, peak, budget.fix)

    def resumed(i: int) -> Chunk | None:
        got = chunks.load(i) if chunks is not None else None
        if got is not None and memory is not None:
            memory.add(held_bytes(got))
        return got

    def keep(i: int, got: Chunk) -> None:
        if chunks is not None:
            chunks.save(i, got)
        if memory is not None:
            memory.add(held_bytes(got))

    return map_chunks(
        fn,
        n_items,
        compute=compute,
        seed=seed,
        args=args,
        desc=desc,
        progress=progress,
        chunk_size=chunk_size,
        skip=resumed,
        on_result=keep,
    )


def require_feasible(
    counts: dict[str, int],
    *,
    robot: Robot,
    desc: str,
    what: str,
    allow_empty: bool,
    switch: str,
) -> None:
    """Raise :class:`~pipeline.errors.ConfigError` when rows were checked (``counts``: status ->
    rows) and none is ``ok``, unless ``allow_empty``: one line, ``<desc>: no feasible <what> for
    either arm: <why_empty> (<switch>)``, e.g. ``ikcd nextage/ttube: no feasible (pose, grasp)
    for either arm: 100 % out_of_reach (...): ... (ikcd.allow_empty=true writes the empty
    table)``."""
    if sum(counts.values()) and not counts.get(OK) and not allow_empty:
        raise ConfigError(
            f"{desc}: no feasible {what} for either arm: {why_empty(counts, robot)} ({switch})"
        )
