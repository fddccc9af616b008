"""``handover`` stage: hand-over poses in the air, which arm can hold which grasp there, and the
(left, right) grasp pairs that both arms can hold at once.

Writes ``data/processed/handover/<robot>/<object>/``:

* ``handover_poses.parquet``: lattice positions in the robot's hand-over box ×
  icosphere directions × rolls (``scale=paper``: 3 × 3 × 3 × 42 × 8);
* ``handover_grasps.parquet``: per arm, pose and grasp, IK at the grasp and the pre-grasp and
  collision (self, table, the held object against the robot); rows outside the paper's
  approach cone get status ``approach_cone`` when ``handover.approach_cone_deg`` is set;
* ``handover_pairs.parquet``: pairs both arms reach at a pose. Whether two grippers collide is
  a property of the grasp pair in the object frame, computed once per pair (coal); survivors are
  checked for arm–arm collision at the two configurations (``arm_collision``; self collision
  there was checked per arm), then
  for the approach: each arm at its pre-grasp, gripper open, against the other arm at its grasp
  holding the object, in both directions (``approach_collision``; see
  :func:`pipeline.feasibility.handover.pair_approach_status`); with ``handover.release_check``
  last for the hand events, each arm open at its grasp against the other holding the object
  there (``release_collision``; :func:`pipeline.feasibility.handover.pair_release_status`).

Chunks of hand-over poses run in parallel and are kept under ``.partial/`` for resuming.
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
from pipeline.feasibility.handover import (
    APART,
    CLEAR,
    PAIR_STATUSES,
    HandoverSpec,
    ik_gripper_margin_m,
    merge_codes,
    pair_clearance_rows,
    solve_poses,
)
from pipeline.geometry import poses as gp
from pipeline.inputs.feasibility import key_pose_params
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.robot import load_robot, robot_with_object
from pipeline.memory import MEMORY_FIX
from pipeline.parallel import map_chunks
from pipeline.progress import show_progress
from pipeline.resumable import Budget, require_feasible, resumable_map, resume_folder
from pipeline.robot.collision import OK
from pipeline.robot.gripper import Gripper
from pipeline.timing import timed
from pipeline.vocab import APPROACH_CONE, ARM_NAMES

log = logging.getLogger(__name__)

# the stage's peak memory per byte of chunk results it holds (the tables and their writing),
# at scale=paper: 5.84 GB for 1.30 GB on nextage x ttube (35 M candidate pairs), 13.6 GB for
# 3.32 GB on nextage x drill (124 M); rounded up, as the projection from the first 5 % of the
# chunks came out 9 % and 14 % low
PEAK_PER_HELD_BYTE = 5.0


def pair_clearance(
    g: Gripper, obj_T_grasp: np.ndarray, jaw_m: np.ndarray, cfg: Config, margin_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """(k, k) bool twice: grasps i (one hand) and j (the other) can be held together, and their
    grippers are more than ``2 * margin_m`` apart
    (:func:`~pipeline.feasibility.handover.gripper_pair_apart`). Both hands carry the same
    gripper, so the matrices are symmetric: only their upper triangle is computed."""
    k = len(jaw_m)
    if k == 0:
        return np.zeros((0, 0), dtype=bool), np.zeros((0, 0), dtype=bool)
    rows = map_chunks(
        pair_clearance_rows,
        k,
        compute=cfg.compute,
        seed=cfg.seed,
        args=(g, obj_T_grasp, jaw_m, margin_m),
        chunk_size=max(1, k // 8),
    )
    upper = np.triu(np.concatenate(rows))
    code = np.maximum(upper, upper.T)
    return code >= CLEAR, code == APART


@dataclass
class ChunkSpec:
    """A worker's inputs: the robot and object by value, the arrays in ``handover``."""

    robot: RobotConfig
    gripper: GripperConfig
    obj: str
    parts: list[tuple[np.ndarray, np.ndarray]]
    handover: HandoverSpec


def solve_chunk(lo: int, hi: int, seed: int, spec: ChunkSpec) -> dict[str, np.ndarray]:
    """Hand-over poses ``lo:hi``: per-arm grasp feasibility and the pairs."""
    robot = robot_with_object(spec.robot, spec.gripper, spec.obj, spec.parts)
    return solve_poses(robot, spec.obj, spec.handover, lo, hi)


def _concat(parts: list[dict[str, np.ndarray]], key: str) -> np.ndarray:
    """The chunks' arrays ``key`` as one, dropped from the chunks (so that a paper-scale
    object's ~10^8 pair rows are not held twice)."""
    return np.concatenate([p.pop(key) for p in parts]) if parts else np.zeros(0)


def _names(index: np.ndarray, vocab: list[str] | tuple[str, ...]) -> pl.Series:
    """The status column: ``vocab[index]`` as strings."""
    return pl.Series("status", list(vocab), dtype=pl.String).gather(index)


def grasp_table(parts: list[dict[str, np.ndarray]], dof: dict[str, int]) -> pl.DataFrame:
    cols = schemas.HANDOVER_GRASPS.columns
    frames = []
    ids = [
        pl.Series("handover_id", _concat(parts, "handover_id"), dtype=cols["handover_id"]),
        pl.Series("grasp_id", _concat(parts, "grasp_id"), dtype=cols["grasp_id"]),
    ]
    for arm in ARM_NAMES:
        index, vocab = merge_codes(
            [p[f"{arm}_status"] for p in parts], [p[f"{arm}_status_names"] for p in parts]
        )
        ok = index == vocab.index(OK) if OK in vocab else np.zeros(len(index), dtype=bool)
        status = _names(index, vocab)
        frames.append(
            pl.DataFrame(
                [
                    pl.Series("arm", np.full(len(status), arm), dtype=pl.String),
                    *ids,
                    status,
                    q_series("q_grasp", _concat(parts, f"{arm}_q_grasp").reshape(-1, dof[arm]), ok),
                    q_series(
                        "q_pregrasp", _concat(parts, f"{arm}_q_pregrasp").reshape(-1, dof[arm]), ok
                    ),
                ]
            )
        )
    return pl.concat(frames)


def pair_table(parts: list[dict[str, np.ndarray]]) -> pl.DataFrame:
    cols = schemas.HANDOVER_PAIRS.columns
    return pl.DataFrame(
        [
            pl.Series("handover_id", _concat(parts, "pair_handover_id"), dtype=cols["handover_id"]),
            pl.Series("grasp_left", _concat(parts, "pair_left"), dtype=cols["grasp_left"]),
            pl.Series("grasp_right", _concat(parts, "pair_right"), dtype=cols["grasp_right"]),
            _names(_concat(parts, "pair_status").astype(np.uint32), PAIR_STATUSES),
        ]
    )


def compute(
    cfg: Config,
    grasps: pl.DataFrame,
    com_m: np.ndarray,
    parts: list[tuple[np.ndarray, np.ndarray]],
    resume: Path | None = None,
) -> tuple[pl.DataFrame, pl.DataFrame, pl.DataFrame]:
    """The ``handover_poses``, ``handover_grasps`` and ``handover_pairs`` tables of ``cfg``'s
    robot and object from its ``grasps`` table, its centre of mass ``com_m`` (3,) object frame,
    metres, and its convex ``parts`` ((vertices, faces) pairs). ``resume``: the folder where
    finished chunks are kept (None: not kept). Raises :class:`ConfigError` when no checked
    grasp is feasible for either arm (unless ``handover.allow_empty``), and
    :class:`~pipeline.errors.ResourceError` early when the tables will not fit in memory."""
    assert cfg.robot is not None and cfg.object is not None and cfg.gripper is not None
    desc = f"handover {cfg.robot.name}/{cfg.object.name}"
    robot = load_robot(cfg.robot, cfg.gripper)
    hp = handover_poses(cfg, com_m)
    spec = handover_spec(cfg, grasps, hp.world_T_obj)
    chunks = resumable_map(
        solve_chunk,
        len(hp.position_id),
        compute=cfg.compute,
        seed=cfg.seed,
        chunk_size=cfg.handover.poses_per_chunk,
        args=(ChunkSpec(cfg.robot, cfg.gripper, cfg.object.name, parts, spec),),
        desc=desc,
        progress=show_progress(cfg),
        resume=resume,
        key=resume_key(cfg, spec),
        budget=Budget(
            PEAK_PER_HELD_BYTE,
            f"{len(spec.jaw_m)} grasps at {len(hp.position_id)} hand-over poses (the finished "
            f"chunks are kept and resumed); {MEMORY_FIX}",
        ),
    )
    dof = {arm: robot.arm(arm).dof for arm in ARM_NAMES}
    grasps_df = (
        grasp_table(chunks, dof) if chunks else pl.DataFrame(schema=schemas.HANDOVER_GRASPS.columns)
    )
    pairs_df = pair_table(chunks) if chunks else pl.DataFrame(schema=schemas.HANDOVER_PAIRS.columns)
    checked = grasps_df.filter(pl.col("status") != APPROACH_CONE)  # the prefilter's are not
    require_feasible(
        dict(checked.group_by("status").len().sort("status").iter_rows()),
        robot=robot,
        desc=desc,
        what="hand-over grasp",
        allow_empty=cfg.handover.allow_empty,
        switch="handover.allow_empty=true writes the empty tables",
    )
    return poses_frame(hp), grasps_df, pairs_df


def handover_poses(cfg: Config, com_m: np.ndarray) -> gp.HandoverPoses:
    """The hand-over poses: the robot's hand-over box's lattice × icosphere directions × rolls,
    the object's centre of mass ``com_m`` at each lattice point."""
    assert cfg.robot is not None
    box = cfg.robot.handover_box
    positions = gp.lattice_positions(
        np.asarray(box.min_m), np.asarray(box.max_m), tuple(cfg.scale.handover_lattice)
    )  # type: ignore[arg-type]
    orientations = gp.handover_orientations(cfg.scale.icosphere_level, cfg.scale.n_rolls)
    return gp.handover_poses(positions, orientations, com_m)


def poses_frame(hp: gp.HandoverPoses) -> pl.DataFrame:
    cols = schemas.HANDOVER_POSES.columns
    return pl.DataFrame(
        [
            pl.Series("handover_id", np.arange(len(hp.position_id)), dtype=cols["handover_id"]),
            pl.Series("position_id", hp.position_id, dtype=cols["position_id"]),
            pl.Series("orientation_id", hp.orientation_id, dtype=cols["orientation_id"]),
            pl.Series("world_T_obj", hp.world_T_obj, dtype=cols["world_T_obj"]),
        ]
    )


def handover_spec(cfg: Config, grasps: pl.DataFrame, world_T_obj: np.ndarray) -> HandoverSpec:
    """The workers' arrays: the hand-over poses ``world_T_obj`` (n, 4, 4), the grasps, and
    which grasp pairs can be held together (:func:`pair_clearance`)."""
    assert cfg.robot is not None and cfg.gripper is not None
    hcfg, params = cfg.handover, key_pose_params(cfg)
    gripper = Gripper.from_config(cfg.gripper)
    obj_T_grasp = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
    jaw = grasps["jaw_width_m"].to_numpy()
    # the grippers of a pair more than twice this apart cannot touch at the arms' IK
    ik = params.ik or load_robot(cfg.robot, cfg.gripper).ik_params
    margin = ik_gripper_margin_m(gripper, ik)
    pair_ok, pair_apart = pair_clearance(gripper, obj_T_grasp, jaw, cfg, margin)
    return HandoverSpec(
        world_T_obj=world_T_obj,
        obj_T_grasp=obj_T_grasp,
        jaw_m=jaw,
        open_jaw_m=gripper.open_jaw(jaw),
        pair_ok=pair_ok,
        params=params,
        cone_deg=hcfg.approach_cone_deg,
        max_pairs_per_pose=hcfg.max_pairs_per_pose,
        approach_object_check=hcfg.approach_object_check,
        release_check=hcfg.release_check,
        pair_apart=pair_apart,
        apart_margin_m=margin,
    )


def resume_key(cfg: Config, spec: HandoverSpec) -> tuple[object, ...]:
    """What the finished chunks depend on (their folder's name is its fingerprint)."""
    assert cfg.robot is not None
    return (
        "status codes",  # the chunks' format: statuses as codes (older chunks: strings)
        asdict(cfg.robot),
        asdict(spec.params),
        spec.approach_object_check,
        *(("release check",) if spec.release_check else ()),  # off: the keys of before
        spec.cone_deg,
        spec.max_pairs_per_pose,
        spec.world_T_obj,
        spec.obj_T_grasp,
        spec.jaw_m,
    )


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    assert cfg.gripper is not None
    robot_name, obj = cfg.robot.name, cfg.object.name
    load_robot(cfg.robot, cfg.gripper)  # fail early on a bad robot description
    grasps = catalog.read(cfg, "grasps")
    mesh = load_mesh_outputs(cfg, obj)
    hcfg = cfg.handover
    meta = {
        "robot": robot_name,
        "object": obj,
        "approach_cone_deg": hcfg.approach_cone_deg,
        "max_pairs_per_pose": hcfg.max_pairs_per_pose,
        **asdict(key_pose_params(cfg)),
    }
    with (
        timed(cfg, "handover", robot_name, obj) as info,
        resume_folder(catalog.output_dir(cfg, "handover")) as partial,
    ):
        poses, grasps_df, pairs_df = compute(cfg, grasps, mesh.com_m, mesh.parts, partial)
        with io.OutputSet() as out:
            out.table(poses, "handover_poses", catalog.path(cfg, "handover_poses"), meta)
            out.table(grasps_df, "handover_grasps", catalog.path(cfg, "handover_grasps"), meta)
            out.table(pairs_df, "handover_pairs", catalog.path(cfg, "handover_pairs"), meta)
        n_ok = int((grasps_df["status"] == OK).sum())
        n_pairs = int((pairs_df["status"] == OK).sum())
        info.update(
            n_poses=poses.height,
            grasp_rows=grasps_df.height,
            feasible=n_ok,
            pairs=n_pairs,
            pair_candidates=pairs_df.height,
        )
    if n_pairs == 0:
        log.warning(
            "handover %s/%s: no collision-free hand-over pair: only single-arm plans will be found",
            robot_name,
            obj,
        )
    log.info(
        "handover %s/%s: %d poses, %d feasible arm grasps, %d collision-free pairs",
        robot_name,
        obj,
        poses.height,
        n_ok,
        n_pairs,
    )
