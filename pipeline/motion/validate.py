"""An independent check of a planned manipulation trajectory (pure; never imports the planner).

A :class:`Trajectory` is the waypoint table of one plan (``trajectories.parquet``, one row per
waypoint, in order). Between consecutive waypoints the robot moves on the straight joint-space
line, the jaws open or close linearly, and a held object follows its holding TCP. The validator
checks, and reports every failure as a readable reason:

* joint limits of every waypoint (straight lines between in-limit waypoints stay in limits);
* collision-freedom of every waypoint and of the interpolated states, at least 4 x denser than
  the planner's final-path resolution (``ValidateParams.density``; ``resolution_rad`` without
  the planner's parameters), with the validator's own collision model
  (:mod:`pipeline.motion.independent`: its own URDF parse, kinematics, shapes and pair rule,
  never ``robot.check``): self, table, arm–arm, and the object (resting: against the robot;
  held: against everything but the holding gripper(s), and against the table unless its lowest
  point is within ``rest_tol_m`` of the table top, i.e. it touches the table it is lifted from /
  put down on). A state fails when a pair overlaps deeper than ``penetration_tol_m``; the
  trajectory's minimum clearance (signed distance, with its pair) and deepest penetration are
  reported, and a clearance below ``margin_m`` is a warning, not a failure;
* holding: the TCP of each holding arm equals ``world_T_obj @ obj_T_grasp`` (a teleporting
  grasp fails here), the grasp does not change while held;
* support: a resting object lies in a stable placement on the table (lowest point on the table
  top, up axis of a placement, centre over the table) and does not move; it is released only
  there (else it was dropped);
* events: grasps and releases happen without motion, one arm at a time; while both arms hold
  (a hand-over) nothing moves and both TCPs are on the object at the same pose.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
import polars as pl

from pipeline.motion.independent import collision_model
from pipeline.motion.params import MotionParams

if TYPE_CHECKING:
    from pipeline.robot.robot import Robot

NONE, BOTH = "none", "both"


@dataclass
class Trajectory:
    """Waypoints of a plan (n rows, in order).

    q: (n, nq) rad; jaw_m: (n, n_arms) metres and grasp: (n, n_arms) int (-1: not holding),
    columns in ``arm_names`` order; world_T_obj: (n, 4, 4) metres; step, segment, index: (n,)
    int; kind (segment kind), arm (moving arms: an arm name, 'both' or 'none'): (n,) str.
    """

    arm_names: tuple[str, ...]
    q: np.ndarray
    jaw_m: np.ndarray
    grasp: np.ndarray
    world_T_obj: np.ndarray
    step: np.ndarray
    segment: np.ndarray
    index: np.ndarray
    kind: np.ndarray
    arm: np.ndarray

    def __len__(self) -> int:
        return len(self.q)

    @property
    def attached(self) -> np.ndarray:
        """(n,) str: the holding arm, 'both' or 'none'."""
        held = self.grasp >= 0
        out = np.full(len(self), NONE, dtype=object)
        for i, a in enumerate(self.arm_names):
            out[held[:, i] & (held.sum(axis=1) == 1)] = a
        out[held.sum(axis=1) > 1] = BOTH
        return out.astype(str)

    def rows(self, sel: np.ndarray) -> Trajectory:
        """The rows ``sel`` (index array or bool mask)."""
        return Trajectory(
            self.arm_names,
            *(getattr(self, f)[sel] for f in _ROW_FIELDS),
        )

    @staticmethod
    def concat(parts: Sequence[Trajectory]) -> Trajectory:
        return Trajectory(
            parts[0].arm_names,
            *(np.concatenate([getattr(p, f) for p in parts]) for f in _ROW_FIELDS),
        )


_ROW_FIELDS = ("q", "jaw_m", "grasp", "world_T_obj", "step", "segment", "index", "kind", "arm")


def trajectory_frame(traj: Trajectory, task_id: int, planner: str, condition: str) -> pl.DataFrame:
    """The rows of table ``trajectories`` for one plan."""
    n = len(traj)
    cols: dict[str, pl.Series] = {
        "task_id": pl.Series(np.full(n, task_id), dtype=pl.Int32),
        "planner": pl.Series([planner] * n, dtype=pl.String),
        "condition": pl.Series([condition] * n, dtype=pl.String),
        "segment": pl.Series(traj.segment, dtype=pl.Int32),
        "index": pl.Series(traj.index, dtype=pl.Int32),
        "step": pl.Series(traj.step, dtype=pl.Int32),
        "kind": pl.Series(traj.kind.astype(str), dtype=pl.String),
        "arm": pl.Series(traj.arm.astype(str), dtype=pl.String),
        "attached": pl.Series(traj.attached, dtype=pl.String),
        "q": pl.Series(np.ascontiguousarray(traj.q, dtype=np.float64)).cast(pl.List(pl.Float64)),
    }
    for i, a in enumerate(traj.arm_names):
        cols[f"jaw_{a}_m"] = pl.Series(traj.jaw_m[:, i], dtype=pl.Float64)
        cols[f"grasp_{a}"] = pl.Series(traj.grasp[:, i], dtype=pl.Int32)
    cols["world_T_obj"] = pl.Series(
        np.ascontiguousarray(traj.world_T_obj, dtype=np.float64), dtype=pl.Array(pl.Float64, (4, 4))
    )
    return pl.DataFrame(cols)


def trajectory_from_frame(df: pl.DataFrame, arm_names: Sequence[str]) -> Trajectory:
    """A Trajectory from rows of table ``trajectories`` (one plan, sorted by segment, index).

    Raises ValueError when the ``attached`` column disagrees with the grasp columns.
    """
    df = df.sort("segment", "index")
    n = len(df)
    traj = Trajectory(
        tuple(arm_names),
        q=np.asarray(df["q"].to_list(), dtype=np.float64).reshape(n, -1),
        jaw_m=np.stack([df[f"jaw_{a}_m"].to_numpy() for a in arm_names], axis=1),
        grasp=np.stack([df[f"grasp_{a}"].to_numpy() for a in arm_names], axis=1).astype(np.int64),
        world_T_obj=df["world_T_obj"].to_numpy().reshape(n, 4, 4).astype(np.float64),
        step=df["step"].to_numpy().astype(np.int64),
        segment=df["segment"].to_numpy().astype(np.int64),
        index=df["index"].to_numpy().astype(np.int64),
        kind=df["kind"].to_numpy().astype(str),
        arm=df["arm"].to_numpy().astype(str),
    )
    bad = np.flatnonzero(traj.attached != df["attached"].to_numpy().astype(str))
    if len(bad):
        raise ValueError(f"row {int(bad[0])}: 'attached' disagrees with the grasp columns")
    return traj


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
    :mod:`pipeline.motion.independent`, never ``robot.check``). obj_T_grasp: per arm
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
    coll, n, clear, skipped = _collisions(robot, obj, traj, obj_T_grasp, verts, object_faces, p)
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


def _where(traj: Trajectory, i: int) -> str:
    return f"row {i} (segment {traj.segment[i]} {traj.kind[i]}, step {traj.step[i]})"


def _limits(robot: Robot, traj: Trajectory, p: ValidateParams) -> list[str]:
    out = []
    for a in traj.arm_names:
        arm = robot.arm(a)
        qa = traj.q[:, arm.q_idx]
        bad = (qa < arm.lower - p.limit_tol_rad) | (qa > arm.upper + p.limit_tol_rad)
        for i, j in zip(*np.nonzero(bad), strict=True):
            out.append(
                f"{_where(traj, int(i))}: {a} joint {int(j)} = {qa[i, j]:.4f} rad outside "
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
            out.append(f"{_where(traj, int(i))}: {a} grasp id {g.max()} not in the grasp table")
            continue
        tcp = robot.fk(a, traj.q[rows][:, robot.arm(a).q_idx]).reshape(-1, 4, 4)
        want = traj.world_T_obj[rows] @ table[g]
        dp = np.linalg.norm(tcp[:, :3, 3] - want[:, :3, 3], axis=1)
        dr = _rot_angle(tcp[:, :3, :3], want[:, :3, :3])
        for r in np.flatnonzero((dp > p.tcp_tol_m) | (dr > p.tcp_tol_rad)):
            out.append(
                f"{_where(traj, int(rows[r]))}: {a} TCP is {dp[r] * 1e3:.1f} mm / "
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
            f"{_where(traj, int(rows[r]))}: the object is held by no gripper and not in a "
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
                out.append(f"{_where(traj, i + 1)}: the holder changes from {a} to {b} at once")
            if dq[i] > p.still_tol_rad:
                out.append(f"{_where(traj, i + 1)}: grasp or release while moving ({a} -> {b})")
            if moved[i]:
                out.append(f"{_where(traj, i + 1)}: the object jumps at a grasp or release")
        elif a == NONE and moved[i]:
            out.append(f"{_where(traj, i + 1)}: the object moves while resting (held by none)")
        elif a != NONE and np.any(traj.grasp[i] != traj.grasp[i + 1]):
            out.append(f"{_where(traj, i + 1)}: the grasp changes while held")
        elif a == BOTH and dq[i] > p.still_tol_rad:
            out.append(f"{_where(traj, i + 1)}: the robot moves while both grippers hold")
    for row, want, name in ((0, init, "initial"), (len(traj) - 1, goal, "goal")):
        if want is None:
            continue
        d = np.linalg.norm(T[row, :3, 3] - want[:3, 3])
        r = float(_rot_angle(T[row, None, :3, :3], want[None, :3, :3])[0])
        if att[row] != NONE or d > p.tcp_tol_m or r > p.tcp_tol_rad:
            out.append(f"{_where(traj, row)}: the object is not resting at the {name} pose")
    return out


# segment kinds in which a gripper is meant to come close to the object (its moving arm's), and
# those in which a held object leaves or reaches the table: left out of the clearance statistic
# (never out of the collision check)
CONTACT_KINDS = ("approach", "retreat", "grasp", "release", "preshape")
TABLE_KINDS = ("lift", "descend")
_CATEGORY_ORDER = ("self_collision", "table_collision", "arm_collision", "object_collision")


@dataclass
class _Clearance:
    min_clearance_m: float = np.inf
    pair: tuple[str, str] | None = None
    where: str = ""
    max_penetration_m: float = 0.0


def _collisions(
    robot: Robot,
    obj: str,
    traj: Trajectory,
    obj_T_grasp: dict[str, np.ndarray],
    verts: np.ndarray,
    faces: np.ndarray | None,
    p: ValidateParams,
) -> tuple[list[str], int, _Clearance, list[tuple[str, str]]]:
    """Check waypoints and interpolated states with the independent collision model
    (:mod:`pipeline.motion.independent`), in chunks of states."""
    model = collision_model(robot, obj, verts, faces)
    src, frac, q, jaw, mode = _states(traj, p)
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
    clear = _Clearance()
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
    where = _where(traj, i)
    return where + (f" towards row {i + 1} at {frac[s]:.2f}" if frac[s] > 0 else "")


def _states(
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
