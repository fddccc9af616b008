"""Memory: this process's resident set, what the system has left, and a stage's budget check
(one line before a run that will not fit, not a kernel kill)."""

from __future__ import annotations

from typing import Any

import numpy as np

from pipeline.errors import ResourceError


def peak_rss_bytes() -> int:
    """The largest resident set of this process so far (bytes; Linux reports KiB)."""
    import resource

    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024


def current_rss_bytes() -> int:
    """This process's resident memory now, bytes (psutil)."""
    import psutil

    return int(psutil.Process().memory_info().rss)


def available_bytes() -> int:
    """Memory the system can still give processes without swapping (psutil), bytes."""
    import psutil

    return int(psutil.virtual_memory().available)


class MemoryBudget:
    """Stop a stage with one line when what it collects will not fit in memory.

    A stage that holds each of ``n_chunks`` chunks' results until it builds its tables calls
    :meth:`add` with each chunk's bytes. Its peak is about ``peak_per_held`` times what it
    holds (the tables and their writing; measured per stage). Once ``min_fraction`` of the
    chunks are in, the bytes are projected to all chunks; if the memory still to be taken,
    ``peak_per_held * projected - held``, exceeds what the system has available (``available``:
    a callable, for tests), :meth:`add` raises :class:`ResourceError` naming the job, the
    projection and ``fix``. Chunks already done stay where the stage keeps them (its resume
    folder), so the run can go on on a bigger machine.
    """

    def __init__(
        self,
        what: str,
        n_chunks: int,
        peak_per_held: float,
        fix: str,
        min_fraction: float = 0.05,
        available: Any = None,
    ) -> None:
        self.what, self.n_chunks, self.fix = what, max(1, n_chunks), fix
        self.peak_per_held = float(peak_per_held)
        self.min_chunks = max(1, int(np.ceil(min_fraction * self.n_chunks)))
        self.available = available or available_bytes
        self.held = self.chunks = 0

    def add(self, held_bytes: int) -> None:
        self.held += int(held_bytes)
        self.chunks += 1
        if self.chunks < self.min_chunks:
            return
        projected = self.held * self.n_chunks / self.chunks
        need = self.peak_per_held * projected - self.held
        basis = f"projected from {self.chunks} of {self.n_chunks} chunks"
        check_memory(self.what, need, basis, self.fix, self.available)


MEMORY_FIX = (
    "use a machine with more memory, or fewer hand-over poses or grasps upstream "
    "(scale.handover_lattice, scale.icosphere_level, scale.n_rolls, the grasp scale); "
    "compute.memory_check=false skips this check"
)


def check_memory(what: str, need: float, basis: str, fix: str, available: Any = None) -> None:
    """Raise :class:`ResourceError` (one line: ``what``, ``need`` bytes and its ``basis``, what
    is available, ``fix``) when ``need`` exceeds what the system has available."""
    have = (available or available_bytes)()
    if need > have:
        raise ResourceError(
            f"{what}: needs about {need / 1e9:.1f} GB more memory ({basis}), and "
            f"{have / 1e9:.1f} GB is available; {fix}"
        )


def held_bytes(result: dict[str, Any]) -> int:
    """The bytes of a chunk result's arrays."""
    return sum(int(v.nbytes) for v in result.values() if isinstance(v, np.ndarray))
