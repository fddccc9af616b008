"""``ikcd`` stage: for each arm, table pose and table-accessible grasp, IK at the grasp, the
pre-grasp and the lift, and collision checks of each configuration.

Reads ``poses/<robot>/<object>``, ``grasps/<gripper>/<object>`` and ``mesh/<object>`` (convex
parts); writes ``data/processed/ikcd/<robot>/<object>/ikcd.parquet`` and ``table_rest.parquet``
(whether the object at each table pose clears the robot at rest: the ``graph`` stage lets an arm
regrasp where it does not only at the opening it already has). Work is split into chunks
of grasps run in parallel (``compute``); inside a chunk, IK runs in waves over the table cells,
each wave seeded from the previous cell's solution of the same (placement, yaw, grasp). Finished
chunks are kept under ``.partial/`` so a killed run resumes where it stopped.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import polars as pl

from pipeline import catalog, io, schemas
from pipeline.columns import q_series
from pipeline.config import Config, GripperConfig, RobotConfig
from pipeline.feasibility.grips import KeyPoseParams, rest_status
from pipeline.feasibility.waves import table_feasibility_in_waves
from pipeline.inputs.feasibility import key_pose_params
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.robot import load_robot, robot_with_object
from pipeline.progress import show_progress
from pipeline.resumable import require_feasible, resumable_map, resume_folder
from pipeline.robot.gripper import Gripper
from pipeline.robot.robot import Robot
from pipeline.timing import timed
from pipeline.vocab import OK

log = logging.getLogger(__name__)


@dataclass
class Candidates:
    """Rows to check for one arm: pose × grasp pairs whose gripper clears the table."""

    pose_id: np.ndarray  # (m,) int32
    grasp_id: np.ndarray  # (m,) int32


def candidates(poses: pl.DataFrame, placement_grasps: pl.DataFrame) -> Candidates:
    """Join poses with the table-accessible grasps of their placement; sorted (grasp, pose)."""
    ok = placement_grasps.filter(pl.col("status") == "ok").select("placement_id", "grasp_id")
    rows = poses.select("pose_id", "placement_id").join(ok, on="placement_id", how="inner")
    rows = rows.sort("grasp_id", "pose_id")
    return Candidates(rows["pose_id"].to_numpy(), rows["grasp_id"].to_numpy())


@dataclass
class ChunkSpec:
    """Everything a worker needs, as plain data (no pinocchio/coal objects)."""

    robot: RobotConfig
    gripper: GripperConfig
    obj: str
    parts: list[tuple[np.ndarray, np.ndarray]]
    arm: str
    pose_id: np.ndarray
    grasp_id: np.ndarray
    world_T_obj: np.ndarray  # (n_poses, 4, 4)
    wave: np.ndarray  # (n_poses,) wave index (cell order) of each pose
    family: np.ndarray  # (n_poses,) poses differing only by table cell share a family
    obj_T_grasp: np.ndarray  # (n_grasps, 4, 4)
    jaw_m: np.ndarray  # (n_grasps,)
    open_jaw_m: np.ndarray  # (n_grasps,)
    params: KeyPoseParams
    group_bounds: np.ndarray  # row offsets of each grasp's block


def solve_chunk(lo: int, hi: int, seed: int, spec: ChunkSpec) -> dict[str, np.ndarray]:
    """Grasp groups ``lo:hi`` of ``spec``: statuses and configurations of their rows."""
    robot = robot_with_object(spec.robot, spec.gripper, spec.obj, spec.parts)
    r0, r1 = spec.group_bounds[lo], spec.group_bounds[hi]
    pose_id, grasp_id = spec.pose_id[r0:r1], spec.grasp_id[r0:r1]
    res = table_feasibility_in_waves(
        robot,
        spec.arm,
        spec.obj,
        spec.world_T_obj[pose_id],
        spec.obj_T_grasp[grasp_id],
        spec.jaw_m[grasp_id],
        spec.open_jaw_m[grasp_id],
        spec.params,
        wave=spec.wave[pose_id],
        family=spec.family[pose_id].astype(np.int64) * (int(grasp_id.max(initial=0)) + 1)
        + grasp_id,
    )
    return {
        "pose_id": pose_id,
        "grasp_id": grasp_id,
        "status": res.status,
        "q_grasp": res.q_grasp,
        "q_pregrasp": res.q_pregrasp,
        "q_lift": res.q_lift,
    }


def to_frame(arm: str, parts: list[dict[str, np.ndarray]]) -> pl.DataFrame:
    cols = schemas.IKCD.columns
    if not parts:
        return pl.DataFrame(schema=cols)
    cat = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    ok = cat["status"] == "ok"
    n = len(ok)

    return pl.DataFrame(
        [
            pl.Series("arm", [arm] * n, dtype=pl.String),
            pl.Series("pose_id", cat["pose_id"], dtype=cols["pose_id"]),
            pl.Series("grasp_id", cat["grasp_id"], dtype=cols["grasp_id"]),
            pl.Series("status", cat["status"].astype(str), dtype=pl.String),
            q_series("q_grasp", cat["q_grasp"], ok),
            q_series("q_pregrasp", cat["q_pregrasp"], ok),
            q_series("q_lift", cat["q_lift"], ok),
        ]
    )


def group_bounds(grasp_id: np.ndarray) -> np.ndarray:
    """Row offsets where each grasp's block starts (rows sorted by grasp), plus the end."""
    starts = np.flatnonzero(np.r_[True, grasp_id[1:] != grasp_id[:-1]]) if len(grasp_id) else []
    return np.r_[starts, len(grasp_id)].astype(np.int64)


def compute(
    cfg: Config,
    poses: pl.DataFrame,
    placement_grasps: pl.DataFrame,
    grasps: pl.DataFrame,
    parts: list[tuple[np.ndarray, np.ndarray]],
    resume: Path | None = None,
) -> tuple[pl.DataFrame, pl.DataFrame]:
    """The ``ikcd`` and ``table_rest`` tables of ``cfg``'s robot and object from its ``poses``,
    ``placement_grasps`` and ``grasps`` tables and the object's convex ``parts`` ((vertices,
    faces) pairs, object frame, metres). ``resume``: the folder where finished chunks are kept
    (None: not kept). Raises :class:`ConfigError` when no row is feasible for either arm
    (unless ``ikcd.allow_empty``)."""
    assert cfg.robot is not None and cfg.object is not None and cfg.gripper is not None
    desc = f"ikcd {cfg.robot.name}/{cfg.object.name}"
    frames = []
    for arm in cfg.robot.arms:
        spec = chunk_spec(cfg, arm, poses, placement_grasps, grasps, parts)
        chunks = resumable_map(
            solve_chunk,
            len(spec.group_bounds) - 1,
            compute=cfg.compute,
            seed=cfg.seed,
            chunk_size=cfg.ikcd.grasps_per_chunk,
            args=(spec,),
            desc=f"{desc} {arm}",
            progress=show_progress(cfg),
            resume=resume,
            key=(
                asdict(cfg.robot),
                arm,
                asdict(spec.params),
                spec.pose_id,
                spec.grasp_id,
                spec.world_T_obj,
                spec.obj_T_grasp,
                spec.jaw_m,
            ),
            label=arm,
        )
        frames.append(to_frame(arm, chunks))
    table = pl.concat(frames) if frames else pl.DataFrame(schema=schemas.IKCD.columns)
    require_feasible(
        status_counts(table),
        robot=load_robot(cfg.robot, cfg.gripper),
        desc=desc,
        what="(pose, grasp)",
        allow_empty=cfg.ikcd.allow_empty,
        switch="ikcd.allow_empty=true writes the empty table",
    )
    robot = robot_with_object(cfg.robot, cfg.gripper, cfg.object.name, parts)
    return table, rest_frame(robot, cfg.object.name, poses)


def chunk_spec(
    cfg: Config,
    arm: str,
    poses: pl.DataFrame,
    placement_grasps: pl.DataFrame,
    grasps: pl.DataFrame,
    parts: list[tuple[np.ndarray, np.ndarray]],
) -> ChunkSpec:
    """The workers' inputs for ``arm``: the candidate rows sorted by grasp, the table cell wave
    and the (placement, yaw) family of each pose, the grasps' frames and openings."""
    assert cfg.robot is not None and cfg.object is not None and cfg.gripper is not None
    cand = candidates(poses, placement_grasps)
    n_cells = int(poses["cell_iy"].max() or 0) + 1 if poses.height else 1
    wave = poses["cell_ix"].to_numpy() * n_cells + poses["cell_iy"].to_numpy()
    family = poses["placement_id"].to_numpy() * (cfg.scale.n_yaw + 1) + poses["yaw_idx"].to_numpy()
    jaw = grasps["jaw_width_m"].to_numpy()
    return ChunkSpec(
        robot=cfg.robot,
        gripper=cfg.gripper,
        obj=cfg.object.name,
        parts=parts,
        arm=arm,
        pose_id=cand.pose_id,
        grasp_id=cand.grasp_id,
        world_T_obj=poses["world_T_obj"].to_numpy().reshape(-1, 4, 4),
        wave=wave.astype(int),
        family=family.astype(np.int64),
        obj_T_grasp=grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4),
        jaw_m=jaw,
        open_jaw_m=Gripper.from_config(cfg.gripper).open_jaw(jaw),
        params=key_pose_params(cfg),
        group_bounds=group_bounds(cand.grasp_id),
    )


def status_counts(table: pl.DataFrame) -> dict[str, int]:
    """Rows per status, by status name."""
    return dict(table.group_by("status").len().sort("status").iter_rows())


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    assert cfg.gripper is not None
    robot_name, obj = cfg.robot.name, cfg.object.name
    load_robot(cfg.robot, cfg.gripper)  # fail early, in this process, on a bad description
    poses = catalog.read(cfg, "poses")
    placement_grasps = catalog.read(cfg, "placement_grasps")
    grasps = catalog.read(cfg, "grasps")
    mesh = load_mesh_outputs(cfg, obj)
    params = key_pose_params(cfg)
    with (
        timed(cfg, "ikcd", robot_name, obj) as info,
        resume_folder(catalog.output_dir(cfg, "ikcd")) as partial,
    ):
        table, rest = compute(cfg, poses, placement_grasps, grasps, mesh.parts, partial)
        meta = {"robot": robot_name, "object": obj}
        with io.OutputSet() as out:
            out.table(table, "ikcd", catalog.path(cfg, "ikcd"), {**meta, **asdict(params)})
            out.table(rest, "table_rest", catalog.path(cfg, "table_rest"), meta)
        counts = status_counts(table)
        n_ok = int(counts.get(OK, 0))
        info.update(
            rows=table.height,
            feasible=n_ok,
            ik_solves=ik_solves(counts),
            statuses=counts,
            poses_touching_at_rest=int((rest["status"] != OK).sum()),
        )
    if n_ok == 0:
        log.warning(
            "ikcd %s/%s: no feasible (pose, grasp) for either arm: is the table within "
            "reach? statuses: %s",
            robot_name,
            obj,
            counts,
        )
    log.info("ikcd %s/%s: %d rows, %d feasible; %s", robot_name, obj, table.height, n_ok, counts)


def rest_frame(robot: Robot, obj: str, poses: pl.DataFrame) -> pl.DataFrame:
    """The ``table_rest`` table: each table pose's :func:`rest_status` (the object lying there
    against the robot at rest)."""
    T = poses["world_T_obj"].to_numpy().reshape(-1, 4, 4)
    status = rest_status(robot, obj, T) if len(T) else np.zeros(0, dtype=str)
    cols = schemas.TABLE_REST.columns
    return pl.DataFrame(
        [
            pl.Series("pose_id", poses["pose_id"].to_numpy(), dtype=cols["pose_id"]),
            pl.Series("status", status.astype(str), dtype=pl.String),
        ]
    )


def ik_solves(counts: dict[str, int]) -> int:
    """IK problems solved: every row at the grasp, then the pre-grasp and lift of survivors."""
    total = sum(counts.values())
    failed_first = sum(
        v for k, v in counts.items() if not k.startswith(("pregrasp_", "lift_")) and k != "ok"
    )
    at_pre = total - failed_first
    at_lift = sum(v for k, v in counts.items() if k == "ok" or k.startswith("lift_"))
    return total + at_pre + at_lift
