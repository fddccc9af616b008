"""Timed plans: TOPP-RA per straight line within the URDF's velocity and the configured
acceleration limits, on exactly the checked path; the validator's independent timing check
refuses a trajectory made too fast, one that leaves the path, or joints moving during a grasp.
"""

from __future__ import annotations

import json
from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from pipeline.motion.planner import plan_motion
from pipeline.motion.timing import (
    Limits,
    joint_names,
    joint_trajectory,
    robot_limits,
    time_samplings,
    time_trajectory,
    trajectory_csv,
    waypoint_times,
)
from pipeline.motion.validator.dynamics import check_timing, timing_reasons, urdf_limits
from pipeline.motion.validator.trajectory import Trajectory
from tests.conftest import default_config
from tests.motion.conftest import handover_plan, pick_place_plan, scene

PARAMS = default_config().motion


@lru_cache(maxsize=2)
def _timed(which: str):  # noqa: ANN202
    robot, _ = scene()
    steps, _, _ = pick_place_plan() if which == "pick_place" else handover_plan()
    traj = plan_motion(robot, "block", steps, PARAMS, seed=1).trajectory
    assert traj is not None
    m = PARAMS
    limits = robot_limits(robot, m.velocity_rad_s, m.acceleration_rad_s2, m.gripper_speed_m_s)
    return robot, traj, time_trajectory(traj, limits, m.timing_dt_s), limits


def _check(robot, timed, traj, t=None, q=None):  # noqa: ANN001, ANN202
    names = joint_names(robot)
    lim = urdf_limits(Path(robot.urdf_path).read_text(), names)
    return check_timing(
        timed.t if t is None else t,
        timed.q if q is None else q,
        timed.jaw_m,
        timed.segment,
        traj,
        lim,
        PARAMS.acceleration_rad_s2,
        PARAMS.gripper_speed_m_s,
    )


@pytest.mark.parametrize("which", ["pick_place", "handover"])
def test_timed_plans_keep_the_limits_and_the_checked_path(which: str) -> None:
    robot, traj, timed, limits = _timed(which)
    assert timing_reasons(robot, timed, traj, joint_names(robot), PARAMS) == []
    assert np.all(np.diff(timed.t) > 0) and timed.t[0] == 0.0
    assert np.allclose(limits.velocity, 0.5)  # nextage's URDF: 0.5 rad/s every arm joint
    assert np.abs(timed.qd).max() <= 0.5 + 1e-9
    assert np.abs(timed.qdd).max() <= PARAMS.acceleration_rad_s2 + 1e-9
    np.testing.assert_array_equal(timed.q[0], traj.q[0])
    np.testing.assert_array_equal(timed.q[-1], traj.q[-1])
    # every segment is there, in order, and ends at rest (where the next one starts)
    assert list(np.unique(timed.segment)) == list(np.unique(traj.segment))
    ends = np.r_[np.flatnonzero(np.diff(timed.segment)), len(timed.t) - 1]
    assert np.abs(timed.qd[ends]).max() < 1e-6 and np.abs(timed.qd[0]).max() == 0.0
    # a grasp takes its jaw travel over the gripper's speed, every joint still
    grasps = np.unique(timed.segment[timed.kind == "grasp"])
    assert len(grasps)
    for g in grasps:
        rows = timed.segment == g
        assert np.abs(np.diff(timed.q[rows], axis=0)).max(initial=0) == 0
        travel = np.abs(timed.jaw_m[rows][-1] - timed.jaw_m[np.flatnonzero(rows)[0] - 1]).max()
        span = timed.t[rows][-1] - timed.t[np.flatnonzero(rows)[0] - 1]
        assert span == pytest.approx(travel / PARAMS.gripper_speed_m_s)


def test_too_fast_off_the_path_or_moving_at_a_grasp_is_refused() -> None:
    robot, traj, timed, _ = _timed("handover")
    assert _check(robot, timed, traj) == []
    fast = _check(robot, timed, traj, t=timed.t * 0.8)
    assert any("velocity over the limit" in r for r in fast)
    assert any("acceleration over the limit" in r for r in fast)
    q = timed.q.copy()
    mid = np.flatnonzero(timed.kind == "transit")[5]
    q[mid] += 1e-4  # 0.1 mrad off the line: slow enough for the limits, off the path
    off = _check(robot, timed, traj, q=q)
    assert any("leaves the checked path" in r for r in off), off
    q = timed.q.copy()
    g = np.flatnonzero(timed.kind == "grasp")
    q[g[len(g) // 2] :, 0] += 1e-9 * np.arange(len(q) - g[len(g) // 2])
    assert any("a joint moves during grasp" in r for r in _check(robot, timed, traj, q=q))


def test_export_is_joint_trajectory_shaped(tmp_path: Path) -> None:
    robot, _, timed, _ = _timed("pick_place")
    names = joint_names(robot)
    doc = json.loads(json.dumps(joint_trajectory(timed, names, robot.arm_names)))
    assert doc["joint_names"] == names and len(names) == robot.nq
    stamps = [p["time_from_start"] for p in doc["points"]]
    t = [s["sec"] + s["nanosec"] * 1e-9 for s in stamps]
    assert np.all(np.diff(t) > 0) and len(t) == len(timed.t)
    p = doc["points"][len(t) // 2]
    assert len(p["positions"]) == len(p["velocities"]) == len(p["accelerations"]) == robot.nq
    rows = trajectory_csv(timed, names, robot.arm_names).splitlines()
    assert len(rows) == len(t) + 1 and rows[0].startswith("t_s,segment,kind,")


def test_limits_that_allow_no_motion_are_refused() -> None:
    _, _, _, limits = _timed("pick_place")
    with pytest.raises(ValueError, match="velocity limit is 0.0: limits must be positive"):
        replace(limits, velocity=np.zeros_like(limits.velocity))
    with pytest.raises(ValueError, match="gripper_speed_m_s is 0"):
        replace(limits, gripper_speed_m_s=0.0)


def _line_trajectory(step: np.ndarray) -> Trajectory:
    """A one-segment transit from 0 to ``step`` (nq,) and back, then a grasp closing the right
    jaws from 8 to 2 cm."""
    nq = len(step)
    q = np.stack([np.zeros(nq), step, np.zeros(nq), np.zeros(nq), np.zeros(nq)])
    jaw = np.array([[0.08, 0.08]] * 4 + [[0.02, 0.08]])
    return Trajectory(
        ("right", "left"),
        q,
        jaw,
        np.full((5, 2), -1),
        np.repeat(np.eye(4)[None], 5, axis=0),
        np.zeros(5, dtype=np.int64),
        np.array([0, 0, 0, 1, 1]),
        np.array([0, 1, 2, 0, 1]),
        np.array(["transit"] * 3 + ["grasp"] * 2),
        np.array(["right"] * 5),
    )


@pytest.mark.parametrize("size", [1.4e-5, 1e-9, 0.3, 3.0])
def test_lines_of_every_length_get_a_time_law_within_the_limits(size: float) -> None:
    """A nextage x drill plan had a 1.4e-5 rad line, for which TOPP-RA on [0, 1] found no law."""
    step = np.array([1.0, 0.85, 0.85, 0.35, 0.96, 0.94, 0, 0, 0, 0, 0, 0]) * size
    traj = _line_trajectory(step)
    limits = Limits(np.full(12, 1.0), np.full(12, 2.0), 0.05)
    timed = time_trajectory(traj, limits, 0.01)
    urdf = (np.full(12, -9.0), np.full(12, 9.0), np.full(12, 1.0))
    reasons = check_timing(timed.t, timed.q, timed.jaw_m, timed.segment, traj, urdf, 2.0, 0.05)
    assert reasons == []
    assert timed.duration_s > 0.06 / 0.05 - 1e-9  # the grasp closes 6 cm at 5 cm/s
    np.testing.assert_array_equal(timed.q[-1], traj.q[-1])


def test_samplings_of_one_law_agree_where_they_meet() -> None:
    """The fine (checked) and coarse (stored) samplings are one time law: same duration, same
    states at the line ends, and the coarse samples lie on the fine law."""
    traj = _line_trajectory(np.linspace(0.1, 0.6, 12))
    limits = Limits(np.full(12, 1.0), np.full(12, 2.0), 0.05)
    fine, coarse = time_samplings(traj, limits, (0.01, 0.1))
    assert fine.duration_s == coarse.duration_s
    assert len(coarse.t) < len(fine.t) / 5
    common, i, j = np.intersect1d(np.round(fine.t, 9), np.round(coarse.t, 9), return_indices=True)
    assert len(common) >= 4  # at least the ends of the two lines and of the grasp
    np.testing.assert_allclose(fine.q[i], coarse.q[j], atol=1e-12)
    np.testing.assert_allclose(fine.qd[i], coarse.qd[j], atol=1e-12)
    assert time_trajectory(traj, limits, 0.01).t.tolist() == fine.t.tolist()


@pytest.mark.parametrize("which", ["pick_place", "handover"])
def test_waypoint_times_are_when_the_timed_plan_is_at_each_waypoint(which: str) -> None:
    """The real-time views (GIF, viewer) place each waypoint at this time."""
    _, traj, timed, limits = _timed(which)
    t = waypoint_times(traj, limits)
    assert t[0] == 0.0 and np.all(np.diff(t) >= 0) and t[-1] == pytest.approx(timed.duration_s)
    moving = ~np.isin(traj.kind, ["grasp", "release", "preshape"])
    for i in np.flatnonzero(moving):
        k = np.flatnonzero(np.abs(timed.t - t[i]) < 1e-9)
        assert len(k), f"no sample at waypoint {i}'s time"
        np.testing.assert_allclose(timed.q[k[-1]], traj.q[i], atol=1e-12)
