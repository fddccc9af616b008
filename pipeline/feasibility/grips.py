"""Batched feasibility of grasps at object poses: IK at key poses and collision checks (pure).

Used offline by the ``ikcd`` and ``handover`` stages and online by ``plan``/``queries`` for the
initial and goal poses (the partial graphs G_i, G_g). Every function takes a built
:class:`~pipeline.robot.robot.Robot` (its object registered) and arrays, and returns arrays: a
status per row (``ok`` or why it failed) and the arm configurations.

Key poses of a table grasp, TCP frame z = approach:
``grasp = world_T_obj @ obj_T_grasp``; ``pregrasp = grasp @ Trans(0, 0, -d_pre)`` (backed off
along the approach); ``lift = Trans(0, 0, d_lift) @ grasp`` (straight up in the world).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pipeline.robot.collision import OK, STATUS_DTYPE
from pipeline.robot.ik import IKParams
from pipeline.robot.robot import Robot
from pipeline.vocab import (
    LIFT_COLLISION,
    LIFT_IK_FAIL,
    PREGRASP_COLLISION,
    PREGRASP_IK_FAIL,
)


@dataclass(frozen=True)
class KeyPoseParams:
    """Key-pose offsets (metres) and IK settings of the grasp feasibility checks."""

    pregrasp_m: float = 0.05  # back off along the approach axis
    lift_m: float = 0.05  # up in world z
    ik_attempts: int = 2  # IK solutions tried per target before a collision counts
    ik: IKParams | None = None  # solver settings (None: the robot's defaults)


def offset_local_z(world_T_tcp: np.ndarray, d: float) -> np.ndarray:
    """``world_T_tcp @ Trans(0, 0, d)``: (n, 4, 4) -> (n, 4, 4)."""
    out = world_T_tcp.copy()
    out[:, :3, 3] += d * world_T_tcp[:, :3, 2]
    return out


def offset_world_z(world_T_tcp: np.ndarray, d: float) -> np.ndarray:
    """``Trans(0, 0, d) @ world_T_tcp``: (n, 4, 4) -> (n, 4, 4)."""
    out = world_T_tcp.copy()
    out[:, 2, 3] += d
    return out


def _solve(
    robot: Robot,
    arm: str,
    targets: np.ndarray,
    seeds: np.ndarray,
    rows: np.ndarray,
    attempts: int,
    params: IKParams | None,
    **check: Any,
) -> tuple[np.ndarray, np.ndarray]:
    """IK + collision for ``rows`` of ``targets``; returns (q (len(rows), dof), status).

    ``check``: :meth:`Robot.check` arguments for those rows (jaw_m, obj, world_T_obj, ...).
    """
    return robot.ik_free(
        arm, targets[rows], seed=seeds[rows], attempts=attempts, params=params, **check
    )


def _pregrasp(
    robot: Robot,
    arm: str,
    obj: str,
    world_T_obj: np.ndarray,
    world_T_tcp: np.ndarray,
    open_jaw_m: np.ndarray,
    params: KeyPoseParams,
    status: np.ndarray,
    q_grasp: np.ndarray,
    q_pre: np.ndarray,
) -> None:
    """IK + collision at the pre-grasp of the rows still ``ok``, seeded from their grasp
    configuration; the open gripper must clear the object at its pose. Updates in place."""
    rows = np.flatnonzero(status == OK)
    if len(rows) == 0:
        return
    pre = offset_local_z(world_T_tcp, -params.pregrasp_m)
    q, st = _solve(
        robot,
        arm,
        pre,
        q_grasp,
        rows,
        jaw_m={arm: open_jaw_m[rows]},
        obj=obj,
        world_T_obj=world_T_obj[rows],
        attempts=params.ik_attempts,
        params=params.ik,
    )
    q_pre[rows] = q
    status[rows] = _relabel(st, PREGRASP_IK_FAIL, PREGRASP_COLLISION)


@dataclass
class TableFeasibility:
    """Result of :func:`table_feasibility` per row: status ('ok' or why not) and the
    configurations (n, dof) rad at grasp, pre-grasp and lift (NaN unless 'ok')."""

    status: np.ndarray  # (n,) '<U20'
    q_grasp: np.ndarray  # (n, dof) rad (NaN where not solved)
    q_pregrasp: np.ndarray
    q_lift: np.ndarray


def table_feasibility(
    robot: Robot,
    arm: str,
    obj: str,
    world_T_obj: np.ndarray,
    obj_T_grasp: np.ndarray,
    jaw_m: np.ndarray,
    open_jaw_m: np.ndarray,
    params: KeyPoseParams,
    seed_q: np.ndarray | None = None,
) -> TableFeasibility:
    """Feasibility of picking an object from the table, row by row.

    world_T_obj, obj_T_grasp: (n, 4, 4) metres; jaw_m: (n,) jaw width at the grasp, open_jaw_m:
    (n,) the wider opening of the approach; seed_q: (n, dof) IK seeds (default home). The other
    arm stays at home. At the grasp the fingers (at ``jaw_m``) may not touch the object, nor
    anything else the robot; the object rests at its pose (not checked against the table). At
    the lift the object is held (attached to the TCP) and checked against robot and table.
    """
    n, dof = len(world_T_obj), robot.arm(arm).dof
    seeds = np.broadcast_to(robot.arm(arm).home if seed_q is None else seed_q, (n, dof)).copy()
    world_T_tcp = world_T_obj @ obj_T_grasp
    status = np.full(n, OK, dtype="<U20")
    q_grasp = np.full((n, dof), np.nan)
    q_pre = np.full((n, dof), np.nan)
    q_lift = np.full((n, dof), np.nan)
    jaw = {arm: jaw_m}
    rows = np.arange(n)
    q, st = _solve(
        robot,
        arm,
        world_T_tcp,
        seeds,
        rows,
        jaw_m=jaw,
        obj=obj,
        world_T_obj=world_T_obj,
        attempts=params.ik_attempts,
        params=params.ik,
    )
    status[rows], q_grasp[rows] = st, q
    _pregrasp(robot, arm, obj, world_T_obj, world_T_tcp, open_jaw_m, params, status, q_grasp, q_pre)
    rows = np.flatnonzero(status == OK)
    if len(rows):
        lift = offset_world_z(world_T_tcp, params.lift_m)
        tcp_T_obj = np.linalg.inv(obj_T_grasp[rows])
        q, st = _solve(
            robot,
            arm,
            lift,
            q_grasp,
            rows,
            jaw_m={arm: jaw_m[rows]},
            obj=obj,
            held_by=arm,
            tcp_T_obj=tcp_T_obj,
            attempts=params.ik_attempts,
            params=params.ik,
        )
        q_lift[rows] = q
        status[rows] = _relabel(st, LIFT_IK_FAIL, LIFT_COLLISION)
    bad = status != OK
    q_grasp[bad] = q_pre[bad] = q_lift[bad] = np.nan
    return TableFeasibility(status, q_grasp, q_pre, q_lift)


def _relabel(status: np.ndarray, ik_label: str, collision_label: str) -> np.ndarray:
    """Statuses of a secondary key pose: IK failures and collisions get their own labels."""
    out = np.asarray(status, dtype="<U20").copy()
    out[np.isin(out, ("ik_fail", "out_of_reach"))] = ik_label
    out[(out != OK) & (out != ik_label)] = collision_label
    return out


@dataclass
class HandoverFeasibility:
    """Result of :func:`handover_feasibility` per row: status ('ok' or why not) and the
    configurations (n, dof) rad at grasp and pre-grasp (NaN unless 'ok')."""

    status: np.ndarray  # (n,)
    q_grasp: np.ndarray  # (n, dof)
    q_pregrasp: np.ndarray


def approach_in_cone(world_T_tcp: np.ndarray, arm: str, cone_deg: float) -> np.ndarray:
    """The paper's hand-over prefilter: the right hand comes from the robot's right (its
    approach axis within ``cone_deg`` of +y, i.e. the palm on the −y side), the left hand from
    the left (approach within ``cone_deg`` of −y). (n, 4, 4) -> (n,) bool."""
    side = 1.0 if arm == "right" else -1.0
    return side * world_T_tcp[:, 1, 2] >= np.cos(np.deg2rad(cone_deg))


def handover_feasibility(
    robot: Robot,
    arm: str,
    obj: str,
    world_T_obj: np.ndarray,
    obj_T_grasp: np.ndarray,
    jaw_m: np.ndarray,
    open_jaw_m: np.ndarray,
    params: KeyPoseParams,
) -> HandoverFeasibility:
    """Feasibility of holding the object in the air at a hand-over pose, row by row.

    At the grasp the object is attached to this arm's TCP and checked against the robot (the
    other arm at home) and the table; at the pre-grasp the open gripper must clear the object
    held at its pose.
    """
    n, dof = len(world_T_obj), robot.arm(arm).dof
    world_T_tcp = world_T_obj @ obj_T_grasp
    seeds = np.broadcast_to(robot.arm(arm).home, (n, dof)).copy()
    status = np.full(n, OK, dtype="<U20")
    q_grasp = np.full((n, dof), np.nan)
    q_pre = np.full((n, dof), np.nan)
    rows = np.arange(n)
    q, st = _solve(
        robot,
        arm,
        world_T_tcp,
        seeds,
        rows,
        jaw_m={arm: jaw_m},
        obj=obj,
        held_by=arm,
        tcp_T_obj=np.linalg.inv(obj_T_grasp),
        attempts=params.ik_attempts,
        params=params.ik,
    )
    status[:], q_grasp[:] = st, q
    _pregrasp(robot, arm, obj, world_T_obj, world_T_tcp, open_jaw_m, params, status, q_grasp, q_pre)
    bad = status != OK
    q_grasp[bad] = q_pre[bad] = np.nan
    return HandoverFeasibility(status, q_grasp, q_pre)


def pair_arm_status(
    robot: Robot,
    q_left: np.ndarray,
    q_right: np.ndarray,
    jaw_left: np.ndarray,
    jaw_right: np.ndarray,
) -> np.ndarray:
    """Self and arm–arm collision of both arms at their hand-over grasps: (n,) status."""
    q = robot.full_q({"left": q_left, "right": q_right})
    st = robot.check(
        q,
        jaw_m={"left": jaw_left, "right": jaw_right},
        categories=("self_collision", "arm_collision"),
    )
    return np.asarray(st, dtype=STATUS_DTYPE)


def rest_status(robot: Robot, obj: str, world_T_obj: np.ndarray) -> np.ndarray:
    """(n,) status of the robot at rest (``q_home``, fingers fully open) with the object
    ``obj`` resting at each pose (n, 4, 4) or (4, 4): 'ok' or 'object_collision'. A task whose
    object touches the robot at rest cannot start there (or end there: the plan returns home),
    whatever grasps it has; nor can an arm regrasp it there at another opening, which changes
    only at rest (:func:`pipeline.motion.segments._to_pregrasp`)."""
    T = np.asarray(world_T_obj, dtype=np.float64).reshape(-1, 4, 4)
    q = np.broadcast_to(robot.q_home, (len(T), robot.nq))
    return robot.check(q, None, obj, T, categories=("object_collision",))
