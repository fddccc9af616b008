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
  checked for arm–arm and self collision at the two configurations.

Chunks of hand-over poses run in parallel and are kept under ``.partial/`` for resuming.
"""

from __future__ import annotations

import logging
import shutil
from dataclasses import asdict, dataclass

import numpy as np
import polars as pl

from pipeline import io, schemas
from pipeline.config import Config, RobotConfig
from pipeline.geometry import poses as gp
from pipeline.parallel import ResumableChunks, fingerprint, map_chunks
from pipeline.planning.feasibility import (
    APPROACH_CONE,
    KeyPoseParams,
    approach_in_cone,
    handover_feasibility,
    pair_arm_status,
)
from pipeline.robot.collision import OK
from pipeline.robot.gripper import Gripper, GripperObjectChecker, shape_sizes, tcp_T_shapes
from pipeline.robots import load_robot
from pipeline.stages.common import load_mesh_outputs, processed_dir, q_series, show_progress, timed
from pipeline.stages.ikcd import key_pose_params, robot_with_object
from pipeline.stages.poses import robot_gripper

log = logging.getLogger(__name__)
ARMS = ("right", "left")


def gripper_parts(
    g: Gripper, obj_T_tcp: np.ndarray, jaw_m: float
) -> list[tuple[np.ndarray, np.ndarray]]:
    """The gripper's five boxes at ``obj_T_tcp`` as convex parts (vertices, faces), object frame."""
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, 8).T
    hull_faces = np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],
        ]
    )
    parts = []
    for size, tcp_T_shape in zip(shape_sizes(g), tcp_T_shapes(g, jaw_m), strict=True):
        obj_T_shape = obj_T_tcp @ tcp_T_shape
        corners = size / 2.0 * signs
        parts.append((corners @ obj_T_shape[:3, :3].T + obj_T_shape[:3, 3], hull_faces))
    return parts


def gripper_aabbs(g: Gripper, obj_T_grasp: np.ndarray, jaw_m: np.ndarray) -> np.ndarray:
    """Axis-aligned bounds of each grasp's five gripper boxes in the object frame: (k, 5, 2, 3)."""
    half = shape_sizes(g) / 2.0  # (5, 3)
    obj_T_shapes = obj_T_grasp[:, None] @ tcp_T_shapes(g, jaw_m)  # (k, 5, 4, 4)
    extent = np.einsum("ksij,sj->ksi", np.abs(obj_T_shapes[..., :3, :3]), half)
    centre = obj_T_shapes[..., :3, 3]
    return np.stack([centre - extent, centre + extent], axis=2)


def gripper_pair_clear(
    g: Gripper, obj_T_grasp: np.ndarray, jaw_m: np.ndarray, left: np.ndarray, right: np.ndarray
) -> np.ndarray:
    """Whether left grasp ``left[i]`` and right grasp ``right[i]`` can be held together: the two
    grippers (closed to their jaw widths) do not collide.

    A broad phase on the boxes' bounds clears most pairs at once; coal decides the rest, once
    per distinct pair.
    """
    box = gripper_aabbs(g, obj_T_grasp, jaw_m)  # (k, 5, 2, 3)
    out = np.ones(len(left), dtype=bool)
    near = np.zeros(len(left), dtype=bool)
    for lo in range(0, len(left), 65536):
        a, b = box[left[lo : lo + 65536]], box[right[lo : lo + 65536]]
        overlap = (a[:, :, None, 0] <= b[:, None, :, 1]) & (b[:, None, :, 0] <= a[:, :, None, 1])
        near[lo : lo + 65536] = overlap.all(axis=-1).any(axis=(1, 2))
    for gl in np.unique(left[near]):
        rows = np.flatnonzero(near & (left == gl))
        checker = GripperObjectChecker(g, gripper_parts(g, obj_T_grasp[gl], float(jaw_m[gl])))
        gr = right[rows]
        out[rows] = ~checker.collides(obj_T_grasp[gr], jaw_m[gr])
    return out


def _pair_rows(
    lo: int, hi: int, seed: int, g: Gripper, obj_T_grasp: np.ndarray, jaw_m: np.ndarray
) -> np.ndarray:
    """Rows ``lo:hi`` of the upper triangle of the pair-clearance matrix: (hi - lo, k) bool."""
    k = len(jaw_m)
    left = np.repeat(np.arange(lo, hi), k)
    right = np.tile(np.arange(k), hi - lo)
    upper = right >= left
    out = np.ones(len(left), dtype=bool)
    out[upper] = gripper_pair_clear(g, obj_T_grasp, jaw_m, left[upper], right[upper])
    return out.reshape(hi - lo, k)


def pair_clearance(
    g: Gripper, obj_T_grasp: np.ndarray, jaw_m: np.ndarray, cfg: Config
) -> np.ndarray:
    """(k, k) bool: grasps i (one hand) and j (the other) can be held together. Both hands carry
    the same gripper, so the matrix is symmetric: only its upper triangle is computed."""
    k = len(jaw_m)
    if k == 0:
        return np.zeros((0, 0), dtype=bool)
    rows = map_chunks(
        _pair_rows,
        k,
        compute=cfg.compute,
        seed=cfg.seed,
        args=(g, obj_T_grasp, jaw_m),
        chunk_size=max(1, k // 8),
    )
    upper = np.triu(np.concatenate(rows))
    return upper | upper.T


@dataclass
class ChunkSpec:
    robot: RobotConfig
    obj: str
    parts: list[tuple[np.ndarray, np.ndarray]]
    world_T_obj: np.ndarray  # (h, 4, 4)
    obj_T_grasp: np.ndarray  # (k, 4, 4)
    jaw_m: np.ndarray  # (k,)
    open_jaw_m: np.ndarray  # (k,)
    pair_ok: np.ndarray  # (k, k) bool: [left grasp, right grasp] grippers clear each other
    params: KeyPoseParams
    cone_deg: float | None
    max_pairs_per_pose: int


def solve_chunk(lo: int, hi: int, seed: int, spec: ChunkSpec) -> dict[str, np.ndarray]:
    """Hand-over poses ``lo:hi``: per-arm grasp feasibility and the pairs."""
    robot = robot_with_object(spec.robot, spec.obj, spec.parts)
    k = len(spec.obj_T_grasp)
    h_ids = np.repeat(np.arange(lo, hi), k)
    g_ids = np.tile(np.arange(k), hi - lo)
    out: dict[str, np.ndarray] = {"handover_id": h_ids, "grasp_id": g_ids}
    for arm in ARMS:
        dof = robot.arm(arm).dof
        status = np.full(len(h_ids), OK, dtype="<U20")
        q = {c: np.full((len(h_ids), dof), np.nan) for c in ("q_grasp", "q_pregrasp")}
        world_T_obj, obj_T_grasp = spec.world_T_obj[h_ids], spec.obj_T_grasp[g_ids]
        rows = np.arange(len(h_ids))
        if spec.cone_deg is not None:
            inside = approach_in_cone(world_T_obj @ obj_T_grasp, arm, spec.cone_deg)
            status[~inside] = APPROACH_CONE
            rows = np.flatnonzero(inside)
        if len(rows):
            res = handover_feasibility(
                robot,
                arm,
                spec.obj,
                world_T_obj[rows],
                obj_T_grasp[rows],
                spec.jaw_m[g_ids[rows]],
                spec.open_jaw_m[g_ids[rows]],
                spec.params,
            )
            status[rows], q["q_grasp"][rows], q["q_pregrasp"][rows] = (
                res.status,
                res.q_grasp,
                res.q_pregrasp,
            )
        out[f"{arm}_status"] = status
        for c, v in q.items():
            out[f"{arm}_{c}"] = v
    out.update(_pairs(robot, spec, lo, hi, out))
    return out


def _pairs(
    robot, spec: ChunkSpec, lo: int, hi: int, rows: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
    """Candidate pairs per pose: both grasps feasible, grippers clear; then arm collisions."""
    k = len(spec.obj_T_grasp)
    ok_r = (rows["right_status"] == OK).reshape(hi - lo, k)
    ok_l = (rows["left_status"] == OK).reshape(hi - lo, k)
    h_list, l_list, r_list = [], [], []
    for i in range(hi - lo):
        gl, gr = np.flatnonzero(ok_l[i]), np.flatnonzero(ok_r[i])
        ll, rr = np.meshgrid(gl, gr, indexing="ij")
        ll, rr = ll.ravel(), rr.ravel()
        if len(ll) > spec.max_pairs_per_pose:  # grasps are sorted best first: keep the best pairs
            keep = np.argsort(ll + rr, kind="stable")[: spec.max_pairs_per_pose]
            ll, rr = ll[keep], rr[keep]
        h_list.append(np.full(len(ll), lo + i))
        l_list.append(ll)
        r_list.append(rr)
    h = np.concatenate(h_list).astype(np.int64) if h_list else np.zeros(0, np.int64)
    left = np.concatenate(l_list).astype(np.int64) if l_list else np.zeros(0, np.int64)
    right = np.concatenate(r_list).astype(np.int64) if r_list else np.zeros(0, np.int64)
    status = np.where(spec.pair_ok[left, right], OK, "gripper_collision").astype("<U20")
    todo = np.flatnonzero(status == OK)
    if len(todo):
        idx_l = (h[todo] - lo) * k + left[todo]
        idx_r = (h[todo] - lo) * k + right[todo]
        st = pair_arm_status(
            robot,
            rows["left_q_grasp"][idx_l],
            rows["right_q_grasp"][idx_r],
            spec.jaw_m[left[todo]],
            spec.jaw_m[right[todo]],
        )
        status[todo] = np.where(st == OK, OK, "arm_collision")
    return {"pair_handover_id": h, "pair_left": left, "pair_right": right, "pair_status": status}


def _concat(parts: list[dict[str, np.ndarray]], key: str) -> np.ndarray:
    return np.concatenate([p[key] for p in parts]) if parts else np.zeros(0)


def grasp_table(parts: list[dict[str, np.ndarray]], dof: dict[str, int]) -> pl.DataFrame:
    cols = schemas.HANDOVER_GRASPS.columns
    frames = []
    for arm in ARMS:
        status = _concat(parts, f"{arm}_status").astype(str)
        ok = status == OK
        frames.append(
            pl.DataFrame(
                [
                    pl.Series("arm", np.full(len(status), arm), dtype=pl.String),
                    pl.Series(
                        "handover_id", _concat(parts, "handover_id"), dtype=cols["handover_id"]
                    ),
                    pl.Series("grasp_id", _concat(parts, "grasp_id"), dtype=cols["grasp_id"]),
                    pl.Series("status", status, dtype=pl.String),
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
            pl.Series("status", _concat(parts, "pair_status").astype(str), dtype=pl.String),
        ]
    )


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    robot_name, obj = cfg.robot.name, cfg.object.name
    robot = load_robot(cfg.robot)  # fail early on a bad robot description
    gripper = Gripper.from_config(robot_gripper(cfg.robot))
    grasps = io.read_table(
        processed_dir(cfg, "grasps", gripper.name, obj) / "grasps.parquet", "grasps"
    )
    mesh = load_mesh_outputs(cfg, obj)
    out_dir = processed_dir(cfg, "handover", robot_name, obj)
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
        pair_ok = pair_clearance(gripper, obj_T_grasp, jaw, cfg)
        spec = ChunkSpec(
            robot=cfg.robot,
            obj=obj,
            parts=mesh.parts,
            world_T_obj=hp.world_T_obj,
            obj_T_grasp=obj_T_grasp,
            jaw_m=jaw,
            open_jaw_m=np.minimum(jaw + gripper.clearance_m, gripper.stroke_max_m),
            pair_ok=pair_ok,
            params=params,
            cone_deg=hcfg.approach_cone_deg,
            max_pairs_per_pose=hcfg.max_pairs_per_pose,
        )
        key = fingerprint(
            asdict(cfg.robot),
            asdict(params),
            hcfg.approach_cone_deg,
            hcfg.max_pairs_per_pose,
            hp.world_T_obj,
            obj_T_grasp,
            jaw,
        )
        chunks = ResumableChunks(out_dir / ".partial" / key)
        parts = map_chunks(
            solve_chunk,
            len(hp.position_id),
            compute=cfg.compute,
            seed=cfg.seed,
            args=(spec,),
            desc=f"handover {robot_name}/{obj}",
            progress=show_progress(cfg),
            chunk_size=hcfg.poses_per_chunk,
            skip=chunks.load,
            on_result=chunks.save,
        )
        dof = {arm: robot.arm(arm).dof for arm in ARMS}
        grasps_df = (
            grasp_table(parts, dof)
            if parts
            else pl.DataFrame(schema=schemas.HANDOVER_GRASPS.columns)
        )
        pairs_df = (
            pair_table(parts) if parts else pl.DataFrame(schema=schemas.HANDOVER_PAIRS.columns)
        )
        meta = {
            "robot": robot_name,
            "object": obj,
            "approach_cone_deg": hcfg.approach_cone_deg,
            "max_pairs_per_pose": hcfg.max_pairs_per_pose,
            **asdict(params),
        }
        with io.OutputSet() as out:
            out.table(poses, "handover_poses", out_dir / "handover_poses.parquet", meta)
            out.table(grasps_df, "handover_grasps", out_dir / "handover_grasps.parquet", meta)
            out.table(pairs_df, "handover_pairs", out_dir / "handover_pairs.parquet", meta)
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
