"""What every stage shares: output paths, timings, progress, seeded random generators."""

from __future__ import annotations

import hashlib
import logging
import sys
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from pipeline import io
from pipeline.config import Config
from pipeline.errors import ResourceError

log = logging.getLogger(__name__)
T = TypeVar("T")
# a plain progress line at most this often (seconds) when the output is not a terminal
PROGRESS_EVERY_S = 30.0


def processed_dir(cfg: Config, stage: str, *key: str) -> Path:
    """``data/processed/<stage>/<key...>/``."""
    return Path(cfg.paths.processed, stage, *key)


def timing_path(cfg: Config, stage: str, *key: str) -> Path:
    """``reports/timings/<stage>/<key...>.json``: git-ignored, not a DVC output or dependency."""
    *head, last = key
    return Path(cfg.paths.reports, "timings", stage, *head, f"{last}.json")


def project_path(path: str) -> Path:
    """A config path: absolute, or relative to the working directory (the project root)."""
    return Path(path).expanduser()


def rng(cfg: Config, stage: str, *keys: object) -> np.random.Generator:
    """A generator derived from (seed, stage, keys...): same inputs, same draws, any process."""
    text = "/".join([str(cfg.seed), stage, *map(str, keys)])
    digest = hashlib.sha256(text.encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


def show_progress(cfg: Config) -> bool:
    """Whether long loops report progress (``progress=false`` turns it off): a tqdm bar on a
    terminal, a periodic plain line otherwise (:class:`Progress`)."""
    return bool(cfg.progress)


def on_terminal() -> bool:
    """Both stdout (the log) and stderr (where tqdm draws) are terminals."""
    return sys.stdout.isatty() and sys.stderr.isatty()


def duration(seconds: float) -> str:
    """``42 s``, ``3 min 05 s``, ``1 h 02 min``: a wall time or an ETA a user reads."""
    s = int(round(seconds))
    if s < 60:
        return f"{seconds:.1f} s" if seconds < 10 else f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


class Progress:
    """Progress of a loop a user waits for: ``done/total, rate, ETA``.

    A tqdm bar on a terminal; otherwise (a log, CI, ``nohup``, a notebook) a plain line through
    logging at most every ``every_s`` seconds and one at the end, e.g.
    ``ikcd nextage/ttube right: 120/400 (30%), 2.1/s, 57 s elapsed, ETA 2 min 13 s``.
    ``initial`` items were done before (a resumed run); the rate counts only the new ones.
    """

    def __init__(
        self,
        total: int,
        desc: str,
        *,
        enabled: bool = True,
        initial: int = 0,
        unit: str = "",
        every_s: float | None = None,
        terminal: bool | None = None,
    ) -> None:
        self.total, self.desc, self.done, self.unit = total, desc, initial, unit
        self._initial, self._every = initial, PROGRESS_EVERY_S if every_s is None else every_s
        self._t0 = self._last = time.perf_counter()
        self._lines = enabled and not (on_terminal() if terminal is None else terminal)
        self._bar = None
        if enabled and not self._lines:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=total, desc=desc, initial=initial, unit=unit or "it")

    def update(self, n: int = 1) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
        elif self._lines and time.perf_counter() - self._last >= self._every:
            self._line()

    def line(self) -> str:
        """The plain progress line for the current state."""
        elapsed = time.perf_counter() - self._t0
        new = self.done - self._initial
        rate = new / elapsed if elapsed > 0 else 0.0
        unit = f" {self.unit}" if self.unit else ""
        pct = f" ({100 * self.done / self.total:.0f}%)" if self.total else ""
        text = f"{self.desc}: {self.done}/{self.total}{unit}{pct}, {rate:.3g}/s"
        text += f", {duration(elapsed)} elapsed"
        if self.done < self.total:
            eta = duration((self.total - self.done) / rate) if rate > 0 else "?"
            text += f", ETA {eta}"
        return text

    def _line(self) -> None:
        self._last = time.perf_counter()
        log.info("%s", self.line())

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        elif self._lines and self.total and self.done > self._initial:
            self._line()
        self._lines, self._bar = False, None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def progress(
    items: Iterable[T], desc: str, *, enabled: bool = True, total: int | None = None, unit: str = ""
) -> Iterator[T]:
    """``items`` with a :class:`Progress` (``total`` defaults to ``len(items)``)."""
    n = total if total is not None else len(items)  # type: ignore[arg-type]
    with Progress(n, desc, enabled=enabled, unit=unit) as bar:
        for item in items:
            yield item
            bar.update()


@contextmanager
def timed(cfg: Config, stage: str, *key: str, **extra: Any) -> Iterator[dict[str, Any]]:
    """Time a stage run and write ``reports/timings/<stage>/<key>.json`` when it succeeds.

    The yielded dict may be filled with more numbers (counts) to store beside the time.
    """
    info: dict[str, Any] = dict(extra)
    t0 = time.perf_counter()
    yield info
    info["wall_s"] = round(time.perf_counter() - t0, 4)
    info["peak_rss_gb"] = round(peak_rss_bytes() / 1e9, 3)  # this process's, so far
    io.write_json(timing_path(cfg, stage, *key), {"stage": stage, "key": "/".join(key), **info})
    log.info("%s %s: %.2f s", stage, "/".join(key), info["wall_s"])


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
