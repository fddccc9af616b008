"""Online planning of one task: the plan CLI, designed tasks and failures with reasons."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pipeline import catalog, io
from pipeline.geometry.poses import table_cells
from pipeline.inputs.online import load_online
from pipeline.online.search import search_task as solve
from pipeline.regrasp.search import (
    DISCONNECTED,
    NO_START_GRASP,
    NOT_APPLICABLE,
    build_search_graphs,
)
from pipeline.regrasp.super_graph import LEFT, RIGHT, Grips
from pipeline.regrasp.task_graphs import PartialGraph, TaskPose, partial_graph
from pipeline.tools.plan import task_key
from tests.conftest import SMOKE, ensure_graph, make_config, run_cli


@pytest.fixture(scope="module")
def online(smoke_data):
    tmp, _ = smoke_data
    ensure_graph(tmp)
    cfg = make_config(tmp, ["stage=plan", *SMOKE])
    return tmp, cfg, load_online(cfg)


def grid_tasks(cfg) -> list[TaskPose]:
    """The smoke grid's table poses as task poses (placement, cell centre, yaw)."""
    poses = io.read_table(catalog.path(cfg, "poses", robot="nextage", object="ttube"), "poses")
    t = cfg.robot.table
    cells = table_cells(
        np.asarray(t.center_xy_m),
        np.asarray(t.size_xy_m),
        tuple(cfg.scale.grid),
        cfg.poses.table_margin_m,
    )
    out = []
    for r in poses.iter_rows(named=True):
        x, y = cells[r["cell_ix"], r["cell_iy"]]
        yaw = r["yaw_idx"] * 2 * math.pi / cfg.scale.n_yaw
        out.append(TaskPose(r["placement_id"], float(x), float(y), float(yaw)))
    return out


@pytest.fixture(scope="module")
def partials(online) -> list[PartialGraph]:
    """G for every smoke grid pose that has a table-clear grasp (about 20 poses)."""
    _, cfg, inp = online
    ok = inp.obj.accessible.any(axis=1)
    tasks = [t for t in grid_tasks(cfg) if ok[t.placement_id]]
    return [partial_graph(inp.robot, inp.obj, t, inp.params) for t in tasks]


def task_arg(p: TaskPose) -> str:
    return f"[{p.placement_id},{p.x!r},{p.y!r},{p.yaw!r}]"


def test_plan_cli_prints_steps_and_writes_the_plan(online, partials):
    tmp, cfg, _ = online
    both = [p for p in partials if p.count(RIGHT) and p.count(LEFT)]
    init, goal = both[0].pose, both[-1].pose
    r = run_cli(
        "stage=plan",
        *SMOKE,
        f"task.init={task_arg(init)}",
        f"task.goal={task_arg(goal)}",
        tmp_path=tmp,
    )
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    steps = [ln for ln in lines if ln[:3].strip().rstrip(".").isdigit()]
    assert steps[0].split(". ", 1)[1].startswith("pick ") and " at initial pose" in steps[0]
    assert steps[-1].split(". ", 1)[1].startswith("place ") and "goal pose" in steps[-1]
    assert any(ln.startswith("online ") and "IK,CD(G_i)" in ln for ln in lines)
    mine = make_config(
        tmp, ["stage=plan", *SMOKE, f"task.init={task_arg(init)}", f"task.goal={task_arg(goal)}"]
    )
    key = task_key(mine.task)
    plan = io.read_table(catalog.path(cfg, "plan", task=key), "plan")
    assert plan.height == len(steps)
    assert plan["kind"][0] == "pick" and plan["kind"][-1] == "place"
    assert plan["arm"][0] in ("right", "left")
    # the object pose of the first and last step are the task's poses
    inp = load_online(cfg)
    T = plan["world_T_obj"].to_numpy().reshape(-1, 4, 4)
    np.testing.assert_allclose(T[0], inp.obj.world_T_obj(init), atol=1e-12)
    np.testing.assert_allclose(T[-1], inp.obj.world_T_obj(goal), atol=1e-12)
    # its motion's verdict; a validated one is drawn beside the table
    verdict = [ln for ln in lines if ln.startswith("motion: ")]
    assert len(verdict) == 1
    png = catalog.path(cfg, "plan.png", task=key)
    validated = verdict[0].startswith("motion: validated")
    assert png.exists() == validated
    # a validated plan is timed, checked and exported as a JointTrajectory
    exported = png.with_name("trajectory.json")
    assert exported.exists() == validated == png.with_name("trajectory.csv").exists()
    if validated:
        doc = json.loads(exported.read_text())
        t = [
            p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9
            for p in doc["points"]
        ]
        assert len(doc["joint_names"]) == len(doc["points"][0]["positions"]) == inp.robot.nq
        assert t[0] == 0.0 and np.all(np.diff(t) > 0)
        assert any(ln.startswith("timed: ") and "s to execute" in ln for ln in lines)


def test_unreachable_task_says_why_and_writes_nothing(online, partials):
    tmp, cfg, _ = online
    p = partials[0].pose
    over = [f"task.init={task_arg(p)}", f"task.goal={task_arg(p)}", "task.planner=single"]
    over.append("task.condition=ir-gl")
    out = catalog.path(cfg, "plan", task=task_key(make_config(tmp, ["stage=plan", *over]).task))
    stale = out.with_name("trajectory.json")  # an earlier run's timing of this task
    stale.parent.mkdir(parents=True, exist_ok=True)
    stale.write_text("{}")
    r = run_cli(
        "stage=plan",
        *SMOKE,
        f"task.init={task_arg(p)}",
        f"task.goal={task_arg(p)}",
        "task.planner=single",
        "task.condition=ir-gl",
        tmp_path=tmp,
    )
    assert r.returncode == 0, r.stderr
    assert "no plan: not_applicable" in r.stdout
    assert not out.exists() and not stale.exists()


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("task.init=[99,0.35,0.0,0.0]", "error: task.init: placement id 99 is not one of 0.."),
        ("task.init=[2,5.0,0.0,0.0]", "error: task.init: (5.0, 0.0) m is off the table"),
        ("task.planner=both", "error: unknown planner 'both'; planners are: single, dual, auto"),
    ],
)
def test_bad_task_is_one_line_and_exit_2(online, override, message):
    tmp, _, _ = online
    good = "[2,0.35,0.0,0.0]"
    args = [f"task.init={good}", f"task.goal={good}", override]
    r = run_cli("stage=plan", *SMOKE, *args, tmp_path=tmp)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), r.stderr


def test_only_a_handover_solves_right_to_left(online, partials):
    """Initial pose reachable only by the right arm, goal only by the left."""
    _, _, inp = online
    found = None
    for a in partials:
        for b in partials:
            if a is b or not a.count(RIGHT) or not b.count(LEFT):
                continue
            gi, gg = a.only_arm(RIGHT), b.only_arm(LEFT)
            tp = solve(inp.graphs, gi, gg, "auto", None)
            if tp.success:
                found = (gi, gg, tp)
                break
        if found:
            break
    assert found, "no right-only -> left-only task connects in the smoke graph"
    gi, gg, tp = found
    assert tp.result.n_handover >= 1 and tp.result.arms_used == (RIGHT, LEFT)
    kinds = [s.kind for s in tp.steps]
    assert kinds[0] == "pick" and kinds[-1] == "place" and "hand-over" in kinds
    assert tp.steps[0].arm == RIGHT and tp.steps[-1].arm == LEFT
    single = solve(inp.graphs, gi, gg, "single", None)
    assert not single.success and single.reason
    assert solve(inp.graphs, gi, gg, "single", "ir-gl").result.failure == NOT_APPLICABLE
    assert solve(inp.graphs, gi, gg, "dual", "ir-gl").success


def test_only_a_table_regrasp_solves_without_handovers(online, partials):
    """A robot without hand-over poses (the smoke robot's table grips only) must put the object
    down and regrasp it when no grasp is feasible at both the initial and the goal pose."""
    _, _, inp = online
    auto = inp.graphs["auto"].graph
    grips = auto.node_kind == 0
    table = Grips(auto.node_arm[grips], auto.node_pose[grips], auto.node_grasp[grips], None)
    graphs = build_search_graphs(table, n_grasps=auto.n_grasps)
    found = None
    for a in partials:
        for b in partials:
            gi, gg = a.only_arm(RIGHT), b.only_arm(RIGHT)
            if not len(gi) or not len(gg) or np.intersect1d(gi.grasp, gg.grasp).size:
                continue
            tp = solve(graphs, gi, gg, "auto", "ir-gr")
            if tp.success:
                found = (gi, gg, tp)
                break
        if found:
            break
    assert found, "no task with disjoint right-arm grasps connects by table regrasps"
    gi, gg, tp = found
    assert tp.result.n_regrasp >= 1 and tp.result.n_handover == 0
    assert "regrasp-on-table" in [s.kind for s in tp.steps]
    assert solve(graphs, gi, gg, "single", "ir-gr").result.n_regrasp == tp.result.n_regrasp
    dual = solve(graphs, gi, gg, "dual", "ir-gr")
    assert dual.result.failure == DISCONNECTED and dual.reason.startswith("disconnected: ")


def test_impossible_tasks_report_the_reason(online, partials):
    _, _, inp = online
    good = partials[0]
    blocked = np.flatnonzero(~inp.obj.accessible.any(axis=1))
    if len(blocked):  # a placement in which no grasp clears the table
        gi = partial_graph(
            inp.robot, inp.obj, TaskPose(int(blocked[0]), 0.35, 0.0, 0.0), inp.params
        )
    else:
        gi = good.only_arm(RIGHT).only_arm(LEFT)
    tp = solve(inp.graphs, gi, good, "auto", None)
    assert not tp.success and tp.result.failure == NO_START_GRASP
    assert tp.reason.startswith("no_start_grasp: no feasible grasp of either arm at the initial")
    # a grasp id that no offline grip uses: feasible at both poses' ends but not connected
    auto = inp.graphs["auto"].graph
    unused = np.flatnonzero(auto.hold_of[RIGHT] < 0)
    if not len(unused):
        pytest.skip("every grasp has a right-arm grip in the smoke graph")
    lonely = PartialGraph(
        good.pose, good.world_T_obj, np.array([RIGHT]), unused[:1], np.zeros((1, 6))
    )
    other = good.only_arm(LEFT)
    tp = solve(inp.graphs, lonely, other, "auto", None)
    assert tp.result.failure == DISCONNECTED and tp.reason.startswith("disconnected: ")
    assert isinstance(tp.result.path_cost, float) and math.isinf(tp.result.path_cost)
    assert list(tp.timings) == ["ikcd_init_s", "ikcd_goal_s", "sg_s", "search_s", "online_s"]


def test_the_two_poses_in_one_batch_give_the_same_partial_graphs(online, partials):
    """``partial_graphs`` (G_i and G_g in one batched call per arm, the threaded online path)
    gives each pose the graph ``partial_graph`` gives it alone, and shares its time by rows."""
    from pipeline.regrasp.task_graphs import partial_graphs

    _, _, inp = online
    assert inp.robot.n_threads >= 1
    poses = [p.pose for p in partials[:6]]
    batched = partial_graphs(inp.robot, inp.obj, poses, inp.params)
    for alone, got in zip(partials[:6], batched, strict=True):
        assert got.pose == alone.pose
        assert got.statuses == alone.statuses
        for key in ("arm", "grasp", "q", "q_pregrasp", "q_lift", "world_T_obj"):
            np.testing.assert_array_equal(getattr(got, key), getattr(alone, key))
    rows = np.array([inp.obj.accessible[p.placement_id].sum() for p in poses], dtype=float)
    shares = np.array([g.elapsed_s for g in batched])
    assert shares.sum() > 0
    np.testing.assert_allclose(shares / shares.sum(), rows / rows.sum())
    assert partial_graphs(inp.robot, inp.obj, [], inp.params) == []


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        ({"backend": "loky", "n_jobs": -1, "query_jobs": 1}, "cores"),
        ({"backend": "loky", "n_jobs": -1}, "half the cores"),  # query_jobs: 2 by default
        ({"backend": "sequential", "n_jobs": -1}, 1),
        ({"backend": "loky", "n_jobs": 3, "query_jobs": 1}, 3),
        ({"backend": "loky", "n_jobs": 4, "query_jobs": 2}, 2),
        ({"backend": "loky", "n_jobs": 2, "query_jobs": 4}, 1),
    ],
)
def test_online_threads_share_the_cores_among_the_query_processes(online, overrides, expected):
    from dataclasses import replace

    from joblib import cpu_count

    from pipeline.inputs.robot import online_threads

    _, cfg, _ = online
    got = online_threads(replace(cfg.compute, **overrides))
    want = {"cores": cpu_count(), "half the cores": max(1, cpu_count() // 2)}
    assert got == want.get(expected, expected)


def test_search_graphs_that_will_not_fit_are_one_line_before_reading(online, monkeypatch):
    """The graph's hand-over edge count (its metadata) times the load's bytes per edge above
    what is available: one line naming the pair and the fix, before the tables are read."""
    import pipeline.memory as common
    from pipeline.errors import ResourceError

    _, cfg, _ = online
    n_hand = catalog.read_metadata(cfg, "nodes")["stats"]["edges_handover"]
    assert n_hand > 0
    monkeypatch.setattr(common, "available_bytes", lambda: 1000)
    monkeypatch.setattr(catalog, "read", lambda *a, **k: pytest.fail("read before the check"))
    with pytest.raises(ResourceError) as err:
        load_online(cfg)
    msg = str(err.value)
    assert msg.startswith("loading the search graphs of nextage/ttube: needs about ")
    assert f"{n_hand / 1e6:.1f} M hand-over edges" in msg and "memory_check=false" in msg


def test_a_task_whose_object_touches_the_robot_at_rest_has_no_plan(drill_smoke):
    """Every plan starts and ends at rest, so the plan stage says so instead of printing a plan
    that no motion can start (the right arm can grasp the drill at that pose)."""
    from tests.conftest import DRILL, DRILL_CLEAR, DRILL_TOUCHING, run_stage

    for stage in ("ikcd", "handover", "graph"):
        run_stage(drill_smoke, stage, DRILL)
    touching, clear = (f"[{','.join(map(str, p))}]" for p in (DRILL_TOUCHING, DRILL_CLEAR))
    out = catalog.path(make_config(drill_smoke, DRILL), "plan", robot="nextage", object="drill")
    for init, goal, name in ((touching, clear, "initial"), (clear, touching, "goal")):
        r = run_cli(
            "stage=plan", *DRILL, f"task.init={init}", f"task.goal={goal}", tmp_path=drill_smoke
        )
        assert r.returncode == 0, r.stderr
        assert f"no plan: the object at the {name} pose touches the robot at rest" in r.stdout
        assert not out.exists()
    r = run_cli(
        "stage=plan", *DRILL, f"task.init={clear}", f"task.goal={clear}", tmp_path=drill_smoke
    )
    assert r.returncode == 0 and "touches the robot" not in r.stdout, r.stdout
