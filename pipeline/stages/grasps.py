"""``grasps`` stage: force-closure grasps of one gripper on one object.

Reads ``data/processed/mesh/<object>/`` and the gripper config; writes
``data/processed/grasps/<gripper>/<object>/grasps.parquet`` (table ``grasps``, metadata: gripper,
object, mu, parameters and the per-step candidate counts) and the time to
``reports/timings/grasps/<gripper>/<object>.json``. Parameters: the ``grasps:`` section, the
scale's ``n_surface_samples`` / ``n_rotations``, the object's ``mu``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
import polars as pl
import trimesh

from pipeline import catalog, io, schemas
from pipeline.config import Config, GraspsStageConfig, ScaleConfig
from pipeline.errors import ConfigError
from pipeline.geometry.grasps import GraspParams, GraspSet, plan_grasps
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.robot.gripper import Gripper
from pipeline.seeds import rng
from pipeline.timing import timed

log = logging.getLogger(__name__)


@dataclass
class GraspsResult:
    table: pl.DataFrame  # table "grasps"
    metadata: dict[str, Any]
    grasps: GraspSet


def grasp_params(
    params: GraspsStageConfig, scale: ScaleConfig, mu: float, object_name: str = "object"
) -> GraspParams:
    """Planner parameters from the configs; :class:`ConfigError` for invalid values."""
    if not mu > 0.0:
        raise ConfigError(
            f"object '{object_name}': friction coefficient mu must be > 0 (Coulomb, pad/object), "
            f"got {mu}"
        )
    n_samples = params.n_samples if params.n_samples is not None else scale.n_surface_samples
    n_rotations = params.n_rotations if params.n_rotations is not None else scale.n_rotations
    if n_samples < 1 or n_rotations < 1:
        raise ConfigError(
            f"grasps: n_samples and n_rotations must be >= 1, got {n_samples} and {n_rotations}"
        )
    if params.pos_tol_m < 0 or params.rot_tol_deg < 0 or not 0 <= params.com_weight <= 1:
        raise ConfigError("grasps: pos_tol_m, rot_tol_deg must be >= 0 and com_weight in [0, 1]")
    step = params.closing_step_m
    if step is not None and not step > 0.0:
        raise ConfigError(
            f"grasps.closing_step_m must be > 0 (metres) or null (no closing sweep), got {step}"
        )
    return GraspParams(
        mu=float(mu),
        n_samples=int(n_samples),
        n_rotations=int(n_rotations),
        pos_tol_m=params.pos_tol_m,
        rot_tol_rad=float(np.radians(params.rot_tol_deg)),
        com_weight=params.com_weight,
        pad_tol_m=params.pad_tol_m,
        max_hits=params.max_hits,
        closing_step_m=None if step is None else float(step),
    )


def to_table(grasps: GraspSet) -> pl.DataFrame:
    """The ``grasps`` table of a :class:`GraspSet` (grasp_id = rank, best first)."""
    cols = schemas.GRASPS.columns
    n = len(grasps)
    data = {
        "grasp_id": np.arange(n, dtype=np.int32),
        "obj_T_grasp": grasps.obj_T_grasp.reshape(n, 4, 4),
        "jaw_width_m": grasps.jaw_width_m,
        "contact_a": grasps.contact_a.reshape(n, 3),
        "contact_b": grasps.contact_b.reshape(n, 3),
        "normal_a": grasps.normal_a.reshape(n, 3),
        "normal_b": grasps.normal_b.reshape(n, 3),
        "quality": grasps.quality,
    }
    return pl.DataFrame([pl.Series(k, np.asarray(v), dtype=cols[k]) for k, v in data.items()])


def compute(
    mesh: trimesh.Trimesh,
    parts: list[tuple[np.ndarray, np.ndarray]],
    com_m: np.ndarray,
    gripper: Gripper,
    params: GraspParams,
    generator: np.random.Generator,
    object_name: str = "object",
) -> GraspsResult:
    """Plan the grasps and build the table; warns (log) when no grasp is found."""
    grasps = plan_grasps(mesh, parts, com_m, gripper, params, generator)
    stats = grasps.stats
    if len(grasps) == 0:
        if stats["n_pairs_in_stroke"] == 0:
            log.warning(
                "grasps %s/%s: no opposite contacts fit the stroke (jaw %.3f-%.3f m incl. "
                "clearance %.3f m); the smallest contact distance is %.4f m: writing an empty "
                "grasps table",
                gripper.name,
                object_name,
                gripper.stroke_min_m,
                gripper.stroke_max_m,
                gripper.clearance_m,
                stats["min_contact_distance_m"],
            )
        else:
            log.warning(
                "grasps %s/%s: no grasp survived (candidates per step: %s): writing an empty "
                "grasps table",
                gripper.name,
                object_name,
                stats,
            )
    metadata = {
        "gripper": gripper.name,
        "object": object_name,
        "mu": params.mu,
        "n_samples": params.n_samples,
        "n_rotations": params.n_rotations,
        "stats": {k: (None if v != v else v) for k, v in stats.items()},  # NaN -> null
    }
    return GraspsResult(to_table(grasps), metadata, grasps)


def run(cfg: Config) -> None:
    assert cfg.object is not None and cfg.gripper is not None
    obj, gripper = cfg.object.name, cfg.gripper.name
    params = grasp_params(cfg.grasps, cfg.scale, cfg.object.mu, obj)
    g = Gripper.from_config(cfg.gripper)
    out = catalog.path(cfg, "grasps")
    with timed(cfg, "grasps", gripper, obj) as info:
        data = load_mesh_outputs(cfg, obj)
        result = compute(
            data.mesh, data.parts, data.com_m, g, params, rng(cfg, "grasps", gripper, obj), obj
        )
        io.write_table(result.table, "grasps", out, metadata=result.metadata)
        info.update(result.metadata["stats"])
    log.info("grasps %s/%s: %d grasps -> %s", gripper, obj, len(result.grasps), out)
