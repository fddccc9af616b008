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
import shutil
from dataclasses import asdict, dataclass

import numpy as np
import polars as pl

from pipeline import catalog, io, schemas
from pipeline.columns import q_series
from pipeline.config import Config, GripperConfig, RobotConfig
from pipeline.errors import ConfigError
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
from pipeline.memory import MEMORY_FIX, MemoryBudget, held_bytes
from pipeline.parallel import ResumableChunks, chunk_bounds, fingerprint, map_chunks
from pipeline.progress import show_progress
from pipeline.robot.collision import OK
from pipeline.robot.diagnose import why_empty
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


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    assert cfg.gripper is not None
    robot_name, obj = cfg.robot.name, cfg.object.name
    robot = load_robot(cfg.robot, cfg.gripper)  # fail early on a bad robot description
    gripper = Gripper.from_config(cfg.gripper)
    grasps = catalog.read(cfg, "grasps")
    mesh = load_mesh_outputs(cfg, obj)
    out_dir = catalog.output_dir(cfg, "handover")
    hcfg = cfg.handover
    params = key_pose_params(cfg)
    with timed(cfg, "handover", robot_name, obj) as info:
        box = cfg.robot.handover_box
        positions = gp.lattice_positions(
            np.asarray(box.min_m), np.asarray(box.max_m), tuple(cfg.scale.handover_lattice)
        )  # type: ignore[arg-type]
        orientations = gp.handover_orientations(cfg.scale.icosphere_level, cfg.scale.n_rolls)
        hp = gp.handover_poses(positions, orientations, mesh.com_m)
        pcols = schemas.HANDOVER_POSES.columns
        poses = pl.DataFrame(
            [
                pl.Series(
                    "handover_id", np.arange(len(hp.position_id)), dtype=pcols["handover_id"]
                ),
                pl.Series("position_id", hp.position_id, dtype=pcols["position_id"]),
                pl.Series("orientation_id", hp.orientation_id, dtype=pcols["orientation_id"]),
                pl.Series("world_T_obj", hp.world_T_obj, dtype=pcols["world_T_obj"]),
            ]
        )
        obj_T_grasp = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
        jaw = grasps["jaw_width_m"].to_numpy()
        # the grippers of a pair more than twice this apart cannot touch at the arms' IK
        margin = ik_gripper_margin_m(gripper, params.ik or robot.ik_params)
        pair_ok, pair_apart = pair_clearance(gripper, obj_T_grasp, jaw, cfg, margin)
        spec = HandoverSpec(
            world_T_obj=hp.world_T_obj,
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
        key = fingerprint(
            "status codes",  # the chunks' format: statuses as codes (older chunks: strings)
            asdict(cfg.robot),
            asdict(params),
            hcfg.approach_object_check,
            *(("release check",) if hcfg.release_check else ()),  # off: the keys of before
            hcfg.approach_cone_deg,
            hcfg.max_pairs_per_pose,
            hp.world_T_obj,
            obj_T_grasp,
            jaw,
        )
        chunks = ResumableChunks(out_dir / ".partial" / key)
        budget = MemoryBudget(
            f"handover {robot_name}/{obj}",
            len(chunk_bounds(len(hp.position_id), hcfg.poses_per_chunk)),
            PEAK_PER_HELD_BYTE if cfg.compute.memory_check else 0.0,
            f"{len(obj_T_grasp)} grasps at {len(hp.position_id)} hand-over poses (the finished "
            f"chunks are kept and resumed); {MEMORY_FIX}",
        )

        def resume(i: int) -> dict[str, np.ndarray] | None:
            got = chunks.load(i)
            if got is not None:
                budget.add(held_bytes(got))
            return got

        def keep(i: int, got: dict[str, np.ndarray]) -> None:
            chunks.save(i, got)
            budget.add(held_bytes(got))

        parts = map_chunks(
            solve_chunk,
            len(hp.position_id),
            compute=cfg.compute,
            seed=cfg.seed,
            args=(ChunkSpec(cfg.robot, cfg.gripper, obj, mesh.parts, spec),),
            desc=f"handover {robot_name}/{obj}",
            progress=show_progress(cfg),
            chunk_size=hcfg.poses_per_chunk,
            skip=resume,
            on_result=keep,
        )
        dof = {arm: robot.arm(arm).dof for arm in ARM_NAMES}
        grasps_df = (
            grasp_table(parts, dof)
            if parts
            else pl.DataFrame(schema=schemas.HANDOVER_GRASPS.columns)
        )
        pairs_df = (
            pair_table(parts) if parts else pl.DataFrame(schema=schemas.HANDOVER_PAIRS.columns)
        )
        if (
            (grasps_df["status"] != APPROACH_CONE).any()
            and not (grasps_df["status"] == OK).any()
            and not hcfg.allow_empty
        ):
            checked = grasps_df.filter(pl.col("status") != APPROACH_CONE)  # the prefilter's
            counts = dict(checked.group_by("status").len().sort("status").iter_rows())
            raise ConfigError(
                f"handover {robot_name}/{obj}: no feasible hand-over grasp for either arm: "
                f"{why_empty(counts, robot)} (handover.allow_empty=true writes the empty tables)"
            )
        meta = {
            "robot": robot_name,
            "object": obj,
            "approach_cone_deg": hcfg.approach_cone_deg,
            "max_pairs_per_pose": hcfg.max_pairs_per_pose,
            **asdict(params),
        }
        with io.OutputSet() as out:
            out.table(poses, "handover_poses", catalog.path(cfg, "handover_poses"), meta)
            out.table(grasps_df, "handover_grasps", catalog.path(cfg, "handover_grasps"), meta)
            out.table(pairs_df, "handover_pairs", catalog.path(cfg, "handover_pairs"), meta)
        shutil.rmtree(out_dir / ".partial", ignore_errors=True)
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
