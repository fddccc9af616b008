"""Scenes at query time: obstacles and table changes, with the offline data reused."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.config import ObstacleConfig
from pipeline.errors import ConfigError
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.online import grip_index, load_online
from pipeline.inputs.scene import Scene, blocking_obstacle, robot_in_scene
from pipeline.motion.replanning import (
    _scene_ok,
    grip_lookup,
    scene_blocked,
    search_in_scene,
)
from pipeline.online.search import search_task as solve
from pipeline.online.tasks import random_boxes
from pipeline.regrasp.blacklist import grip_edges
from pipeline.regrasp.task_graphs import TaskPose, partial_graph
from pipeline.robot.obstacles import Obstacle, pose
from tests.conftest import SMOKE, ensure_graph, make_config, run_cli


@pytest.fixture(scope="module")
def base(smoke_data):
    tmp, _ = smoke_data
    ensure_graph(tmp)
    cfg = make_config(tmp, ["stage=plan", *SMOKE])
    return tmp, cfg, load_online(cfg)


def scene_inputs(tmp, *overrides: str):
    return load_online(make_config(tmp, ["stage=plan", *SMOKE, *overrides]))


TASK = (TaskPose(3, 0.35, 0.05, 0.0), TaskPose(3, 0.35, -0.15, 1.0))


def test_empty_scene_is_the_robot_itself(base):
    _, cfg, inp = base
    assert cfg.scene.name == "empty" and inp.scene is not None and inp.scene.empty
    assert inp.robot.obstacles == () and inp.table == cfg.robot.table


def test_an_obstacle_out_of_reach_changes_nothing(base):
    """The scene path (obstacles in the collision pools, the lazy grip check) gives the same
    partial graphs and plan as the empty scene when nothing is hit."""
    _, cfg, inp = base
    assert inp.robot.table is not None
    box = Obstacle("far", "box", pose((-3, 0, 0), (0, 0, 0)), (0.1, 0.1, 0.1))
    far = robot_in_scene(inp.robot, Scene("far", inp.robot.table, (box,)))
    assert far is not inp.robot and far.obstacles == (box,)
    far.add_object(inp.obj.name, load_mesh_outputs(cfg, inp.obj.name).parts)
    for p in TASK:
        a = partial_graph(inp.robot, inp.obj, p, inp.params)
        b = partial_graph(far, inp.obj, p, inp.params)
        assert np.array_equal(a.arm, b.arm) and np.array_equal(a.grasp, b.grasp)
        assert np.array_equal(a.q, b.q)


def test_the_wall_takes_grasps_from_the_arm_it_blocks(base):
    tmp, _, inp = base
    wall = scene_inputs(tmp, "scene=wall")
    assert [o.name for o in wall.scene.obstacles] == ["wall"]
    a = partial_graph(inp.robot, inp.obj, TASK[0], inp.params)
    b = partial_graph(wall.robot, wall.obj, TASK[0], wall.params)
    assert b.count(0) < a.count(0)  # the right arm, behind the wall
    pairs_a = set(zip(a.arm.tolist(), a.grasp.tolist(), strict=True))
    assert set(zip(b.arm.tolist(), b.grasp.tolist(), strict=True)) <= pairs_a


def test_plans_in_clutter_visit_no_grip_that_hits_a_box(base):
    tmp, cfg, _ = base
    inp = scene_inputs(tmp, "scene=clutter")
    index = grip_index(make_config(tmp, ["stage=plan", *SMOKE, "scene=clutter"]), inp)
    gi = partial_graph(inp.robot, inp.obj, TASK[0], inp.params)
    gg = partial_graph(inp.robot, inp.obj, TASK[1], inp.params)
    tp = solve(inp.graphs, gi, gg, "auto")
    res, _ = search_in_scene(inp.robot, inp.obj, inp.graphs["auto"], index, gi, gg, tp.result)
    assert res.success
    grip_of = grip_lookup(index, inp.obj, gi, gg)
    assert not scene_blocked(inp.robot, inp.obj.name, inp.graphs["auto"], res.nodes, grip_of, set())


def test_a_blocked_grip_takes_the_blocked_grips_beside_it_and_no_other(base):
    """A box beside a table pose blocks some of an arm's grips there: a path visiting one of
    them loses all the blocked ones in one check (each by the check a visit would make), and
    keeps the others, the other arm's and the other poses'."""
    tmp, cfg, inp = base
    graph, index = inp.graphs["auto"], grip_index(cfg, inp)
    g = graph.graph
    gi = partial_graph(inp.robot, inp.obj, TASK[0], inp.params)
    gg = partial_graph(inp.robot, inp.obj, TASK[1], inp.params)
    grip_of = grip_lookup(index, inp.obj, gi, gg)
    arm, at = g.node_arm[: g.n_grip], g.node_pose[: g.n_grip]
    p = int(np.bincount(at[arm == 0]).argmax())  # the right arm's most gripped table pose
    mine = np.flatnonzero((arm == 0) & (at == p)).tolist()
    xyz = index.pose_T[p][:3, 3]
    assert inp.robot.table is not None
    for dx, dy in ((0.0, 0.06), (0.0, -0.06), (0.06, 0.0), (-0.06, 0.0), (0.05, 0.05)):
        T = pose((xyz[0] + dx, xyz[1] + dy, xyz[2]), (0, 0, 0))
        box = Obstacle("post", "box", T, (0.02, 0.02, 0.3))
        robot = robot_in_scene(inp.robot, Scene("post", inp.robot.table, (box,)))
        robot.add_object(inp.obj.name, load_mesh_outputs(cfg, inp.obj.name).parts)
        ok = _scene_ok(robot, inp.obj.name, graph, mine, grip_of)
        if 0 < ok.sum() < len(ok):
            break
    else:
        pytest.fail("no box position blocks some but not all of the pose's grips")
    blocked = [n for n, good in zip(mine, ok, strict=True) if not good]
    clear: set[int] = set()
    out = scene_blocked(robot, inp.obj.name, graph, np.array([blocked[0]]), grip_of, clear)
    assert set(out.removed) == set(grip_edges(graph, np.asarray(blocked)))
    assert clear == {n for n, good in zip(mine, ok, strict=True) if good}


def test_random_boxes_keep_clear_of_the_task_footprints():
    rng = np.random.default_rng(3)
    keep = [(np.array([0.3, 0.1]), 0.08), (np.array([0.4, -0.2]), 0.08)]
    boxes = random_boxes(rng, (0.35, 0.0), (0.4, 0.9), -0.055, 10, keep)
    assert len(boxes) == 10
    for b in boxes:
        lo, hi = b.bounds()
        assert lo[2] == pytest.approx(-0.055)
        for xy, r in keep:
            dx = max(lo[0] - xy[0], 0, xy[0] - hi[0])
            dy = max(lo[1] - xy[1], 0, xy[1] - hi[1])
            assert np.hypot(dx, dy) >= r


def test_blocked_initial_pose_is_no_plan_naming_the_obstacle(smoke_data, tmp_path):
    tmp, _ = smoke_data
    ensure_graph(tmp)
    r = run_cli(
        "stage=plan",
        *SMOKE,
        "scene=clutter",
        "task.init=[3,0.45,0.22,0]",
        "task.goal=[3,0.35,-0.15,1.0]",
        f"paths.processed={tmp}/processed",
        f"paths.reports={tmp_path}/reports",
    )
    assert r.returncode == 0, r.stderr
    assert "no plan: initial pose blocked by box_a" in r.stdout


@pytest.mark.parametrize(
    "override, message",
    [
        (
            "+scene.obstacles=[{name: pillar, shape: box, size_m: [0.1, 0.1, 2.0], frame: world}]",
            "the robot at home intersects the cell",
        ),
        (
            "+scene.obstacles=[{name: part, shape: mesh, path: data/raw/objects/nope.stl}]",
            "mesh file",
        ),
        ("+scene.obstacles=[{name: cone, shape: cone}]", "shape 'cone' is not one of"),
        ("scene.table.height_m=0.3", "differs from the robot's"),
    ],
)
def test_bad_scenes_are_one_line_and_exit_2(smoke_data, tmp_path, override, message):
    tmp, _ = smoke_data
    ensure_graph(tmp)
    task = ["task.init=[3,0.35,0.05,0]", "task.goal=[3,0.35,-0.15,1.0]"]
    _assert_one_error_line(tmp, tmp_path, ["stage=plan", override, *task], message)


def _assert_one_error_line(tmp, tmp_path, overrides: list[str], message: str) -> None:
    """The CLI with ``overrides`` exits 2 with one ``error:`` line that says ``message``."""
    r = run_cli(
        *overrides[:1],
        *SMOKE,
        *overrides[1:],
        f"paths.processed={tmp}/processed",
        f"paths.reports={tmp_path}/reports",
    )
    assert r.returncode == 2, r.stdout + r.stderr
    err = [line for line in r.stderr.splitlines() if line.startswith("error:")]
    assert len(err) == 1 and message in err[0], r.stderr


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["queries.n_obstacles=3"], "queries.n_obstacles=3 needs queries.scene=random"),
        (["queries.scene=random"], "queries.scene=random needs queries.n_obstacles=K >= 1"),
        (["queries.scene=busy"], "queries.scene=busy: use fixed or random"),
        (["compute.query_jobs=0"], "compute.query_jobs=0: give the number of processes"),
    ],
)
def test_random_scene_settings_are_one_line_and_exit_2(smoke_data, tmp_path, overrides, message):
    tmp, _ = smoke_data
    _assert_one_error_line(tmp, tmp_path, ["stage=queries", *overrides], message)


def test_obstacle_config_poses_are_in_the_table_frame(base):
    _, cfg, inp = base
    from pipeline.inputs.scene import obstacle

    t = inp.robot.table
    ob = obstacle(
        "s", ObstacleConfig(name="b", shape="box", size_m=[0.1, 0.1, 0.1], xyz=[0, 0, 0.05]), t
    )
    assert np.allclose(ob.world_T[:3, 3], [*t.center_xy_m, t.height_m + 0.05])
    with pytest.raises(ConfigError, match="a box needs size_m"):
        obstacle("s", ObstacleConfig(name="b", shape="box"), t)
    parts = [(np.asarray(trimesh_box().vertices), np.asarray(trimesh_box().faces))]
    sc = Scene("s", t, (ob,))
    T = np.eye(4)
    T[:3, 3] = ob.world_T[:3, 3]
    assert blocking_obstacle(sc, parts, T) == "b"
    T[0, 3] += 0.5
    assert blocking_obstacle(sc, parts, T) is None


def trimesh_box():
    import trimesh

    return trimesh.creation.box((0.02, 0.02, 0.02))


@pytest.mark.slow  # ~30 s: the queries stage with its motion in random clutter
def test_queries_with_random_boxes_plan_and_validate_in_each_tasks_cell(base):
    """queries.scene=random queries.n_obstacles=K: the same tasks as K = 0 (own random
    stream), K boxes clear of both footprints, every counted plan validated in the task's cell."""
    import json

    from pipeline.online.tasks import footprint_radius
    from pipeline.query_tables import boxes_json
    from pipeline.stages.queries import compute

    tmp, _, _ = base
    over = ["scale.n_queries=1", "queries.conditions=[ir-gr,il-gl]"]
    outs = {}
    for k in (0, 3):
        mode = ["queries.scene=random"] if k else []
        cfg = make_config(tmp, ["stage=queries", *SMOKE, *over, *mode, f"queries.n_obstacles={k}"])
        inp = load_online(cfg)
        mesh = load_mesh_outputs(cfg, cfg.object.name)
        arrays = (np.asarray(mesh.mesh.vertices), np.asarray(mesh.mesh.faces))
        outs[k] = compute(cfg, inp, grip_index(cfg, inp), arrays, mesh.parts)
    r = footprint_radius(np.asarray(mesh.mesh.vertices))
    for a, b in zip(outs[0], outs[3], strict=True):
        assert (a.init.pose, a.goal.pose) == (b.init.pose, b.goal.pose) and a.boxes == ()
        assert len(b.boxes) == 3 and len(json.loads(boxes_json(b.boxes))) == 3
        for box in b.boxes:
            lo, hi = box.bounds()
            for p in (b.init.pose, b.goal.pose):
                dx = max(lo[0] - p.x, 0, p.x - hi[0])
                dy = max(lo[1] - p.y, 0, p.y - hi[1])
                assert np.hypot(dx, dy) >= r
        for row in b.rows:
            if row.success and row.motion is not None:
                assert row.motion.validation is not None and row.motion.validation.ok


def test_under_the_shelf_only_side_grasps_remain(base):
    """The shelf board over the far strip: an object under it keeps its side grasps and loses
    every top-down one (the arm cannot come from above), so no plan lifts it from above."""
    tmp, _, inp = base
    shelf = scene_inputs(tmp, "scene=shelf")
    pose = TaskPose(3, 0.5, 0.0, 0.0)
    counts = {}
    for name, i in (("empty", inp), ("shelf", shelf)):
        g = partial_graph(i.robot, i.obj, pose, i.params)
        z = (g.world_T_obj @ i.obj.obj_T_grasp[g.grasp])[:, 2, 2]  # approach axis, world z
        counts[name] = (int((z < -0.9).sum()), int((np.abs(z) < 0.5).sum()))
    assert counts["empty"][0] > 0 and counts["shelf"][0] == 0, counts
    assert counts["shelf"][1] > 0, counts


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        ([], ""),
        (["scene=clutter"], "clutter"),
        (["queries.scene=random", "queries.n_obstacles=10"], "boxes10"),
        (["scene=shelf", "queries.scene=random", "queries.n_obstacles=5"], "shelf-boxes5"),
    ],
)
def test_a_scene_runs_query_tables_live_under_its_own_key(tmp_path, overrides, key):
    """The query-time tables (queries, execution, the online timings) of a run in another cell
    go under ``<object>@<scene key>``; the offline tables and the empty cell's stay put."""
    from pipeline import catalog

    cfg = make_config(tmp_path, ["robot=nextage", "object=ttube", *overrides])
    assert catalog.scene_key(cfg) == key
    at = f"ttube@{key}" if key else "ttube"
    proc = tmp_path / "processed"
    assert catalog.path(cfg, "results") == proc / "queries/nextage" / at / "results.parquet"
    assert catalog.path(cfg, "execution") == proc / "execution/nextage" / at / "execution.parquet"
    timings = tmp_path / "reports/timings/queries/nextage" / f"{at}.parquet"
    assert catalog.path(cfg, "online_timings") == timings
    assert catalog.path(cfg, "ikcd") == proc / "ikcd/nextage/ttube/ikcd.parquet"
    assert catalog.output_dir(cfg, "queries", object="drill") == proc / "queries/nextage" / (
        f"drill@{key}" if key else "drill"
    )


@pytest.mark.slow
def test_a_scene_run_keeps_the_empty_cells_tables_and_reports_its_scene(smoke_data, tmp_path):
    """queries, execution and report with scene=clutter after the empty cell's: the empty
    cell's tables keep their bytes, the scene's go beside them, and its report, under
    reports/scenes/clutter/, names the scene."""
    import hashlib
    import shutil

    tmp, _ = smoke_data
    ensure_graph(tmp)
    work = tmp_path / "w"
    shutil.copytree(tmp, work, ignore=shutil.ignore_patterns("queries", "execution"))
    over = [*SMOKE, "scale.n_queries=1", "queries.conditions=[ir-gr]"]
    for stage in ("queries", "execution"):
        assert run_cli(f"stage={stage}", *over, tmp_path=work).returncode == 0
    empty = work / "processed/queries/nextage/ttube"
    digest = {p.name: hashlib.md5(p.read_bytes()).hexdigest() for p in empty.glob("*.parquet")}
    for stage in ("queries", "execution", "report"):
        r = run_cli(f"stage={stage}", *over, "scene=clutter", tmp_path=work)
        assert r.returncode == 0, r.stderr[-2000:]
    after = {p.name: hashlib.md5(p.read_bytes()).hexdigest() for p in empty.glob("*.parquet")}
    assert after == digest and len(digest) == 4
    scene = work / "processed/queries/nextage/ttube@clutter"
    assert sorted(p.name for p in scene.glob("*.parquet")) == sorted(digest)
    assert (work / "processed/execution/nextage/ttube@clutter/execution.parquet").is_file()
    assert (work / "reports/timings/queries/nextage/ttube@clutter.parquet").is_file()
    report = (work / "reports/scenes/clutter/success.md").read_text()
    assert report.startswith("Scene: `clutter`")
    assert not (work / "reports/success.md").exists()  # the empty cell's report is not touched
