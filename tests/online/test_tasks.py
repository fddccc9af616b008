"""Tasks: seeded poses on the table, the condition's arms, random boxes clear of both poses."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.online.tasks import (
    Task,
    footprint_radius,
    random_boxes,
    sample_pose,
    sample_task,
    table_bounds,
    task_boxes,
)
from pipeline.regrasp.search import CONDITIONS
from pipeline.regrasp.task_graphs import TaskPose, partial_graph
from pipeline.robot.collision_scene import TableSpec
from tests.conftest import SMOKE, make_config

TABLE = TableSpec(-0.055, (0.35, 0.0), (0.4, 0.9))


def test_table_bounds_are_the_top_inset_by_the_margin():
    lo, hi = table_bounds(TABLE, 0.05)
    np.testing.assert_allclose(lo, [0.2, -0.4])
    np.testing.assert_allclose(hi, [0.5, 0.4])


def test_a_pose_is_a_placement_and_a_point_on_the_table_and_a_yaw():
    lo, hi = table_bounds(TABLE, 0.05)
    gen = np.random.default_rng(1)
    poses = [sample_pose(gen, 7, lo, hi) for _ in range(500)]
    xy = np.array([(p.x, p.y) for p in poses])
    assert np.all((xy >= lo) & (xy <= hi))
    assert {p.placement_id for p in poses} == set(range(7))
    yaw = np.array([p.yaw for p in poses])
    assert yaw.min() >= 0 and yaw.max() < 2 * np.pi and yaw.max() - yaw.min() > 6.0
    again = np.random.default_rng(1)
    assert [sample_pose(again, 7, lo, hi) for _ in range(500)] == poses


def test_footprint_radius_holds_the_footprint_in_any_yaw():
    square = np.array([[1, 1, 0], [-1, 1, 0], [-1, -1, 2], [1, -1, 2]], dtype=float) * 0.1
    assert footprint_radius(square) == pytest.approx(0.1 * np.sqrt(2) + 0.03)
    assert footprint_radius(None) == 0.1


def _clear(box, xy: np.ndarray, r: float) -> bool:
    lo, hi = box.bounds()
    dx = max(lo[0] - xy[0], 0, xy[0] - hi[0])
    dy = max(lo[1] - xy[1], 0, xy[1] - hi[1])
    return bool(np.hypot(dx, dy) >= r)


def test_task_boxes_stand_on_the_table_clear_of_both_poses_and_of_each_other():
    task = Task(TaskPose(0, 0.3, 0.1, 0.0), TaskPose(0, 0.4, -0.2, 1.0), "ir-gl")
    boxes = task_boxes(np.random.default_rng(3), TABLE, 8, task, 0.08)
    assert len(boxes) == 8 and len({b.name for b in boxes}) == 8
    lo_t, hi_t = table_bounds(TABLE)
    for b in boxes:
        lo, hi = b.bounds()
        assert lo[2] == pytest.approx(TABLE.height_m)
        assert np.all(lo[:2] >= lo_t - 1e-12) and np.all(hi[:2] <= hi_t + 1e-12)
        for p in (task.init, task.goal):
            assert _clear(b, np.array([p.x, p.y]), 0.08)
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            (alo, ahi), (blo, bhi) = a.bounds(), b.bounds()
            assert np.any(ahi < blo) or np.any(bhi < alo)
    # the same stream, the same boxes
    again = task_boxes(np.random.default_rng(3), TABLE, 8, task, 0.08)
    assert all(np.array_equal(a.world_T, b.world_T) for a, b in zip(boxes, again, strict=True))


def test_a_full_table_gets_fewer_boxes():
    keep = [(np.array([0.35, 0.0]), 1.0)]  # a disc over the whole table
    assert random_boxes(np.random.default_rng(0), (0.35, 0.0), (0.4, 0.9), 0.0, 3, keep) == []


@pytest.fixture(scope="module")
def cell(smoke_data):
    from pipeline.inputs.online import load_task_inputs

    tmp, _ = smoke_data
    return load_task_inputs(make_config(tmp, ["stage=queries", *SMOKE]))


@pytest.mark.parametrize("condition", list(CONDITIONS))
def test_a_task_of_a_condition_is_graspable_by_its_arms_and_seeded(cell, condition):
    tasks = [sample_task(np.random.default_rng(s), cell, condition, 0.02, 50) for s in (5, 5, 6)]
    assert tasks[0] == tasks[1] and tasks[0] != tasks[2]
    start, goal = CONDITIONS[condition]
    lo, hi = table_bounds(cell.robot.table, 0.02)
    for t in tasks:
        assert t.condition == condition and t.boxes == ()
        assert 1 <= t.init_tries <= 50 and 1 <= t.goal_tries <= 50
        for pose, arms in ((t.init, start), (t.goal, goal)):
            assert lo[0] <= pose.x <= hi[0] and lo[1] <= pose.y <= hi[1]
            g = partial_graph(cell.robot, cell.obj, pose, cell.params)
            assert any(g.count(a) for a in arms)
