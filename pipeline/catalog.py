"""The table catalogue: which stage writes each table, under which keys, in which file.

Every table of :mod:`pipeline.schemas` lives at
``<paths.processed>/<stage>/<key...>/<file>``, with the key axes in the order below (the
``online_timings`` table, which holds wall times, lives under ``<paths.reports>/timings/``
instead: git-ignored and neither a DVC output nor a dependency, so that its wall times never
reach ``dvc.lock`` and rerunning a stage by hand makes nothing stale; the ``report`` stage reads
it for Table I only). Stages and tools read and locate tables only through here::

    catalog.read(cfg, "ikcd")                       # the composed robot and object
    catalog.read(cfg, "grasps", gripper="robotiq85", object="ttube")
    catalog.path(cfg, "nodes", robot="nextage", object="ttube")

A key not given is taken from the composed config (``cfg.robot.name``, ``cfg.object.name``,
``cfg.gripper.name``). The query-time stages' tables (queries, execution) of a run in another
cell than the empty table live under ``<object>@<scene key>`` (:func:`scene_key`): a scene run
never overwrites the default dataset's tables.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import polars as pl

from pipeline import io
from pipeline.config import Config
from pipeline.errors import ConfigError


@dataclass(frozen=True)
class Entry:
    stage: str
    axes: tuple[str, ...]  # key axes, in path order
    file: str
    under: str = "processed"  # "processed" or "reports" (wall-time tables)


_O, _RO, _GO = ("object",), ("robot", "object"), ("gripper", "object")
_ROT = ("robot", "object", "task")
TABLES: dict[str, Entry] = {
    "objects": Entry("mesh", _O, "objects.parquet"),
    "convex_parts": Entry("mesh", _O, "convex_parts.parquet"),
    "placements": Entry("placements", _O, "placements.parquet"),
    "grasps": Entry("grasps", _GO, "grasps.parquet"),
    "poses": Entry("poses", _RO, "poses.parquet"),
    "placement_grasps": Entry("poses", _RO, "placement_grasps.parquet"),
    "ikcd": Entry("ikcd", _RO, "ikcd.parquet"),
    "table_rest": Entry("ikcd", _RO, "table_rest.parquet"),
    "handover_poses": Entry("handover", _RO, "handover_poses.parquet"),
    "handover_grasps": Entry("handover", _RO, "handover_grasps.parquet"),
    "handover_pairs": Entry("handover", _RO, "handover_pairs.parquet"),
    "nodes": Entry("graph", _RO, "nodes.parquet"),
    "edges": Entry("graph", _RO, "edges.parquet"),
    "plan": Entry("plan", _ROT, "plan.parquet"),  # task: the plan tool's task_key
    "tasks": Entry("queries", _RO, "tasks.parquet"),
    "results": Entry("queries", _RO, "results.parquet"),
    "plans": Entry("queries", _RO, "plans.parquet"),
    "trajectories": Entry("queries", _RO, "trajectories.parquet"),
    "online_timings": Entry("queries", _RO, "", under="reports"),
    "execution": Entry("execution", _RO, "execution.parquet"),
    "timed_trajectories": Entry("execution", _RO, "timed.parquet"),
}
# files of a stage's output folder that are not tables
FILES: dict[str, Entry] = {
    "mesh.stl": Entry("mesh", _O, "mesh.stl"),
    "plan.png": Entry("plan", _ROT, "plan.png"),  # the plan's keyframe strip
}


# the stages whose tables depend on the cell at query time (``scene=``, ``queries.scene``): a
# scene run's tables go under ``<object>@<scene key>``, never over the empty cell's
SCENE_STAGES = ("queries", "execution")


def scene_key(cfg: Config) -> str:
    """The cell a query-time table was computed in: '' for the empty table with no random
    boxes (the default dataset's, at the plain paths), else the scene's name and/or
    ``boxes<K>`` (``queries.scene=random queries.n_obstacles=K``), e.g. ``clutter``,
    ``boxes10``, ``shelf-boxes5``."""
    name = getattr(getattr(cfg, "scene", None), "name", None) or "empty"
    parts = [] if name == "empty" else [name]
    q = getattr(cfg, "queries", None)
    if q is not None and q.scene == "random":
        parts.append(f"boxes{q.n_obstacles}")
    return "-".join(parts)


def scene_object(cfg: Config, obj: str | None = None) -> str:
    """The object key of the query-time tables: ``<object>`` or ``<object>@<scene key>``."""
    name = obj if obj is not None else _key(cfg, "object", {})
    key = scene_key(cfg)
    return f"{name}@{key}" if key else name


def _scene_keys(cfg: Config, stage: str, axes: tuple[str, ...], keys: dict[str, str]) -> dict:
    if stage not in SCENE_STAGES or "object" not in axes or not scene_key(cfg):
        return keys
    return {**keys, "object": scene_object(cfg, _key(cfg, "object", keys))}


def _key(cfg: Config, axis: str, keys: dict[str, str]) -> str:
    if axis in keys:
        return str(keys[axis])
    section: Any = getattr(cfg, axis)
    if section is None:
        raise ConfigError(f"no {axis} chosen: give {axis}=<name>")
    return str(section.name)


def stage_dir(cfg: Config, stage: str, axes: tuple[str, ...], **keys: str) -> Path:
    """``<paths.processed>/<stage>/<key...>/``: a stage's output folder for one key (a query-time
    stage's object key carries the scene: :func:`scene_object`)."""
    keys = _scene_keys(cfg, stage, axes, keys)
    return Path(cfg.paths.processed, stage, *(_key(cfg, a, keys) for a in axes))


def path(cfg: Config, table: str, **keys: str) -> Path:
    """Where ``table`` lives for the given (or composed) keys."""
    e = TABLES.get(table) or FILES[table]
    if e.under == "reports":
        keys = _scene_keys(cfg, e.stage, e.axes, keys)
        *head, last = (_key(cfg, a, keys) for a in e.axes)
        return Path(cfg.paths.reports, "timings", e.stage, *head, f"{last}.parquet")
    return stage_dir(cfg, e.stage, e.axes, **keys) / e.file


def output_dir(cfg: Config, stage: str, **keys: str) -> Path:
    """The output folder of ``stage`` (the one ``dvc.yaml`` declares) for the given keys."""
    axes = next(e.axes for e in TABLES.values() if e.stage == stage and e.under == "processed")
    return stage_dir(cfg, stage, axes, **keys)


def read(
    cfg: Config,
    table: str,
    where: tuple[str, Any] | None = None,
    columns: Sequence[str] | None = None,
    **keys: str,
) -> pl.DataFrame:
    """Read and validate ``table`` (:func:`pipeline.io.read_table`; ``where``: only the rows
    whose column equals a value; ``columns``: only these columns)."""
    return io.read_table(path(cfg, table, **keys), table, where, columns)


def count_rows(cfg: Config, table: str, **keys: str) -> int:
    """The number of rows of ``table`` (from the file's footer)."""
    return io.count_rows(path(cfg, table, **keys), table)


def read_metadata(cfg: Config, table: str, **keys: str) -> dict[str, Any]:
    """The metadata stored with ``table``."""
    return io.read_metadata(path(cfg, table, **keys), table)
