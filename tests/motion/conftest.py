"""Builders of the motion tests: a Nextage scene with a box ("block") as the object, its
grasps, key configurations from the feasibility module and whole plans (no pipeline data)."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import trimesh

from pipeline.feasibility.grips import KeyPoseParams, handover_feasibility, table_feasibility
from pipeline.inputs.robot import load_robot
from pipeline.motion.segments import Grip, KeyStep, Segment
from pipeline.motion.validator.verdict import validate
from pipeline.regrasp.blacklist import Transition
from tests.conftest import make_config, section

BLOCK = (0.04, 0.04, 0.12)  # box object, metres
FAST = section("motion", time_limit_s=5.0)


@lru_cache(maxsize=1)
def scene():
    """(robot, block mesh): Nextage with the block registered as object 'block'."""
    import tempfile

    cfg = make_config(Path(tempfile.mkdtemp()), ["robot=nextage"])
    assert cfg.robot is not None
    robot = load_robot(cfg.robot, cfg.gripper)
    mesh = trimesh.creation.box(extents=BLOCK)
    robot.add_object("block", [(mesh.vertices, mesh.faces)])
    return robot, mesh


def on_table(x: float, y: float, yaw: float = 0.0) -> np.ndarray:
    robot, _ = scene()
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = (x, y, robot.table.height_m + BLOCK[2] / 2)
    return T


def grasp_table() -> np.ndarray:
    """(8, 4, 4) obj_T_grasp: 4 top-down grasps (yaw 0..270 deg), 2 side grasps from -y (low)
    and 2 from +y (high), closing along the object x axis."""
    out = []
    for yaw in np.deg2rad([0, 90, 180, 270]):
        c, s = np.cos(yaw), np.sin(yaw)
        T = np.eye(4)
        T[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.diag([1.0, -1.0, -1.0])
        T[:3, 3] = (0, 0, BLOCK[2] / 2 - 0.02)
        out.append(T)
    for side, z in ((1.0, -0.035), (-1.0, 0.035)):  # approach +y (from -y) low, -y high
        for flip in (1.0, -1.0):
            T = np.eye(4)
            zax = np.array([0.0, side, 0.0])
            yax = np.array([flip, 0.0, 0.0])
            T[:3, :3] = np.column_stack([np.cross(yax, zax), yax, zax])
            T[:3, 3] = (0, 0, z)
            out.append(T)
    return np.array(out)


def mark(k: int) -> Transition:
    """A stand-in transition (an exit edge id k) that tests can recognise on segments."""
    return Transition(exits=((0, k),))


JAW = BLOCK[0] + 0.004
KEY = KeyPoseParams(0.05, 0.05, 2)


def table_grips(arm: str, world_T_obj: np.ndarray) -> dict[int, Grip]:
    robot, _ = scene()
    G = grasp_table()
    n = len(G)
    f = table_feasibility(
        robot,
        arm,
        "block",
        np.repeat(world_T_obj[None], n, 0),
        G,
        np.full(n, JAW),
        np.full(n, JAW + 0.004),
        KEY,
    )
    return {
        int(g): Grip(
            arm,
            int(g),
            world_T_obj,
            G[g],
            JAW,
            JAW + 0.004,
            f.q_grasp[g],
            f.q_pregrasp[g],
            f.q_lift[g],
        )
        for g in np.flatnonzero(f.status == "ok")
    }


def air_grips(arm: str, world_T_obj: np.ndarray) -> dict[int, Grip]:
    robot, _ = scene()
    G = grasp_table()
    n = len(G)
    f = handover_feasibility(
        robot,
        arm,
        "block",
        np.repeat(world_T_obj[None], n, 0),
        G,
        np.full(n, JAW),
        np.full(n, JAW + 0.004),
        KEY,
    )
    return {
        int(g): Grip(
            arm, int(g), world_T_obj, G[g], JAW, JAW + 0.004, f.q_grasp[g], f.q_pregrasp[g], None
        )
        for g in np.flatnonzero(f.status == "ok")
    }


def pick_place_plan(arm: str = "right") -> tuple[list[KeyStep], np.ndarray, np.ndarray]:
    """pick at A, carry to B, place: (steps, world_T_A, world_T_B)."""
    y = -0.12 if arm == "right" else 0.12
    a, b = on_table(0.30, y), on_table(0.40, y / 3, yaw=0.4)
    ga, gb = table_grips(arm, a), table_grips(arm, b)
    g = sorted(set(ga) & set(gb))[0]
    return (
        [
            KeyStep("pick", ga[g], mark(10)),
            KeyStep("transfer", gb[g], mark(11)),
            KeyStep("place", gb[g], mark(12)),
        ],
        a,
        b,
    )


def handover_plan() -> tuple[list[KeyStep], np.ndarray, np.ndarray]:
    """right picks at A, hands over to the left in the air, left places at B."""
    robot, _ = scene()
    a, b = on_table(0.30, -0.12), on_table(0.32, 0.12)
    h = np.eye(4)
    h[:3, 3] = (0.42, 0.0, 0.22)
    pa, hr, hl, pb = (
        table_grips("right", a),
        air_grips("right", h),
        air_grips("left", h),
        table_grips("left", b),
    )
    for g1 in sorted(set(pa) & set(hr)):
        for g2 in sorted(set(hl) & set(pb)):
            held = {
                "obj": "block",
                "held_by": "right",
                "tcp_T_obj": np.linalg.inv(hr[g1].obj_T_grasp),
            }
            q = robot.full_q(
                {
                    "right": np.stack([hr[g1].q_grasp] * 2),
                    "left": np.stack([hl[g2].q_pregrasp, hl[g2].q_grasp]),
                }
            )
            if np.all(robot.check(q, jaw_m={"right": JAW, "left": JAW + 0.004}, **held) == "ok"):
                break
        else:
            continue
        break
    return (
        [
            KeyStep("pick", pa[g1], mark(1)),
            KeyStep("transfer", hr[g1], mark(2)),
            KeyStep("hand-over", hl[g2], mark(3)),
            KeyStep("transfer", pb[g2], mark(4)),
            KeyStep("place", pb[g2], mark(5)),
        ],
        a,
        b,
    )


def check_valid(traj, init=None, goal=None):
    robot, mesh = scene()
    G = grasp_table()
    v = validate(robot, "block", traj, {"right": G, "left": G}, mesh.vertices, None, init, goal)
    assert v.ok, v.reasons
    return v


def over_block_segment() -> Segment:
    """The right TCP low over the table on either side of a tall block standing between."""
    robot, _ = scene()
    top = robot.table.height_m
    T = [np.eye(4), np.eye(4)]
    for k, y in enumerate((-0.16, 0.06)):
        T[k][:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
        T[k][:3, 3] = (0.30, y, top + 0.05)
    qa, sa = robot.ik("right", T[0][None])
    qb, sb = robot.ik("right", T[1][None], seed=qa)
    assert sa[0] == "ok" and sb[0] == "ok"
    block = on_table(0.30, -0.05)
    q0, q1 = robot.full_q({"right": qa[0]})[0], robot.full_q({"right": qb[0]})[0]
    return Segment("transit", 0, ("right",), q0, q1, (0.085, 0.085), (-1, -1), (None, None), block)
