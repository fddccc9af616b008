"""What every stage shares: output paths, timings, seeded random generators, mesh inputs."""

from __future__ import annotations

import hashlib
import logging
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl
import trimesh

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


@dataclass
class MeshData:
    """The outputs of the ``mesh`` stage for one object (object frame, metres)."""

    name: str
    mesh: trimesh.Trimesh
    parts: list[tuple[np.ndarray, np.ndarray]]  # (vertices (k, 3) m, faces (f, 3))
    com_m: np.ndarray  # (3,)
    mass_kg: float
    inertia: np.ndarray  # (3, 3) kg m^2 about the COM


def load_mesh_outputs(cfg: Config, name: str) -> MeshData:
    """Read ``data/processed/mesh/<name>/`` (objects, convex_parts, mesh.stl)."""
    d = processed_dir(cfg, "mesh", name)
    obj = io.read_table(d / "objects.parquet", "objects").row(0, named=True)
    parts_df = io.read_table(d / "convex_parts.parquet", "convex_parts")
    parts = [
        (np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64))
        for v, f in zip(parts_df["vertices"].to_list(), parts_df["faces"].to_list(), strict=True)
    ]
    mesh = io.load_mesh_file(d / "mesh.stl")
    return MeshData(
        name=name,
        mesh=mesh,
        parts=parts,
        com_m=np.asarray(obj["com_m"], dtype=np.float64),
        mass_kg=float(obj["mass_kg"]),
        inertia=np.asarray(obj["inertia"], dtype=np.float64),
    )


def q_series(name: str, q: np.ndarray, ok: np.ndarray) -> pl.Series:
    """A ``List(Float64)`` column of joint configurations, null where ``ok`` is false.

    q: (n, dof) float64 rad; ok: (n,) bool. Built without a Python loop over rows.
    """
    if len(q) == 0:
        return pl.Series(name, [], dtype=pl.List(pl.Float64))
    flat = pl.Series(name, np.ascontiguousarray(q, dtype=np.float64)).cast(pl.List(pl.Float64))
    mask = pl.Series("ok", np.asarray(ok, dtype=bool))
    return pl.select(pl.when(mask).then(flat).otherwise(None).alias(name)).to_series()
