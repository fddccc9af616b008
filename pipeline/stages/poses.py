"""``poses`` stage: discretised object poses on the robot's table, and grasps that clear it.

Reads ``placements/<object>`` and ``grasps/<gripper>/<object>`` (the gripper of the robot's arms);
writes ``data/processed/poses/<robot>/<object>/``: ``poses.parquet`` (placement × yaw × grid cell)
and ``placement_grasps.parquet`` (does the open gripper clear the table, per placement and grasp).
Grid size and yaw count come from ``scale`` (``scale=paper``: 8 yaw × 5 × 6 cells).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
import polars as pl

from pipeline import catalog, io, schemas
from pipeline.config import Config
from pipeline.errors import ConfigError
from pipeline.geometry import poses as gp
from pipeline.inputs.robot import load_robot
from pipeline.robot.gripper import Gripper
from pipeline.timing import timed

log = logging.getLogger(__name__)


@dataclass
class PosesResult:
    poses: pl.DataFrame  # table "poses"
    placement_grasps: pl.DataFrame  # table "placement_grasps"
    metadata: dict[str, Any]


def compute(
    table_T_obj: np.ndarray,
    obj_T_grasp: np.ndarray,
    jaw_width_m: np.ndarray,
    gripper: Gripper,
    cfg: Config,
) -> PosesResult:
    """Poses and the table clearance of grasps. table_T_obj (p, 4, 4); obj_T_grasp (k, 4, 4)."""
    assert cfg.robot is not None
    table = cfg.robot.table
    try:
        cells = gp.table_cells(
            np.asarray(table.center_xy_m),
            np.asarray(table.size_xy_m),
            (cfg.scale.grid[0], cfg.scale.grid[1]),
            cfg.poses.table_margin_m,
        )
    except ValueError as exc:
        raise ConfigError(f"robot '{cfg.robot.name}': {exc}") from None
    tp = gp.table_poses(table_T_obj, cfg.scale.n_yaw, cells, table.height_m)
    cols = schemas.POSES.columns
    poses = pl.DataFrame(
        [
            pl.Series("pose_id", np.arange(len(tp.placement_id), dtype=np.int32), cols["pose_id"]),
            pl.Series("placement_id", tp.placement_id, cols["placement_id"]),
            pl.Series("yaw_idx", tp.yaw_idx, cols["yaw_idx"]),
            pl.Series("cell_ix", tp.cell_ix, cols["cell_ix"]),
            pl.Series("cell_iy", tp.cell_iy, cols["cell_iy"]),
            pl.Series("world_T_obj", tp.world_T_obj, cols["world_T_obj"]),
        ]
    )
    open_width = gripper.open_jaw(jaw_width_m)
    clear = gp.grasps_clear_table(
        gripper, table_T_obj, obj_T_grasp, open_width, cfg.poses.min_table_clearance_m
    )
    pid, gid = np.meshgrid(
        np.arange(len(table_T_obj), dtype=np.int32),
        np.arange(len(obj_T_grasp), dtype=np.int32),
        indexing="ij",
    )
    placement_grasps = pl.DataFrame(
        {
            "placement_id": pid.ravel(),
            "grasp_id": gid.ravel(),
            "status": np.where(clear.ravel(), "ok", "table_collision"),
        },
        schema=schemas.PLACEMENT_GRASPS.columns,
    )
    metadata = {
        "robot": cfg.robot.name,
        "gripper": gripper.name,
        "n_yaw": cfg.scale.n_yaw,
        "grid": list(cfg.scale.grid),
        "table_height_m": table.height_m,
    }
    return PosesResult(poses, placement_grasps, metadata)


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    assert cfg.gripper is not None
    robot, obj = cfg.robot.name, cfg.object.name
    load_robot(cfg.robot, cfg.gripper)  # a broken robot description fails here, not later
    placements = catalog.read(cfg, "placements")
    grasps = catalog.read(cfg, "grasps")
    with timed(cfg, "poses", robot, obj) as info:
        result = compute(
            placements["table_T_obj"].to_numpy().reshape(-1, 4, 4),
            grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4),
            grasps["jaw_width_m"].to_numpy(),
            Gripper.from_config(cfg.gripper),
            cfg,
        )
        with io.OutputSet() as out:
            out.table(result.poses, "poses", catalog.path(cfg, "poses"), result.metadata)
            out.table(
                result.placement_grasps,
                "placement_grasps",
                catalog.path(cfg, "placement_grasps"),
                result.metadata,
            )
        n_ok = int((result.placement_grasps["status"] == "ok").sum())
        info.update(n_poses=result.poses.height, n_placement_grasps_ok=n_ok)
    if len(placements) == 0 or len(grasps) == 0:
        log.warning(
            "poses %s/%s: %d placements and %d grasps: nothing downstream will be feasible",
            robot,
            obj,
            len(placements),
            len(grasps),
        )
    log.info(
        "poses %s/%s: %d poses, %d of %d placement-grasp pairs clear the table",
        robot,
        obj,
        result.poses.height,
        n_ok,
        result.placement_grasps.height,
    )
