"""solve(task) is what the queries stage ran: the same rows for a task of its tables."""

from __future__ import annotations

import math

import numpy as np
import polars as pl
import pytest

from pipeline import catalog
from pipeline.online.cell import in_cell
from pipeline.online.solve import solve
from pipeline.online.tasks import Task
from pipeline.regrasp.task_graphs import TaskPose
from pipeline.robot.obstacles import Obstacle, pose
from tests.conftest import ensure_queries


@pytest.fixture(scope="module")
def stage(smoke_data):
    from pipeline.stages.queries import _load

    tmp, _ = smoke_data
    cfg = ensure_queries(tmp)
    return cfg, _load(cfg), catalog.read(cfg, "tasks"), catalog.read(cfg, "results")


def task_of(row: dict) -> Task:
    keys = ("placement", "x", "y", "yaw")
    init, goal = (TaskPose(*(row[f"{s}_{k}"] for k in keys)) for s in ("init", "goal"))
    tries = {"init_tries": row["init_tries"], "goal_tries": row["goal_tries"]}
    return Task(init, goal, row["condition"], **tries)


def test_solve_gives_the_stages_rows(stage):
    from pipeline.online.solve import MotionInputs

    cfg, (inputs, index, mesh), tasks, results = stage
    motion = MotionInputs(index, cfg.motion, *mesh)
    # the first task with a validated plan, and the first with a failed row
    ok = results.filter(pl.col("success"))["task_id"].min()
    bad = results.filter(~pl.col("success") & (pl.col("failure") != "not_applicable"))
    ids = sorted({int(ok), *bad["task_id"].head(1).to_list()})
    for i in ids:
        row = tasks.row(i, named=True)
        seed = cfg.seed * 100_003 + i * 7
        got = solve(task_of(row), inputs, inputs.graphs, cfg.queries.planners, motion, seed)
        assert got.stratum == row["stratum"]
        assert (got.init.count(0), got.goal.count(1)) == (
            row["init_grips_right"],
            row["goal_grips_left"],
        )
        want = results.filter(pl.col("task_id") == i).sort("planner")
        mine = sorted(got.rows, key=lambda r: r.plan.planner)
        for w, r in zip(want.iter_rows(named=True), mine, strict=True):
            assert r.plan.planner == w["planner"]
            assert (r.success, r.plan.success, r.failure()) == (
                w["success"],
                w["graph_success"],
                w["failure"],
            )
            if r.success:
                f = r.final()
                assert (f.n_regrasp, f.n_handover) == (w["n_regrasp"], w["n_handover"])
                assert f.path_cost == pytest.approx(w["path_cost"])
                assert r.motion.outcome.n_replans == w["n_replans"]


def test_the_stratum_is_the_auto_plans_fewest_counts(stage):
    cfg, (inputs, _, _), tasks, _ = stage
    row = tasks.row(0, named=True)
    got = solve(task_of(row), inputs, inputs.graphs, ["auto"])
    r = got.rows[0]
    assert r.motion is None and r.success == r.plan.success
    if r.plan.success:
        assert got.stratum == r.plan.result.n_regrasp + r.plan.result.n_handover
        assert math.floor(r.plan.result.path_cost) == got.stratum
    else:
        assert got.stratum is None
    assert got.n_paths >= (1 if got.timed_plan.success else 0)
    split = ["ikcd_init_s", "ikcd_goal_s", "sg_s", "search_s", "online_s"]
    assert list(got.timed_plan.timings) == split


def test_a_tasks_boxes_are_its_cell_only(stage):
    _, (inputs, _, _), tasks, _ = stage
    box = Obstacle("box0", "box", pose((0.35, 0.0, 0.0), (0.0, 0.0, 0.0)), (0.05, 0.05, 0.1))
    here = in_cell(inputs, (box,))
    assert here.robot.obstacles == inputs.robot.obstacles + (box,)
    assert here.robot is not inputs.robot and box not in inputs.robot.obstacles
    assert here.graphs is inputs.graphs  # the offline data is shared, environment-free
    # a box over the initial pose removes its grasps there
    row = tasks.row(0, named=True)
    t = task_of(row)
    over = Obstacle("over", "box", pose((t.init.x, t.init.y, 0.0), (0, 0, 0)), (0.2, 0.2, 0.3))
    got = solve(Task(t.init, t.goal, t.condition, (over,)), inputs, inputs.graphs, ["auto"])
    assert len(got.init) < row["init_grips_right"] + row["init_grips_left"] or len(got.init) == 0
    goal_T = tasks["goal_world_T_obj"].to_numpy()[0].reshape(4, 4)
    np.testing.assert_array_equal(got.goal.world_T_obj, goal_T)
