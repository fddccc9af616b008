"""The walk of a trajectory: its interpolated states and their collision check.

States are the waypoints and the states interpolated between them, at least 4 x denser than
the planner's final-path resolution (``ValidateParams.resolution_rad`` / ``jaw_step_m``;
:func:`states`), checked in chunks with the validator's own collision model
(:mod:`~pipeline.motion.validator.model`; never ``robot.check``): self, table, arm-arm, and the
object (resting: against the robot; held: against everything but the holding gripper(s), and
against the table unless its lowest point is within ``rest_tol_m`` of the table top, i.e. it
touches the table it is lifted from / put down on). A state fails when a pair overlaps deeper
than ``penetration_tol_m``; the trajectory's minimum clearance (signed distance, with its pair
and state) and deepest penetration are kept (:func:`collisions`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from pipeline.motion.validator.model import collision_model
from pipeline.motion.validator.trajectory import BOTH, NONE, Trajectory, row_label

if TYPE_CHECKING:
    from pipeline.motion.validator.verdict import ValidateParams
    from pipeline.robot.robot import Robot

# segment kinds in which a gripper is meant to come close to the object (its moving arm's), and
# those in which a held object leaves or reaches the table: left out of the clearance statistic
# (never out of the collision check)
CONTACT_KINDS = ("approach", "retreat", "grasp", "release", "preshape")
TABLE_KINDS = ("lift", "descend")
_CATEGORY_ORDER = ("self_collision", "table_collision", "arm_collision", "object_collision")


@dataclass
class Clearance:
    """The trajectory's minimum clearance (m) with its shape pair and state, and its deepest
    penetration (m)."""

    min_clearance_m: float = np.inf
    pair: tuple[str, str] | None = None
    where: str = ""
    max_penetration_m: float = 0.0


def collisions(
    robot: Robot,
    obj: str,
    traj: Trajectory,
    obj_T_grasp: dict[str, np.ndarray],
    verts: np.ndarray,
    faces: np.ndarray | None,
    p: ValidateParams,
) -> tuple[list[str], int, Clearance, list[tuple[str, str]]]:
    """Check waypoints and interpolated states with the independent collision model
    (:mod:`~pipeline.motion.validator.model`), in chunks of states."""
    model = collision_model(robot, obj, verts, faces)
    src, frac, q, jaw, mode = states(traj, p)
    names = traj.arm_names
    holder = np.full(len(q), -1)
    for k, a in enumerate(names):
        holder[(mode == a) & (holder < 0)] = k
    holder[mode == BOTH] = 0
    obj_T = traj.world_T_obj[src].copy()
    for k, a in enumerate(names):
        sel = np.flatnonzero(holder == k)
        if len(sel):
            obj_T[sel] = np.linalg.inv(obj_T_grasp[a][traj.grasp[src[sel], k]])
    pairs, cat = model.pairs, model.category
    is_obj = cat == "object_collision"
    other = np.where(pairs[:, 0] == model.object_index, pairs[:, 1], pairs[:, 0])
    vs_table = is_obj & (other == model.table_index)
    grip_arm = np.full(len(pairs), -1)
    for k, a in enumerate(names):
        f = model.gripper_first[a]
        grip_arm[is_obj & (other >= f) & (other < f + 5)] = k
    top = robot.table.height_m if robot.table is not None else -np.inf
    kind, moving = traj.kind[src], traj.arm[src]
    worst: dict[int, dict[str, tuple[float, str, str]]] = {}  # state -> category -> deepest
    clear = Clearance()
    for c0 in range(0, len(q), p.chunk_states):
        c = slice(c0, min(c0 + p.chunk_states, len(q)))
        T = model.shape_poses(q[c], jaw[c], holder[c], obj_T[c])
        world_T_obj = T[:, model.object_index]
        low = (world_T_obj[:, 2, :3] @ verts.T).min(axis=1) + world_T_obj[:, 2, 3]
        touching = np.abs(low - top) <= p.rest_tol_m
        active = np.ones((len(T), len(pairs)), dtype=bool)
        counted = np.ones_like(active)
        m = mode[c]
        for k, a in enumerate(names):
            holds = (m == a) | (m == BOTH)
            active[np.ix_(holds, grip_arm == k)] = False
            near = np.isin(kind[c], CONTACT_KINDS) & ((moving[c] == a) | (moving[c] == BOTH))
            counted[np.ix_(near, grip_arm == k)] = False
        active[np.ix_((m == NONE) | touching, vs_table)] = False
        counted[np.ix_(np.isin(kind[c], TABLE_KINDS), vs_table)] = False
        got = model.check(T, active, counted & active, p.margin_m, p.penetration_tol_m)
        for s, category, a_name, b_name, depth in got.colliding:
            per = worst.setdefault(c0 + s, {})
            if depth > per.get(category, (-1.0,))[0]:
                per[category] = (depth, a_name, b_name)
        clear.max_penetration_m = max(clear.max_penetration_m, got.max_penetration_m)
        if got.min_clearance_m < clear.min_clearance_m:
            clear.min_clearance_m, clear.pair = got.min_clearance_m, got.clearance_pair
            clear.where = _state_where(traj, src, frac, c0 + got.clearance_state)
    out = []
    for s in sorted(worst):
        hits = "; ".join(
            f"{c} {worst[s][c][1]} / {worst[s][c][2]} {worst[s][c][0] * 1e3:.1f} mm deep"
            for c in _CATEGORY_ORDER
            if c in worst[s]
        )
        out.append(f"{_state_where(traj, src, frac, s)}: {hits} (held by {traj.attached[src[s]]})")
    return out, len(q), clear, list(model.home_colliding)


def _state_where(traj: Trajectory, src: np.ndarray, frac: np.ndarray, s: int) -> str:
    i = int(src[s])
    return row_label(traj, i) + (f" towards row {i + 1} at {frac[s]:.2f}" if frac[s] > 0 else "")


def states(
    traj: Trajectory, p: ValidateParams
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Waypoints and interpolated states: source row (m,), fraction towards the next row (m,),
    q (m, nq), jaw (m, n_arms) and object mode (m,): none / an arm / both; between two rows
    that differ (a grasp or release) the mode with fewer holders."""
    n = len(traj)
    att = traj.attached
    src, frac = [np.arange(n)], [np.zeros(n)]
    if n > 1:
        dq = np.abs(np.diff(traj.q, axis=0)).max(axis=1)
        dj = np.abs(np.diff(traj.jaw_m, axis=0)).max(axis=1)
        k = np.maximum(np.ceil(dq / p.resolution_rad), np.ceil(dj / p.jaw_step_m)).astype(int)
        inner = np.maximum(k - 1, 0)  # interpolated states between row i and i + 1
        rows = np.repeat(np.arange(n - 1), inner)
        offset = np.arange(len(rows)) - np.repeat(np.cumsum(inner) - inner, inner)
        src.append(rows)
        frac.append((offset + 1) / k[rows])
    s, f = np.concatenate(src), np.concatenate(frac)
    nxt = np.minimum(s + 1, n - 1)
    q = traj.q[s] + f[:, None] * (traj.q[nxt] - traj.q[s])
    jaw = traj.jaw_m[s] + f[:, None] * (traj.jaw_m[nxt] - traj.jaw_m[s])
    mode = att[s].copy()
    fewer = np.where(att[nxt] == NONE, NONE, np.where(att[s] == BOTH, att[nxt], att[s]))
    change = (f > 0) & (att[s] != att[nxt])
    mode[change] = fewer[change]
    return s, f, q, jaw, mode
