"""Time parameterisation of a plan's trajectory (pure): positions, velocities and accelerations
in time, within the joint limits, on exactly the path that was collision-checked.

A :class:`~pipeline.motion.validator.trajectory.Trajectory` is a list of waypoints; between
two of them the robot moves on the straight joint-space line. :func:`time_trajectory` gives
each segment of the plan one time law (TOPP-RA, ``toppra``) for all its joints, so two arms
moving together start and arrive together:

* each straight line between two waypoints is timed from rest to rest by TOPP-RA, as fast as
  the joint velocity limits (the URDF's) and acceleration limits (``motion.acceleration_rad_s2``:
  URDFs have none) allow: the timed motion passes through exactly the states the planner and
  the validator checked (roboplan's and MoveIt's "Hermite" mode; a spline through the waypoints
  would cut corners the collision check never saw), at the cost of a stop at every waypoint;
* a grasp, release or preshape event holds every joint still while the jaws move at the
  gripper's speed (``motion.gripper_speed_m_s``).

The result is sampled every ``dt_s`` (and at every segment's end): :class:`TimedTrajectory`.
The validator checks it independently (:mod:`pipeline.motion.validator.dynamics`).
"""

from __future__ import annotations

import functools
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

from pipeline.motion.validator.trajectory import Trajectory
from pipeline.robot.robot import Robot

# toppra reports every solved line at INFO: one plan's lines would fill the log
logging.getLogger("toppra").setLevel(logging.WARNING)

EVENT_KINDS = ("grasp", "release", "preshape")
GRIDPOINTS = 20  # TOPP-RA gridpoints along a straight line
SAFETY = 0.98  # the time law keeps within this fraction of each limit (sampling)


@dataclass(frozen=True)
class Limits:
    """Per joint of q (nq,): velocity (rad/s or m/s) and acceleration limits; the jaws' speed
    (m/s)."""

    velocity: np.ndarray
    acceleration: np.ndarray
    gripper_speed_m_s: float

    def __post_init__(self) -> None:
        for what, v in (("velocity", self.velocity), ("acceleration", self.acceleration)):
            bad = np.flatnonzero(~(np.isfinite(v) & (np.asarray(v) > 0)))
            if len(bad):
                raise ValueError(
                    f"joint {int(bad[0])}'s {what} limit is {v[bad[0]]}: limits must be positive "
                    f"(motion.velocity_rad_s / motion.acceleration_rad_s2)"
                )
        if not self.gripper_speed_m_s > 0:
            raise ValueError(f"motion.gripper_speed_m_s is {self.gripper_speed_m_s}; must be > 0")

    @functools.cached_property
    def constraints(self) -> list:
        """TOPP-RA's joint velocity and acceleration constraints, at SAFETY of the limits."""
        v, a = self.velocity * SAFETY, self.acceleration * SAFETY
        return [
            constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
            constraint.JointAccelerationConstraint(np.stack([-a, a], axis=1)),
        ]


@dataclass
class TimedTrajectory:
    """Samples of a timed plan, in order: t (n,) s from the start; q, qd, qdd (n, nq) in rad,
    rad/s, rad/s²; jaw_m (n, n_arms) m; segment (n,) int; kind (n,) str, the segment's kind
    (transit, approach, ..., or an event: grasp, release, preshape)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    jaw_m: np.ndarray
    segment: np.ndarray
    kind: np.ndarray

    @property
    def duration_s(self) -> float:
        """The time from the first sample to the last."""
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0


def time_trajectory(traj: Trajectory, limits: Limits, dt_s: float) -> TimedTrajectory:
    """The trajectory timed segment by segment (see the module docstring), sampled every
    ``dt_s`` seconds and at each segment's end. Raises ValueError when TOPP-RA finds no time
    law (a limit of zero, say)."""
    return time_samplings(traj, limits, (dt_s,))[0]


def time_samplings(
    traj: Trajectory, limits: Limits, steps: Sequence[float]
) -> list[TimedTrajectory]:
    """The trajectory timed once (:func:`time_trajectory`) and sampled at each of ``steps``
    (seconds): one :class:`TimedTrajectory` per step, all of the same time law (a fine one to
    check, a coarse one to store, say)."""
    parts: list[list[tuple[np.ndarray, ...]]] = [[] for _ in steps]
    t0 = 0.0
    for seg in np.unique(traj.segment):
        rows = np.flatnonzero(traj.segment == seg)
        kind = str(traj.kind[rows[0]])
        if kind in EVENT_KINDS or len(rows) < 2 or _still(traj.q[rows]):
            sampled = [_event(traj, rows, limits, dt) for dt in steps]
        else:
            laws = _laws(traj.q[rows], limits, int(seg))
            jaw = traj.jaw_m[rows[0]][None]
            sampled = [(*m, np.repeat(jaw, len(m[0]), axis=0)) for m in _move(laws, steps)]
        for out, (t, q, qd, qdd, jw) in zip(parts, sampled, strict=True):
            keep = slice(1, None) if out else slice(None)  # the previous end is this start
            n = len(t[keep])
            out.append((t[keep] + t0, q[keep], qd[keep], qdd[keep], jw[keep]))
            out[-1] += (np.full(n, seg), np.full(n, kind))
        t0 += float(sampled[0][0][-1])
    return [TimedTrajectory(*(np.concatenate([p[i] for p in o]) for i in range(7))) for o in parts]


def waypoint_times(traj: Trajectory, limits: Limits) -> np.ndarray:
    """When the timed plan (:func:`time_trajectory`, the same time law) is at each waypoint of
    ``traj``: (n,) s from the start; a repeated waypoint's is the time it is reached, an
    event's rows are spread by the jaws' travel."""
    out = np.zeros(len(traj))
    t0 = 0.0
    for seg in np.unique(traj.segment):
        rows = np.flatnonzero(traj.segment == seg)
        kind = str(traj.kind[rows[0]])
        if kind in EVENT_KINDS or len(rows) < 2 or _still(traj.q[rows]):
            jaw = traj.jaw_m[rows]
            T = float(np.abs(jaw[-1] - jaw[0]).max(initial=0.0)) / limits.gripper_speed_m_s
            travel = np.r_[0.0, np.cumsum(np.abs(np.diff(jaw, axis=0)).max(axis=1, initial=0.0))]
            f = travel / travel[-1] if travel[-1] > 0 else np.ones(len(rows))
            out[rows] = t0 + f * T
        else:
            laws = _laws(traj.q[rows], limits, int(seg))
            ends = t0 + np.r_[0.0, np.cumsum([float(law.duration) for _, _, law in laws])]
            new = np.r_[True, np.abs(np.diff(traj.q[rows], axis=0)).max(axis=1) > 1e-12]
            out[rows] = ends[np.cumsum(new) - 1]
        t0 = float(out[rows[-1]])
    return out


def _still(q: np.ndarray) -> bool:
    return bool(np.abs(q - q[0]).max(initial=0.0) < 1e-12)


_Law = tuple[np.ndarray, np.ndarray, Any]  # a straight line's ends and its TOPP-RA time law


def _laws(waypoints: np.ndarray, limits: Limits, seg: int) -> list[_Law]:
    """The time law of each straight line of a segment, from rest to rest (TOPP-RA)."""
    w = _distinct(waypoints)
    out = []
    for a, b in zip(w[:-1], w[1:], strict=True):
        # two points: the line, its parameter the largest joint's displacement (on [0, 1] a
        # line of 1e-5 rad asks TOPP-RA for path speeds ~1e5 and it finds no law)
        length = float(np.abs(b - a).max())
        path = ta.SplineInterpolator([0.0, length], np.stack([a, b]))
        solver = algo.TOPPRA(
            limits.constraints,
            path,
            gridpoints=np.linspace(0.0, length, GRIDPOINTS),
            solver_wrapper="seidel",
            parametrizer="ParametrizeConstAccel",
        )
        law = solver.compute_trajectory(0.0, 0.0)
        if law is None:
            raise ValueError(f"segment {seg}: TOPP-RA found no time law within the joint limits")
        out.append((a, b, law))
    return out


def _move(laws: list[_Law], steps: Sequence[float]) -> list[tuple[np.ndarray, ...]]:
    """Per step: the lines one after the other, each sampled every step and at its ends."""
    out = []
    for dt_s in steps:
        a0 = laws[0][0] if laws else np.zeros(0)
        z = np.zeros((1, len(a0)))
        pieces = [(np.zeros(1), a0[None], z, z)]
        t0 = 0.0
        for a, b, law in laws:
            T = float(law.duration)
            t = _times(T, dt_s)
            q = law(t)
            q[0], q[-1] = a, b  # exactly the line's ends, at rest
            qd = law(t, 1)
            qd[0], qd[-1] = 0.0, 0.0
            pieces.append((t[1:] + t0, q[1:], qd[1:], law(t, 2)[1:]))
            t0 += T
        out.append(tuple(np.concatenate([p[i] for p in pieces]) for i in range(4)))
    return out


def _times(T: float, dt_s: float) -> np.ndarray:
    """0, dt, 2 dt, ... and T (no sample closer than 1 ns before T)."""
    return np.append(np.arange(0.0, T - 1e-9, dt_s), T) if T > 0 else np.zeros(1)


def _distinct(w: np.ndarray) -> np.ndarray:
    """The waypoints without repeats of the one before (a zero-length line has no time law)."""
    keep = np.r_[True, np.abs(np.diff(w, axis=0)).max(axis=1) > 1e-12]
    return w[keep]


def _event(
    traj: Trajectory, rows: np.ndarray, limits: Limits, dt_s: float
) -> tuple[np.ndarray, ...]:
    """Joints still; the jaws from the segment's first width to its last at the gripper's
    speed (linearly: the validator's jaw states are linear too)."""
    j0, j1 = traj.jaw_m[rows[0]], traj.jaw_m[rows[-1]]
    T = float(np.abs(j1 - j0).max(initial=0.0)) / limits.gripper_speed_m_s
    t = _times(T, dt_s)
    f = (t / T if T > 0 else np.ones_like(t))[:, None]
    jaw = j0 + f * (j1 - j0)
    q = np.repeat(traj.q[rows[-1]][None], len(t), axis=0)
    return t, q, np.zeros_like(q), np.zeros_like(q), jaw


def robot_limits(
    robot: Robot, velocity_rad_s: float, acceleration_rad_s2: float, gripper_speed_m_s: float
) -> Limits:
    """The limits of q: each arm joint's velocity from the URDF (``velocity_rad_s`` where it
    gives none), ``acceleration_rad_s2`` for every joint (URDFs carry no acceleration)."""
    m = robot.model.model
    vel = np.full(robot.nq, float(velocity_rad_s))
    for a in robot.arm_names:
        arm = robot.arm(a)
        for i, jid in zip(arm.q_idx, arm.joint_ids, strict=True):
            v = float(m.velocityLimit[m.joints[int(jid)].idx_v])
            if np.isfinite(v) and v > 0:
                vel[i] = v
    return Limits(vel, np.full(robot.nq, float(acceleration_rad_s2)), float(gripper_speed_m_s))


def joint_names(robot: Robot) -> list[str]:
    """The URDF joint name of each coordinate of q."""
    out = [""] * robot.nq
    for a in robot.arm_names:
        arm = robot.arm(a)
        for i, name in zip(arm.q_idx, arm.joints, strict=True):
            out[int(i)] = name
    return out


def joint_trajectory(timed: TimedTrajectory, names: list[str], arm_names: tuple[str, ...]) -> dict:
    """The timed plan shaped as a ROS ``trajectory_msgs/JointTrajectory`` (joint_names, points
    with positions, velocities, accelerations, time_from_start {sec, nanosec}); each point also
    carries the jaw widths (``jaw_m``, in ``jaw_names`` order) and its segment's kind."""
    points = []
    for k in range(len(timed.t)):
        sec = int(np.floor(timed.t[k]))
        points.append(
            {
                "positions": timed.q[k].tolist(),
                "velocities": timed.qd[k].tolist(),
                "accelerations": timed.qdd[k].tolist(),
                "time_from_start": {"sec": sec, "nanosec": int(round((timed.t[k] - sec) * 1e9))},
                "jaw_m": timed.jaw_m[k].tolist(),
                "segment": int(timed.segment[k]),
                "kind": str(timed.kind[k]),
            }
        )
    return {"joint_names": list(names), "jaw_names": list(arm_names), "points": points}


def trajectory_csv(timed: TimedTrajectory, names: list[str], arm_names: tuple[str, ...]) -> str:
    """The timed plan as CSV: t, segment, kind, each joint's position, velocity and
    acceleration, each jaw's width."""
    head = ["t_s", "segment", "kind"]
    head += [f"{n}{s}" for s in ("", "_vel", "_acc") for n in names]
    head += [f"jaw_{a}_m" for a in arm_names]
    rows = [",".join(head)]
    for k in range(len(timed.t)):
        vals = [repr(float(timed.t[k])), str(int(timed.segment[k])), str(timed.kind[k])]
        vals += [repr(float(v)) for v in (*timed.q[k], *timed.qd[k], *timed.qdd[k])]
        vals += [repr(float(v)) for v in timed.jaw_m[k]]
        rows.append(",".join(vals))
    return "\n".join(rows) + "\n"
