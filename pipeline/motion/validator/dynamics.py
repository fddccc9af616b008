"""The validator's check of a timed plan (pure), independent of the time parameterisation.

:func:`check_timing` takes the samples of a timed plan (times, positions, jaw widths: what a
controller would be sent), the waypoint trajectory that the collision check walked, and the
limits read from the URDF text here (never from pinocchio's model or the parameteriser's
:class:`~pipeline.motion.timing.Limits`), and checks, from the positions alone (finite
differences, not the velocities the parameteriser reports):

* times start at 0 and increase;
* every joint within its URDF position limits, its velocity within the URDF's velocity limit
  and its acceleration within ``acceleration_rad_s2`` (``tol``: a relative tolerance, for the
  finite differences' rounding);
* every sample on the checked path: within ``path_tol`` of the straight line between two
  consecutive waypoints of its segment (so no state the collision check did not see), the
  plan's first and last waypoints at its ends;
* grasps, releases and preshapes with every joint still, the jaws no faster than the gripper.

A two-arm segment's arms cannot drift apart in time unseen: the path check measures the whole
configuration against the straight line in the space of both arms' joints, so one arm ahead of
the other along its line leaves the line.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pipeline.motion.validator.trajectory import Trajectory

if TYPE_CHECKING:
    from pipeline.motion.params import MotionParams
    from pipeline.motion.timing import TimedTrajectory
    from pipeline.robot.robot import Robot

EVENT_KINDS = ("grasp", "release", "preshape")


def urdf_limits(urdf_xml: str, names: list[str]) -> tuple[np.ndarray, ...]:
    """(lower, upper, velocity) per joint name from the URDF's ``<limit>`` elements (a
    continuous joint without limits: ±inf; a velocity of 0 or none: inf, unchecked)."""
    limits = {}
    for j in ET.fromstring(urdf_xml).findall("joint"):
        el = j.find("limit")
        lo = float(el.get("lower", "-inf")) if el is not None else -np.inf
        hi = float(el.get("upper", "inf")) if el is not None else np.inf
        v = float(el.get("velocity", "0")) if el is not None else 0.0
        if j.get("type") == "continuous" and el is not None and "lower" not in el.attrib:
            lo, hi = -np.inf, np.inf
        limits[j.get("name", "")] = (lo, hi, v if v > 0 else np.inf)
    missing = [n for n in names if n not in limits]
    if missing:
        raise ValueError(f"joints {missing} are not in the URDF")
    return tuple(np.array([limits[n][k] for n in names]) for k in range(3))


def check_timing(
    t: np.ndarray,
    q: np.ndarray,
    jaw_m: np.ndarray,
    segment: np.ndarray,
    traj: Trajectory,
    limits: tuple[np.ndarray, np.ndarray, np.ndarray],
    acceleration_rad_s2: float,
    gripper_speed_m_s: float,
    tol: float = 0.01,
    path_tol: float = 1e-9,
) -> list[str]:
    """Reasons the timed samples break a limit or leave the checked path (empty: they pass);
    see the module docstring. t (n,) s, q (n, nq) rad, jaw_m (n, n_arms) m, segment (n,)."""
    lower, upper, vmax = limits
    out: list[str] = []
    dt = np.diff(t)
    if len(t) == 0 or abs(t[0]) > 1e-12 or np.any(dt <= 0):
        return ["timing: times do not start at 0 and increase"]
    out += _over("position below the lower limit", lower - q, 1e-9, t)
    out += _over("position above the upper limit", q - upper, 1e-9, t)
    v = np.abs(np.diff(q, axis=0)) / dt[:, None]
    out += _over("velocity over the limit", v - vmax * (1 + tol), 0.0, t[1:])
    if len(t) > 2:  # second differences: a mean of the acceleration over two steps
        mid = (dt[1:] + dt[:-1]) / 2.0
        a = np.abs(np.diff(np.diff(q, axis=0) / dt[:, None], axis=0)) / mid[:, None]
        excess = a - acceleration_rad_s2 * (1 + tol)
        out += _over("acceleration over the limit", excess, 0.0, t[1:-1])
    out += _on_path(t, q, segment, traj, path_tol)
    out += _events(t, q, jaw_m, segment, traj, gripper_speed_m_s * (1 + tol))
    return out


def _over(what: str, excess: np.ndarray, tol: float, t: np.ndarray) -> list[str]:
    """The worst (sample, joint) of ``excess`` (n, nq) above ``tol``, at times t (n,)."""
    i, j = np.unravel_index(np.argmax(excess), excess.shape)
    if excess[i, j] <= tol:
        return []
    return [f"timing: {what} at t = {float(t[i]):.3f} s, joint {int(j)} (by {excess[i, j]:.3g})"]


def _on_path(
    t: np.ndarray, q: np.ndarray, segment: np.ndarray, traj: Trajectory, tol: float
) -> list[str]:
    out = []
    if not np.allclose(q[0], traj.q[0], atol=tol) or not np.allclose(q[-1], traj.q[-1], atol=tol):
        out.append("timing: the timed plan does not start and end at the plan's waypoints")
    for seg in np.unique(segment):
        w = traj.q[traj.segment == seg]
        x = q[segment == seg]
        if len(w) == 0:
            out.append(f"timing: segment {int(seg)} is not in the plan")
            continue
        if len(w) == 1:
            d = np.abs(x - w[0]).max(axis=1)
        else:  # distance to the nearest of the segment's straight lines
            a, b = w[:-1], w[1:]
            ab = b - a
            den = np.maximum(np.einsum("kj,kj->k", ab, ab), 1e-300)
            u = np.clip(np.einsum("nkj,kj->nk", x[:, None] - a[None], ab) / den, 0.0, 1.0)
            d = np.abs(a[None] + u[..., None] * ab[None] - x[:, None]).max(axis=2).min(axis=1)
        scale = max(1.0, float(np.abs(w).max()))
        if d.max(initial=0.0) > tol * scale:
            k = int(np.argmax(d))
            ts = t[segment == seg][k]
            out.append(
                f"timing: segment {int(seg)} leaves the checked path at t = {ts:.3f} s "
                f"(by {d[k]:.3g} rad)"
            )
    return out


def _events(
    t: np.ndarray,
    q: np.ndarray,
    jaw_m: np.ndarray,
    segment: np.ndarray,
    traj: Trajectory,
    speed: float,
) -> list[str]:
    out = []
    dt = np.diff(t)
    jv = np.abs(np.diff(jaw_m, axis=0)) / dt[:, None]
    same = segment[1:] == segment[:-1]
    for seg in np.unique(segment):
        kinds = traj.kind[traj.segment == seg]
        if not len(kinds) or str(kinds[0]) not in EVENT_KINDS:
            continue
        rows = np.flatnonzero(segment == seg)
        if np.abs(q[rows] - q[rows[0]]).max(initial=0.0) > 1e-12:
            out.append(f"timing: a joint moves during {kinds[0]} (segment {int(seg)})")
        steps = rows[:-1][same[rows[:-1]]]
        if len(steps) and jv[steps].max(initial=0.0) > speed:
            out.append(f"timing: the jaws move faster than the gripper's speed in segment {seg}")
    return out


def robot_urdf_limits(
    robot: Robot, names: list[str], velocity_rad_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lower, upper, velocity) of joints ``names`` read from the robot's URDF text (the
    description file the planner loaded), ``velocity_rad_s`` where it gives no velocity."""
    if robot.urdf_path is None:
        raise ValueError(f"robot '{robot.name}' has no description file to read limits from")
    lower, upper, vel = urdf_limits(Path(robot.urdf_path).read_text(), names)
    return lower, upper, np.where(np.isfinite(vel), vel, velocity_rad_s)


def timing_reasons(
    robot: Robot, timed: TimedTrajectory, traj: Trajectory, names: list[str], params: MotionParams
) -> list[str]:
    """:func:`check_timing` of a timed plan against the limits of the robot's URDF text
    (:func:`robot_urdf_limits`) and the configured acceleration and gripper speed."""
    return check_timing(
        timed.t,
        timed.q,
        timed.jaw_m,
        timed.segment,
        traj,
        robot_urdf_limits(robot, names, params.velocity_rad_s),
        params.acceleration_rad_s2,
        params.gripper_speed_m_s,
    )
