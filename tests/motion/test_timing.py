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
    joint_names,
    joint_trajectory,
    robot_limits,
    time_trajectory,
    trajectory_csv,
)
from pipeline.motion.validator.dynamics import check_timing, timing_reasons, urdf_limits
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
