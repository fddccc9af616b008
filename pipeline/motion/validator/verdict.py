"""The validator's verdict on a trajectory: ``ok`` only if every check passes, with readable
reasons (pure; never imports the planner).

The checks, each a list of reasons:

* joint limits of every waypoint (straight lines between in-limit waypoints stay in limits);
* collision-freedom of every waypoint and of the interpolated states
  (:mod:`~pipeline.motion.validator.walk`); the minimum clearance (signed distance, with its
  pair) and the deepest penetration are reported, and a clearance below ``margin_m`` is a
  warning, not a failure;
* holding: the TCP of each holding arm equals ``world_T_obj @ obj_T_grasp`` (a teleporting
  grasp fails here), the grasp does not change while held;
* support: a resting object lies in a stable placement on the table (lowest point on the table
  top, up axis of a placement, centre over the table) and does not move; it is released only
  there (else it was dropped);
* events: grasps and releases happen without motion, one arm at a time; while both arms hold
  (a hand-over) nothing moves and both TCPs are on the object at the same pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from pipeline.motion.params import MotionParams
from pipeline.motion.validator.trajectory import BOTH, NONE, Trajectory, row_label
from pipeline.motion.validator.walk import collisions

if TYPE_CHECKING:
    from pipeline.robot.robot import Robot


@dataclass(frozen=True)
class ValidateParams:
    """The validator's settings. Interpolation: with the planner's ``MotionParams`` given to
    :func:`validate`, states are ``density`` times denser than its final-path resolution
    (``verify_resolution_rad``, ``jaw_step_m``), or finer if ``resolution_rad`` / ``jaw_step_m``
    here are finer; without them these two are used as they are (their defaults: 4 x the
    default motion config's 0.005 rad and 2 mm)."""

    resolution_rad: float = 0.00125  # max joint step between collision-checked states
    jaw_step_m: float = 0.0005  # max jaw step between checked states at a grasp / release
    density: float = 4.0  # times denser than the planner (at least 4: issue 14)
    margin_m: float = 0.005  # clearance below it: a warning, not a rejection
    penetration_tol_m: float = 1e-4  # a state collides when a pair is deeper than this
    chunk_states: int = 2048  # states per batch (memory: ~30 shapes x 16 floats a state)
    limit_tol_rad: float = 1e-6
    tcp_tol_m: float = 1e-3  # TCP vs world_T_obj @ obj_T_grasp, and object pose continuity
    tcp_tol_rad: float = 1e-2
    rest_tol_m: float = 2e-3  # a resting object's lowest point vs the table top
    placement_tol_rad: float = 2e-2  # up axis vs the nearest stable placement
    still_tol_rad: float = 1e-9  # "no motion" at events
    max_reasons: int = 20

    def for_planner(self, motion: MotionParams | None) -> ValidateParams:
        """These settings with the interpolation ``density`` times denser than ``motion``'s."""
        if motion is None:
            return self
        return replace(
            self,
            resolution_rad=min(self.resolution_rad, motion.verify_resolution_rad / self.density),
            jaw_step_m=min(self.jaw_step_m, motion.jaw_step_m / self.density),
        )


@dataclass
class Validation:
    """ok: every check passed. Clearance (metres) is the smallest signed distance of a checked
    pair over the trajectory's states, leaving out intended contacts (a gripper and the object
    in its approach / grasp / release / retreat, a held object and the table in lift / descend);
    ``clearance_pair`` names its two shapes. max_penetration_m: the deepest overlap of any checked
    pair (0 if none). warnings: clearance below ``margin_m`` and the shape pairs the independent
    model does not check because they collide at home."""

    ok: bool
    reasons: list[str] = field(default_factory=list)
    n_checked: int = 0  # collision-checked states
    min_clearance_m: float = float("nan")
    max_penetration_m: float = float("nan")
    clearance_pair: tuple[str, str] | None = None
    warnings: list[str] = field(default_factory=list)

    def __bool__(self) -> bool:
        return self.ok


def validate(
    robot: Robot,
    obj: str,
    traj: Trajectory,
    obj_T_grasp: dict[str, np.ndarray],
    object_vertices: np.ndarray,
    placements: np.ndarray | None = None,
    world_T_init: np.ndarray | None = None,
    world_T_goal: np.ndarray | None = None,
    params: ValidateParams | None = None,
    motion: MotionParams | None = None,
    object_faces: np.ndarray | None = None,
) -> Validation:
    """Check a trajectory; ``ok`` only if every check passes.

    robot: its layout, grippers and table (collisions use the independent model of
    the walk of :mod:`~pipeline.motion.validator.walk`, never ``robot.check``). obj_T_grasp: per arm
    (n_grasps, 4, 4), the grasp table of its gripper. object_vertices: (k, 3) object frame,
    metres; object_faces: (f, 3) the mesh's triangles (the collision model then uses the mesh
    itself, else the convex hull of the vertices, which is too big for a non-convex object).
    placements: (p, 4, 4) ``table_T_obj`` stable placements (None: only lying on the table is
    checked). world_T_init / world_T_goal: (4, 4) where the object must be at the
    first / last row. motion: the planner's parameters (the interpolation is made
    ``params.density`` times denser than its final-path resolution).
    """
    p = (params or ValidateParams()).for_planner(motion)
    if len(traj) == 0:
        return Validation(False, ["empty trajectory"])
    verts = np.asarray(object_vertices, dtype=np.float64)
    reasons: list[str] = []
    reasons += _limits(robot, traj, p)
    reasons += _holding(robot, traj, obj_T_grasp, p)
    reasons += _resting(robot, traj, verts, placements, p)
    reasons += _transitions(traj, world_T_init, world_T_goal, p)
    coll, n, clear, skipped = collisions(robot, obj, traj, obj_T_grasp, verts, object_faces, p)
    reasons += coll
    warnings = []
    if clear.min_clearance_m < p.margin_m:
        assert clear.pair is not None
        warnings.append(
            f"{clear.where}: clearance {clear.min_clearance_m * 1e3:.1f} mm between "
            f"{clear.pair[0]} and {clear.pair[1]} is below the margin {p.margin_m * 1e3:.1f} mm"
        )
    if skipped:
        warnings.append(
            "not checked (in collision at home): " + ", ".join(f"{a} / {b}" for a, b in skipped)
        )
    return Validation(
        not reasons,
        reasons[: p.max_reasons],
        n,
        clear.min_clearance_m if np.isfinite(clear.min_clearance_m) else float("nan"),
        clear.max_penetration_m,
        clear.pair,
        warnings,
    )


def _limits(robot: Robot, traj: Trajectory, p: ValidateParams) -> list[str]:
    out = []
    for a in traj.arm_names:
        arm = robot.arm(a)
        qa = traj.q[:, arm.q_idx]
        bad = (qa < arm.lower - p.limit_tol_rad) | (qa > arm.upper + p.limit_tol_rad)
        for i, j in zip(*np.nonzero(bad), strict=True):
            out.append(
                f"{row_label(traj, int(i))}: {a} joint {int(j)} = {qa[i, j]:.4f} rad outside "
                f"[{arm.lower[j]:.4f}, {arm.upper[j]:.4f}] (joint limit)"
            )
    return out


def _rot_angle(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """(n,) angle between rotations (n, 3, 3), rad."""
    c = (np.einsum("nji,nji->n", Ra, Rb) - 1.0) / 2.0
    return np.arccos(np.clip(c, -1.0, 1.0))


def _holding(
    robot: Robot, traj: Trajectory, obj_T_grasp: dict[str, np.ndarray], p: ValidateParams
) -> list[str]:
    out = []
    for k, a in enumerate(traj.arm_names):
        rows = np.flatnonzero(traj.grasp[:, k] >= 0)
        if not len(rows):
            continue
        g = traj.grasp[rows, k]
        table = obj_T_grasp[a]
        if g.max() >= len(table):
            i = rows[int(np.argmax(g))]
            out.append(f"{row_label(traj, int(i))}: {a} grasp id {g.max()} not in the grasp table")
            continue
        tcp = robot.fk(a, traj.q[rows][:, robot.arm(a).q_idx]).reshape(-1, 4, 4)
        want = traj.world_T_obj[rows] @ table[g]
        dp = np.linalg.norm(tcp[:, :3, 3] - want[:, :3, 3], axis=1)
        dr = _rot_angle(tcp[:, :3, :3], want[:, :3, :3])
        for r in np.flatnonzero((dp > p.tcp_tol_m) | (dr > p.tcp_tol_rad)):
            out.append(
                f"{row_label(traj, int(rows[r]))}: {a} TCP is {dp[r] * 1e3:.1f} mm / "
                f"{np.rad2deg(dr[r]):.1f} deg off its grasp g{g[r]} on the object (grasp teleport)"
            )
    return out


def _resting(
    robot: Robot,
    traj: Trajectory,
    verts: np.ndarray,
    placements: np.ndarray | None,
    p: ValidateParams,
) -> list[str]:
    rows = np.flatnonzero(traj.attached == NONE)
    table = robot.table
    if not len(rows) or table is None:
        return [] if table is not None else ["no table: the object cannot rest"]
    T = traj.world_T_obj[rows]
    world = np.einsum("nij,kj->nki", T[:, :3, :3], verts) + T[:, None, :3, 3]
    low = world[:, :, 2].min(axis=1) - table.height_m
    centre = world[:, :, :2].mean(axis=1)
    half = np.asarray(table.size_xy_m) / 2.0
    inside = np.all(np.abs(centre - np.asarray(table.center_xy_m)) <= half, axis=1)
    ok = (np.abs(low) <= p.rest_tol_m) & inside
    if placements is not None and len(placements):
        up = T[:, 2, :3]  # world z in the object frame
        up_p = np.asarray(placements)[:, 2, :3]
        ang = np.arccos(np.clip(up @ up_p.T, -1.0, 1.0)).min(axis=1)
        ok &= ang <= p.placement_tol_rad
    out = []
    for r in np.flatnonzero(~ok):
        out.append(
            f"{row_label(traj, int(rows[r]))}: the object is held by no gripper and not in a "
            f"stable placement on the table (lowest point {low[r] * 1e3:+.1f} mm from the top; "
            "dropped)"
        )
    return out


_ALLOWED = {(NONE, "arm"), ("arm", NONE), ("arm", BOTH), (BOTH, "arm")}


def _transitions(
    traj: Trajectory, init: np.ndarray | None, goal: np.ndarray | None, p: ValidateParams
) -> list[str]:
    out = []
    att = traj.attached
    dq = np.abs(np.diff(traj.q, axis=0)).max(axis=1) if len(traj) > 1 else np.zeros(0)
    T = traj.world_T_obj
    dpos = np.linalg.norm(np.diff(T[:, :3, 3], axis=0), axis=1)
    drot = _rot_angle(T[:-1, :3, :3], T[1:, :3, :3])
    moved = (dpos > p.tcp_tol_m) | (drot > p.tcp_tol_rad)
    for i in range(len(traj) - 1):
        a, b = att[i], att[i + 1]
        if a != b:
            kind = tuple(NONE if x == NONE else BOTH if x == BOTH else "arm" for x in (a, b))
            if kind not in _ALLOWED:
                out.append(f"{row_label(traj, i + 1)}: the holder changes from {a} to {b} at once")
            if dq[i] > p.still_tol_rad:
                out.append(f"{row_label(traj, i + 1)}: grasp or release while moving ({a} -> {b})")
            if moved[i]:
                out.append(f"{row_label(traj, i + 1)}: the object jumps at a grasp or release")
        elif a == NONE and moved[i]:
            out.append(f"{row_label(traj, i + 1)}: the object moves while resting (held by none)")
        elif a != NONE and np.any(traj.grasp[i] != traj.grasp[i + 1]):
            out.append(f"{row_label(traj, i + 1)}: the grasp changes while held")
        elif a == BOTH and dq[i] > p.still_tol_rad:
            out.append(f"{row_label(traj, i + 1)}: the robot moves while both grippers hold")
    for row, want, name in ((0, init, "initial"), (len(traj) - 1, goal, "goal")):
        if want is None:
            continue
        d = np.linalg.norm(T[row, :3, 3] - want[:3, 3])
        r = float(_rot_angle(T[row, None, :3, :3], want[None, :3, :3])[0])
        if att[row] != NONE or d > p.tcp_tol_m or r > p.tcp_tol_rad:
            out.append(f"{row_label(traj, row)}: the object is not resting at the {name} pose")
    return out
