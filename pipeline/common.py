"""What every stage shares: output paths, timings, seeded random generators, mesh inputs."""

from __future__ import annotations

import hashlib
import logging
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from pipeline import io
from pipeline.config import Config

log = logging.getLogger(__name__)


def processed_dir(cfg: Config, stage: str, *key: str) -> Path:
    """``data/processed/<stage>/<key...>/``."""
    return Path(cfg.paths.processed, stage, *key)


def timing_path(cfg: Config, stage: str, *key: str) -> Path:
    """``reports/timings/<stage>/<key...>.json`` (never a dependency of another stage)."""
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
    """Progress bars only when asked for and stderr is a terminal."""
    return bool(cfg.progress) and sys.stderr.isatty()


@contextmanager
def timed(cfg: Config, stage: str, *key: str, **extra: Any) -> Iterator[dict[str, Any]]:
    """Time a stage run and write ``reports/timings/<stage>/<key>.json`` when it succeeds.

    The yielded dict may be filled with more numbers (counts) to store beside the time.
    """
    info: dict[str, Any] = dict(extra)
    t0 = time.perf_counter()
    yield info
    info["wall_s"] = round(time.perf_counter() - t0, 4)
    io.write_json(timing_path(cfg, stage, *key), {"stage": stage, "key": "/".join(key), **info})
    log.info("%s %s: %.2f s", stage, "/".join(key), info["wall_s"])


