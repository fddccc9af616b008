"""Progress a user can follow: a tqdm bar on a terminal, ``done/total, rate, ETA`` lines
in a log."""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Iterable, Iterator
from typing import TypeVar

from pipeline.config import Config

log = logging.getLogger(__name__)
T = TypeVar("T")
# a plain progress line at most this often (seconds) when the output is not a terminal
PROGRESS_EVERY_S = 30.0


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
