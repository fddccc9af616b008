"""The queries stage on the smoke dataset: tasks, results of every planner, plans, timings."""

from __future__ import annotations

import numpy as np
import polars as pl
import pytest

from pipeline import catalog, io
from pipeline.geometry.poses import world_T_table_obj
from pipeline.regrasp.task_graphs import TaskPose
from pipeline.vocab import RIGHT
from tests.conftest import DRILL_CLEAR, DRILL_TOUCHING, ensure_queries

CONDITIONS = ["ir-gr", "il-gl", "ir-gl", "il-gr"]


@pytest.fixture(scope="module")
def queries(smoke_data):
    tmp, _ = smoke_data
    cfg = ensure_queries(tmp)
    d = catalog.output_dir(cfg, "queries", robot="nextage", object="ttube")
    tpath = catalog.path(cfg, "online_timings", robot="nextage", object="ttube")
    return (
        cfg,
        io.read_table(d / "tasks.parquet", "tasks"),
        io.read_table(d / "results.parquet", "results"),
        io.read_table(d / "plans.parquet", "plans"),
        io.read_table(tpath, "online_timings"),
    )


ARM = {"r": "right", "l": "left"}


def test_tasks_are_feasible_random_table_poses_of_each_condition(queries):
    cfg, tasks, _, _, _ = queries
    assert tasks.height == cfg.scale.n_queries * len(CONDITIONS)
    assert tasks.group_by("condition").len().sort("condition")["len"].to_list() == [
        cfg.scale.n_queries
    ] * len(CONDITIONS)
    t = cfg.robot.table
    placements = catalog.path(cfg, "placements", object="ttube")
    table_T_obj = io.read_table(placements, "placements")["table_T_obj"].to_numpy()
    table_T_obj = table_T_obj.reshape(-1, 4, 4)
    lo = np.asarray(t.center_xy_m) - np.asarray(t.size_xy_m) / 2
    hi = np.asarray(t.center_xy_m) + np.asarray(t.size_xy_m) / 2
    for row in tasks.iter_rows(named=True):  # the condition's arms can grasp (a task *of* it)
        start, goal = row["condition"].split("-")
        assert row[f"init_grips_{ARM[start[1]]}"] > 0, row
        assert row[f"goal_grips_{ARM[goal[1]]}"] > 0, row
    for side in ("init", "goal"):
        xy = tasks.select(f"{side}_x", f"{side}_y").to_numpy()
        assert np.all((xy >= lo) & (xy <= hi))
        assert (tasks[f"{side}_tries"] >= 1).all()
        T = tasks[f"{side}_world_T_obj"].to_numpy().reshape(-1, 4, 4)
        want = world_T_table_obj(
            tasks[f"{side}_x"].to_numpy(),
            tasks[f"{side}_y"].to_numpy(),
            tasks[f"{side}_yaw"].to_numpy(),
            t.height_m,
            table_T_obj[tasks[f"{side}_placement"].to_numpy()],
        )
        np.testing.assert_allclose(T, want, atol=1e-12)
    assert tasks.select("init_x", "goal_x").n_unique() == tasks.height  # really random


def test_every_planner_has_a_result_under_the_tasks_condition(queries):
    cfg, tasks, results, _, _ = queries
    assert results.height == tasks.height * 3
    joined = results.join(tasks.select("task_id", "condition"), on="task_id")
    assert (joined["condition"] == joined["condition_right"]).all()
    single_x = results.filter(
        (pl.col("planner") == "single") & pl.col("condition").is_in(["ir-gl", "il-gr"])
    )
    assert single_x.height == 2 * cfg.scale.n_queries
    assert (~single_x["success"]).all() and (single_x["failure"] == "not_applicable").all()
    ok = results.filter(pl.col("success"))
    assert ok["failure"].null_count() == ok.height and ok["graph_success"].all()
    assert ok["n_regrasp"].null_count() == 0 and ok["path_cost"].min() >= 0
    assert (ok["path_cost"].floor() == ok["n_regrasp"] + ok["n_handover"]).all()
    bad = results.filter(~pl.col("success"))
    assert bad["failure"].null_count() == 0
    dual = results.filter((pl.col("planner") == "dual") & pl.col("success"))
    assert (dual["n_regrasp"] == 0).all()
    single = results.filter((pl.col("planner") == "single") & pl.col("success"))
    assert (single["n_handover"] == 0).all() & single["arms_used"].is_in(["right", "left"]).all()


def test_success_means_a_validated_trajectory(queries):
    """A row succeeds only when its motion was planned and validated; a graph plan whose motion
    failed is a failure with a ``motion: ...`` cause, and still a graph success."""
    cfg, _, results, _, _ = queries
    graph_ok = results.filter(pl.col("graph_success"))
    assert graph_ok.height > 0 and graph_ok["motion_success"].is_not_null().all()
    assert (graph_ok["success"] == graph_ok["motion_success"]).all()
    motion_failed = graph_ok.filter(~pl.col("success"))
    assert motion_failed["failure"].str.starts_with("motion: ").all()
    assert results.filter(~pl.col("graph_success"))["motion_success"].is_null().all()
    d = catalog.output_dir(cfg, "queries", robot="nextage", object="ttube")
    traj = io.read_table(d / "trajectories.parquet", "trajectories")
    got = traj.select("task_id", "planner", "condition").unique().sort("task_id", "planner")
    want = results.filter(pl.col("success")).select("task_id", "planner", "condition")
    assert got.equals(want.sort("task_id", "planner").select(got.columns))


def test_stratum_is_the_fewest_counts_of_the_auto_graph(queries):
    _, tasks, results, _, _ = queries
    auto = results.filter(pl.col("planner") == "auto").join(
        tasks.select("task_id", "stratum"), on="task_id"
    )
    graph = auto.filter(pl.col("graph_success"))
    # the stratum counts the auto graph's first plan; a validated plan may need more after
    # Alg. 1 removed blocked edges, never fewer
    ok = graph.filter(pl.col("success"))
    assert (ok["n_regrasp"] + ok["n_handover"] >= ok["stratum"]).all()
    assert auto.filter(~pl.col("graph_success"))["stratum"].is_null().all()
    assert graph["stratum"].null_count() == 0


def test_plans_hold_the_steps_of_every_successful_result(queries):
    _, _, results, plans, _ = queries
    ok = results.filter(pl.col("success")).select("task_id", "planner", "condition")
    keys = plans.select("task_id", "planner", "condition").unique()
    assert ok.sort(ok.columns).equals(keys.sort(keys.columns))
    first = plans.group_by("task_id", "planner", "condition").agg(
        pl.col("kind").first().alias("first"), pl.col("kind").last().alias("last")
    )
    assert (first["first"] == "pick").all() and (first["last"] == "place").all()


def test_online_timings_per_task(queries):
    cfg, tasks, _, _, timings = queries
    assert timings.height == tasks.height
    parts = timings.select("ikcd_init_s", "ikcd_goal_s", "sg_s", "search_s").to_numpy()
    assert np.all(parts >= 0)
    assert (timings["n_init_grips"] > 0).all() and (timings["n_paths"] >= 0).all()
    grips = tasks["init_grips_right"] + tasks["init_grips_left"]
    assert timings["n_init_grips"].to_list() == grips.to_list()


def test_a_stored_trajectory_passes_a_second_validation(queries):
    from pipeline.inputs.mesh import load_mesh_outputs
    from pipeline.inputs.robot import load_robot
    from pipeline.motion.validator.trajectory import trajectory_from_frame
    from pipeline.motion.validator.verdict import validate

    cfg, tasks, results, _, _ = queries
    d = catalog.output_dir(cfg, "queries", robot="nextage", object="ttube")
    traj = io.read_table(d / "trajectories.parquet", "trajectories")
    solved = results.filter(pl.col("success"))["task_id"].to_list()
    # an independent re-validation of one stored trajectory
    robot = load_robot(cfg.robot, cfg.gripper)
    mesh = load_mesh_outputs(cfg, "ttube")
    robot.add_object("ttube", mesh.parts)
    grasps = io.read_table(
        catalog.path(cfg, "grasps", gripper="robotiq85", object="ttube"), "grasps"
    )
    obj_T_grasp = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
    first = results.filter(pl.col("success")).row(0, named=True)
    one = traj.filter(
        (pl.col("task_id") == first["task_id"]) & (pl.col("planner") == first["planner"])
    )
    t = trajectory_from_frame(one, robot.arm_names)
    task = tasks.filter(pl.col("task_id") == solved[0])
    check = validate(
        robot,
        "ttube",
        t,
        {a: obj_T_grasp for a in robot.arm_names},
        np.asarray(mesh.mesh.vertices),
        None,
        task["init_world_T_obj"].to_numpy().reshape(4, 4),
        task["goal_world_T_obj"].to_numpy().reshape(4, 4),
    )
    assert check.ok, check.reasons


def test_conditions_in_two_processes_give_the_same_tables(smoke_data, tmp_path):
    """``compute.query_jobs=2``: the conditions run in two worker processes, each with its own
    inputs; every table but the timings is byte for byte the one-process run's (both runs
    in fresh processes, as the CLI and DVC run them: within this test process the validator's
    clearances differ from a fresh process's in the 12th digit, after the fixtures' stages)."""
    import json
    import shutil

    from pipeline.paths import timing_path
    from tests.conftest import SMOKE, ensure_graph, make_config, run_cli

    tmp, _ = smoke_data
    ensure_graph(tmp)
    runs = {}
    for jobs in (1, 2):
        d = tmp_path / f"jobs{jobs}"
        shutil.copytree(
            tmp / "processed", d / "processed", ignore=shutil.ignore_patterns("queries")
        )
        smoke = [o for o in SMOKE if not o.startswith("compute.n_jobs=")]  # cores for 2
        over = [*smoke, "scale.n_queries=1", f"compute.query_jobs={jobs}", "compute.n_jobs=2"]
        done = run_cli("stage=queries", *over, tmp_path=d)
        assert done.returncode == 0, done.stderr[-2000:]
        runs[jobs] = make_config(d, ["stage=queries", *over])
    for name in ("tasks", "results", "plans", "trajectories"):
        seq, par = (
            io.read_table(catalog.path(runs[j], name, robot="nextage", object="ttube"), name)
            for j in (1, 2)
        )
        assert seq.height > 0 and seq.equals(par, null_equal=True), name
    for jobs in (1, 2):
        timing = json.loads(timing_path(runs[jobs], "queries", "nextage", "ttube").read_text())
        assert timing["processes"] == jobs


@pytest.fixture(scope="module")
def drill_inputs(drill_smoke):
    """nextage with the drill at scale=smoke: the task inputs (no graph)."""
    from pipeline.inputs.online import load_task_inputs
    from tests.conftest import DRILL, make_config

    cfg = make_config(drill_smoke, ["stage=queries", *DRILL])
    return cfg, load_task_inputs(cfg)


TOUCHING = TaskPose(*DRILL_TOUCHING)  # the drill against nextage's right hand at rest
CLEAR = TaskPose(*DRILL_CLEAR)


def test_the_sampler_redraws_an_object_that_touches_the_robot_at_rest(drill_inputs, monkeypatch):
    from pipeline.feasibility.grips import rest_status
    from pipeline.online import tasks as stage
    from pipeline.regrasp.task_graphs import partial_graph

    _, inputs = drill_inputs
    graphs = {
        p: partial_graph(inputs.robot, inputs.obj, p, inputs.params) for p in (TOUCHING, CLEAR)
    }
    at_rest = rest_status(inputs.robot, "drill", np.stack([g.world_T_obj for g in graphs.values()]))
    assert at_rest.tolist() == ["object_collision", "ok"]
    # the right arm can grasp it there: a sampler that checks only grasps accepts it
    assert graphs[TOUCHING].count(RIGHT) > 0 and graphs[CLEAR].count(RIGHT) > 0
    draws = iter([TOUCHING, CLEAR])
    monkeypatch.setattr(stage, "sample_pose", lambda *_: next(draws))
    g, tries = stage.sample_feasible(np.random.default_rng(0), inputs, 0.0, 5, (RIGHT,))
    assert (g.pose, tries) == (CLEAR, 2)


def test_motion_fails_at_once_when_the_object_touches_the_robot_at_rest(drill_inputs):
    from pipeline.motion.replanning import plan_task_motion
    from pipeline.regrasp.search import PlanResult
    from pipeline.regrasp.task_graphs import partial_graph, rest_failure

    cfg, inputs = drill_inputs
    touching, clear = (
        partial_graph(inputs.robot, inputs.obj, p, inputs.params) for p in (TOUCHING, CLEAR)
    )
    robot = inputs.robot
    t, c = touching.world_T_obj, clear.world_T_obj
    assert rest_failure(robot, "drill", t, c) == "start_in_collision"
    assert rest_failure(robot, "drill", c, t) == "goal_in_collision"
    assert rest_failure(robot, "drill", c, c) is None
    # before any search or motion planning: no graph, grip index or mesh is touched
    plan = PlanResult(True)
    out = plan_task_motion(
        robot, inputs.obj, None, None, touching, clear, plan, cfg.motion, None, seed=0
    )
    assert not out.success and out.validation is None
    assert (out.outcome.failure, out.outcome.n_replans, out.outcome.plan) == (
        "start_in_collision",
        0,
        plan,
    )


def test_condition_processes_that_would_not_fit_in_memory_are_fewer(smoke_data, caplog):
    """Each condition process loads the search graphs: two that would not fit run as one, with
    a warning that says why; with room, both run."""
    from pipeline.inputs.online import ONLINE_BYTES_PER_HANDOVER_EDGE
    from pipeline.stages.queries import processes_that_fit
    from tests.conftest import ensure_graph

    tmp, _ = smoke_data
    cfg = ensure_graph(tmp)
    meta = catalog.read_metadata(cfg, "nodes")
    need = int(meta["stats"]["edges_handover"]) * ONLINE_BYTES_PER_HANDOVER_EDGE
    assert need > 0
    assert processes_that_fit(cfg, 2, available=10 * need) == 2
    with caplog.at_level("WARNING"):
        assert processes_that_fit(cfg, 2, available=need + need // 2) == 1
    assert "2 processes (compute.query_jobs) would hold" in caplog.text
    assert "the conditions run in 1" in caplog.text
