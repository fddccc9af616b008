"""The plan validator accepts planned trajectories and rejects corrupted ones, with a reason."""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest

from pipeline import io
from pipeline.motion.planner import plan_motion
from pipeline.motion.validate import (
    Trajectory,
    ValidateParams,
    trajectory_frame,
    trajectory_from_frame,
    validate,
)
from tests.motion.conftest import FAST, grasp_table, handover_plan, pick_place_plan, scene


@lru_cache(maxsize=2)
def planned(kind: str) -> tuple[Trajectory, np.ndarray, np.ndarray]:
    robot, _ = scene()
    steps, a, b = pick_place_plan() if kind == "pick" else handover_plan()
    res = plan_motion(robot, "block", steps, FAST, seed=4)
    assert res.success and res.trajectory is not None, res.cause
    return res.trajectory, a, b


def run(traj: Trajectory, init=None, goal=None, **kw):
    robot, mesh = scene()
    G = grasp_table()
    return validate(
        robot,
        "block",
        traj,
        {"right": G, "left": G},
        mesh.vertices,
        None,
        init,
        goal,
        ValidateParams(**kw),
    )


def copy(traj: Trajectory) -> Trajectory:
    return traj.rows(np.arange(len(traj)))


def rows_of(traj: Trajectory, kind: str) -> np.ndarray:
    return np.flatnonzero(traj.kind == kind)


@pytest.mark.parametrize("kind", ["pick", "handover"])
def test_planned_trajectories_pass(kind):
    traj, a, b = planned(kind)
    v = run(traj, a, b)
    assert v.ok, v.reasons
    assert v.n_checked > len(traj)  # interpolated states were checked too


def test_colliding_waypoint_is_rejected():
    robot, _ = scene()
    traj, a, b = planned("pick")
    bad = copy(traj)
    i = rows_of(bad, "transit")[1]
    arm = robot.arm("right")
    down = np.eye(4)
    down[:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
    down[:3, 3] = (0.30, -0.10, robot.table.height_m - 0.01)  # the fingers in the table top
    q, st = robot.ik("right", down[None], seed=bad.q[i, arm.q_idx])
    assert st[0] == "ok"
    bad.q[i, arm.q_idx] = q[0]
    v = run(bad, a, b)
    assert not v.ok
    assert any(f"row {i} " in r and "table_collision" in r for r in v.reasons), v.reasons


def test_dropped_object_is_rejected():
    traj, a, b = planned("pick")
    bad = copy(traj)
    carry = rows_of(bad, "transfer")
    bad.grasp[carry[1:]] = -1  # let go in the air: the object stays where it was let go
    v = run(bad, a, b)
    assert not v.ok
    assert any("dropped" in r for r in v.reasons), v.reasons
    assert any("while moving" in r for r in v.reasons), v.reasons


def test_teleporting_grasp_is_rejected():
    traj, a, b = planned("pick")
    bad = copy(traj)
    i = rows_of(bad, "transfer")[-1]
    bad.world_T_obj[i, :3, 3] += (0.0, 0.04, 0.0)  # the object jumps 4 cm out of the hand
    v = run(bad, a, b)
    assert not v.ok
    assert any(f"row {i} " in r and "grasp teleport" in r for r in v.reasons), v.reasons


def test_joint_limit_violation_is_rejected():
    robot, _ = scene()
    traj, a, b = planned("pick")
    bad = copy(traj)
    i = rows_of(bad, "transit")[0]
    j = robot.arm("left").q_idx[4]
    bad.q[i, j] = robot.arm("left").upper[4] + 0.05
    v = run(bad, a, b)
    assert not v.ok
    assert any("joint limit" in r and f"row {i} " in r for r in v.reasons), v.reasons


def test_handover_needs_both_grippers_on_the_object():
    traj, a, b = planned("handover")
    bad = copy(traj)
    both = np.flatnonzero(bad.attached == "both")
    assert len(both)
    bad.world_T_obj[both[0], :3, 3] += (0.0, 0.0, 0.02)
    v = run(bad, a, b)
    assert not v.ok
    assert any("grasp teleport" in r and f"row {both[0]} " in r for r in v.reasons), v.reasons


def test_regrasp_without_release_is_rejected():
    traj, a, b = planned("handover")
    bad = copy(traj)
    both = np.flatnonzero(bad.attached == "both")
    bad.grasp[both] = bad.grasp[both[0] - 1]  # never both: the holder switches at once
    v = run(bad, a, b)
    assert not v.ok and any("at once" in r for r in v.reasons), v.reasons


def test_wrong_goal_is_rejected():
    traj, a, _ = planned("pick")
    v = run(traj, a, a)
    assert not v.ok and any("goal pose" in r for r in v.reasons)


def test_table_round_trip(tmp_path):
    robot, _ = scene()
    traj, a, b = planned("handover")
    df = trajectory_frame(traj, 7, "auto", "ir-gl")
    path = io.write_table(df, "trajectories", tmp_path / "trajectories.parquet")
    back = trajectory_from_frame(io.read_table(path, "trajectories"), robot.arm_names)
    for f in ("q", "jaw_m", "grasp", "world_T_obj", "segment", "index", "step", "kind", "arm"):
        assert np.array_equal(getattr(back, f), getattr(traj, f)), f
    assert run(back, a, b).ok
    with pytest.raises(ValueError, match="attached"):
        trajectory_from_frame(df.with_columns(attached=df["attached"].reverse()), robot.arm_names)


def test_finer_resolution_checks_more_states():
    traj, _, _ = planned("pick")
    coarse, fine = run(traj, resolution_rad=0.02), run(traj, resolution_rad=0.005)
    assert fine.n_checked > coarse.n_checked and coarse.ok and fine.ok
    assert replace(ValidateParams(), resolution_rad=0.01).resolution_rad == 0.01
