"""A stage run's wall time and peak memory, written to ``reports/timings/`` when it succeeds."""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from pipeline import io
from pipeline.config import Config
from pipeline.memory import peak_rss_bytes
from pipeline.paths import timing_path

log = logging.getLogger(__name__)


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
