"""The plan validator accepts planned trajectories and rejects corrupted ones, with a reason;
its collision model (pipeline/motion/validator/model.py) is checked against its own oracles."""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest

from pipeline import io
from pipeline.motion.planner import plan_motion
from pipeline.motion.validator.model import collision_model
from pipeline.motion.validator.shapes import gripper_boxes
from pipeline.motion.validator.trajectory import Trajectory, trajectory_frame, trajectory_from_frame
from pipeline.motion.validator.verdict import ValidateParams, validate
from pipeline.robot.gripper import tcp_T_shapes
from tests.motion.conftest import (
    FAST,
    JAW,
    grasp_table,
    handover_plan,
    over_block_segment,
    pick_place_plan,
    scene,
)


@lru_cache(maxsize=2)
def planned(kind: str) -> tuple[Trajectory, np.ndarray, np.ndarray]:
    robot, _ = scene()
    steps, a, b = pick_place_plan() if kind == "pick" else handover_plan()
    res = plan_motion(robot, "block", steps, FAST, seed=4)
    assert res.success and res.trajectory is not None, res.cause
    return res.trajectory, a, b


def run(traj: Trajectory, init=None, goal=None, motion=None, **kw):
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
        motion=motion,
    )


def held_trajectory(arm: str, grasps: list[int], world_T_obj: list[np.ndarray]) -> Trajectory:
    """Rows where ``arm`` holds the block with grasp ``grasps[i]`` at ``world_T_obj[i]``, its
    configuration from IK (each row seeded by the previous one); the other arm at home."""
    robot, _ = scene()
    G = grasp_table()
    k = robot.arm_names.index(arm)
    q, seed = [], None
    for g, W in zip(grasps, world_T_obj, strict=True):
        qa, st = robot.ik(arm, (W @ G[g])[None], seed=seed)
        assert st[0] == "ok"
        q.append(robot.full_q({arm: qa[0]})[0])
        seed = qa[0]
    n = len(q)
    grasp = np.full((n, len(robot.arm_names)), -1)
    grasp[:, k] = grasps
    jaw = np.full((n, len(robot.arm_names)), 0.085)
    jaw[:, k] = JAW
    return Trajectory(
        robot.arm_names,
        np.array(q),
        jaw,
        grasp,
        np.array(world_T_obj),
        np.zeros(n, dtype=int),
        np.zeros(n, dtype=int),
        np.arange(n),
        np.full(n, "transfer"),
        np.full(n, arm),
    )


def upright(x: float, y: float, z: float, yaw: float) -> np.ndarray:
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = (x, y, z)
    return T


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
    assert 0.0 < v.min_clearance_m < 0.1 and v.clearance_pair is not None
    assert v.max_penetration_m <= ValidateParams().penetration_tol_m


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
    assert v.max_penetration_m > 0.005  # the pads' tips 1 cm below the table top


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


def test_held_object_through_the_torso_is_rejected():
    """The right arm carries the block (side grasp 4, gripper in front of it) 2 cm deep into
    the torso (the holding check passes on every row)."""
    traj = held_trajectory(
        "right",
        [4, 4],
        [upright(0.20, -0.05, 0.15, np.pi / 2), upright(0.06, -0.05, 0.10, np.pi / 2)],
    )
    v = run(traj)
    assert not v.ok
    at_1 = [r for r in v.reasons if r.startswith("row 1 ")]
    assert at_1 and "object_collision WAIST/box_1 / object 20.0 mm deep" in at_1[0], v.reasons
    assert v.max_penetration_m == pytest.approx(0.02, abs=1e-4)


def test_waypoint_jump_through_the_block_is_rejected():
    """Two collision-free waypoints whose straight joint line sweeps the gripper through the
    resting block: nothing semantic is wrong, only the interpolated states collide."""
    robot, _ = scene()
    seg = over_block_segment()
    n = len(robot.arm_names)
    traj = Trajectory(
        robot.arm_names,
        np.stack([seg.q_start, seg.q_goal]),
        np.full((2, n), 0.085),
        np.full((2, n), -1),
        np.stack([seg.world_T_obj] * 2),
        np.zeros(2, dtype=int),
        np.zeros(2, dtype=int),
        np.arange(2),
        np.full(2, "transit"),
        np.full(2, "right"),
    )
    v = run(traj)
    assert not v.ok
    assert all("towards row 1" in r and "object_collision" in r for r in v.reasons), v.reasons
    assert run(traj.rows(np.array([0]))).ok and run(traj.rows(np.array([1]))).ok


def test_grasp_change_in_the_air_is_rejected():
    """The hand switches from grasp 4 to grasp 5 while carrying, each row consistent."""
    W = [upright(0.20, -0.10, 0.15, np.pi / 2), upright(0.20, -0.05, 0.15, np.pi / 2)]
    traj = held_trajectory("right", [4, 4, 5], [W[0], W[1], W[1]])
    v = run(traj)
    assert not v.ok
    assert any("row 2 " in r and "grasp changes while held" in r for r in v.reasons), v.reasons


def test_interpolation_is_four_times_denser_than_the_planner():
    traj, _, _ = planned("pick")
    steps = np.abs(np.diff(traj.q, axis=0)).max(axis=1)
    for res in (0.005, 0.02):
        motion = replace(FAST, verify_resolution_rad=res)
        v = run(traj, motion=motion, resolution_rad=1.0)
        assert v.n_checked >= np.ceil(steps / (res / 4)).sum()
        assert v.n_checked < np.ceil(steps / (res / 4)).sum() + len(traj) * 3


def test_clearance_below_the_margin_warns_only():
    traj, a, b = planned("pick")
    v = run(traj, a, b, margin_m=0.5)
    assert v.ok and v.warnings and "below the margin" in v.warnings[0]
    assert v.clearance_pair is not None and v.clearance_pair[0] in v.warnings[0]
    assert not run(traj, a, b, margin_m=0.0).warnings


def test_checker_is_independent_of_the_planners_collision_code(monkeypatch):
    """No import of the planner's collision code (pipeline.robot.collision and the modules it
    is made of, its pair filter, the Robot), and validation never calls the Robot's checks."""
    import subprocess
    import sys

    code = (
        "import sys, pipeline.motion.validator.verdict; "
        "bad = [m for m in sys.modules if m.startswith('pipeline.robot.collision') or m in "
        "('pipeline.robot.pairs', 'pipeline.robot.robot')]; "
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    robot, _ = scene()
    traj, a, b = planned("pick")

    def forbidden(*args, **kw):
        raise AssertionError("the validator used the planner's collision check")

    monkeypatch.setattr(type(robot), "check", forbidden)
    monkeypatch.setattr(type(robot), "scene", property(forbidden))
    assert run(traj, a, b).ok


def test_own_kinematics_match_the_robot():
    """FK oracle: the URDF parsed here gives the planner's TCP poses at random configurations."""
    robot, mesh = scene()
    model = collision_model(robot, "block", mesh.vertices)
    rng = np.random.default_rng(3)
    q = np.tile(robot.q_home, (50, 1))
    for a in robot.arm_names:
        arm = robot.arm(a)
        q[:, arm.q_idx] = rng.uniform(arm.lower, arm.upper, (50, arm.dof))
    tcp = model.tcp_poses(model.link_poses(q))
    for a in robot.arm_names:
        assert np.allclose(tcp[a], robot.fk(a, q[:, robot.arm(a).q_idx]), atol=1e-9)


def test_own_gripper_boxes_match_the_gripper_module():
    robot, _ = scene()
    g = robot.grippers["right"]
    w = np.array([0.0, 0.03, g.stroke_max_m])
    _, mine = gripper_boxes(g, w)
    assert np.allclose(mine, tcp_T_shapes(g, w))


def test_own_collision_verdicts_match_the_planners_at_random_configurations():
    """Two independent models of the same URDF and grippers agree on self / arm / table
    collisions (the planner's disabled pairs drop none that collide here)."""
    robot, mesh = scene()
    model = collision_model(robot, "block", mesh.vertices)
    assert model.home_colliding == []
    rng = np.random.default_rng(5)
    n = 150
    q = np.tile(robot.q_home, (n, 1))
    for a in robot.arm_names:
        arm = robot.arm(a)
        q[:, arm.q_idx] = rng.uniform(arm.lower, arm.upper, (n, arm.dof))
    theirs = robot.check(q, jaw_m={a: 0.085 for a in robot.arm_names}) != "ok"
    T = model.shape_poses(q, np.full((n, 2), 0.085), np.full(n, -1), np.tile(np.eye(4), (n, 1, 1)))
    active = np.broadcast_to(model.category != "object_collision", (n, len(model.pairs)))
    mine = np.zeros(n, dtype=bool)
    for s in range(n):  # state by state: check() walks consecutive states
        got = model.check(T[s : s + 1], active[s : s + 1], active[s : s + 1], 0.0, 0.0)
        mine[s] = bool(got.colliding)
    assert 0 < theirs.sum() < n
    assert np.array_equal(mine, theirs)


def test_the_object_is_its_mesh_not_its_hull():
    """A part in the notch of a U-shaped object is clear of the object's mesh (the validator's
    model when it has the faces) but inside its convex hull (the fallback without faces)."""
    import coal
    import trimesh

    from pipeline.motion.validator.shapes import convex_hull, mesh_model

    bars = [
        trimesh.creation.box(
            (0.02, 0.1, 0.1), transform=trimesh.transformations.translation_matrix((x, 0, 0))
        )
        for x in (-0.04, 0.04)
    ]
    base = trimesh.creation.box(
        (0.1, 0.1, 0.02), transform=trimesh.transformations.translation_matrix((0, 0, -0.04))
    )
    u = trimesh.util.concatenate([*bars, base])
    probe = coal.Box(0.02, 0.02, 0.02)  # in the notch, 2 cm from each wall
    at = coal.Transform3s()
    at.setTranslation(np.array([0.0, 0.0, 0.01]))
    req = coal.DistanceRequest()
    d_mesh = coal.distance(
        mesh_model(u.vertices, u.faces), coal.Transform3s(), probe, at, req, coal.DistanceResult()
    )
    d_hull = coal.distance(
        convex_hull(u.vertices), coal.Transform3s(), probe, at, req, coal.DistanceResult()
    )
    assert d_mesh == pytest.approx(0.02, abs=1e-6) and d_hull < 0
    at.setTranslation(np.array([0.035, 0.0, 0.01]))  # now into a wall
    assert (
        coal.distance(
            mesh_model(u.vertices, u.faces),
            coal.Transform3s(),
            probe,
            at,
            req,
            coal.DistanceResult(),
        )
        < 0
    )


def test_the_validator_sees_the_scene_obstacles():
    """A planned pick-and-place is valid in the empty cell; with a post standing where the
    holding gripper passes mid-transfer it is rejected, naming the obstacle."""
    from pipeline.robot.obstacles import Obstacle, pose

    traj, a, b = planned("pick")
    robot, mesh = scene()
    G = grasp_table()
    mid = int(
        np.flatnonzero(traj.kind == "transfer")[len(np.flatnonzero(traj.kind == "transfer")) // 2]
    )
    tcp = robot.fk("right", traj.q[mid, robot.arm("right").q_idx]).reshape(4, 4)
    post = Obstacle("post", "box", pose(tcp[:3, 3] + [0, 0, 0.08], (0, 0, 0)), (0.03, 0.03, 0.03))
    in_cell = robot.in_scene(None, (post,))
    args = ("block", traj, {"right": G, "left": G}, mesh.vertices, None, a, b)
    assert validate(robot, *args).ok
    v = validate(in_cell, *args)
    assert not v.ok and any("obstacle/post" in r for r in v.reasons), v.reasons


def _reference_check(model, T, active, counted, within, tol):  # noqa: ANN001, ANN202
    """CollisionModel.check as it was first written, in numpy (bounds by einsum, the walk with
    searchsorted): the numba bounds and the Python walk that replaced it must agree."""
    import coal

    from pipeline.motion.validator.model import StateCheck
    from pipeline.motion.validator.shapes import coal_tf

    radius = np.array([s.radius for s in model.shapes])
    centre = np.array([s.centre for s in model.shapes])
    c = np.einsum("msij,sj->msi", T[:, :, :3, :3], centre) + T[:, :, :3, 3]
    i, j = model.pairs[:, 0], model.pairs[:, 1]
    d = c[:, i] - c[:, j]
    lb = np.sqrt(np.einsum("mpk,mpk->mp", d, d)) - radius[i] - radius[j]
    t = model.table
    on = np.flatnonzero(j == model.table_index)
    box_c = np.array([*t.center_xy_m, t.height_m - t.thickness_m / 2.0])
    out = np.maximum(np.abs(c[:, i[on]] - box_c) - np.array([*t.size_xy_m, t.thickness_m]) / 2, 0)
    lb[:, on] = np.sqrt(np.einsum("mpk,mpk->mp", out, out)) - radius[i[on]]
    lb[~active] = np.inf
    cum = model.motion_bounds(T, c)
    req, res = coal.DistanceRequest(), coal.DistanceResult()

    def dist(s: int, p: int) -> float:
        a, b = model.pairs[p]
        res.clear()
        return float(model._functors[p](coal_tf(T[s, a]), coal_tf(T[s, b]), req, res))

    exact = np.full(lb.shape, np.nan)
    near = lb < within
    for p in np.flatnonzero(near.any(axis=0)):
        cand = np.flatnonzero(near[:, p])
        reach = cum[cand, p]
        k = 0
        while k < len(cand):
            s = int(cand[k])
            e = exact[s, p] = dist(s, p)
            nxt = k + 1
            if e > within:
                nxt = max(nxt, int(np.searchsorted(reach, reach[k] + e - within)))
                skip = cand[k + 1 : nxt]
                lb[skip, p] = np.maximum(lb[skip, p], e - (reach[k + 1 : nxt] - reach[k]))
            k = nxt
    states, ps = np.nonzero(np.isfinite(exact))
    d = exact[states, ps]
    n_exact = len(d)
    colliding = [
        (int(states[k]), str(model.category[ps[k]]), *model.pair_names(int(ps[k])), -d[k])
        for k in np.flatnonzero(d < -tol)
    ]
    best, where = np.inf, (-1, -1)
    cnt = counted[states, ps]
    if cnt.any():
        k = int(np.flatnonzero(cnt)[np.argmin(d[cnt])])
        best, where = float(d[k]), (int(states[k]), int(ps[k]))
    rest = np.where(counted & np.isnan(exact), lb, np.inf).ravel()
    flat = np.flatnonzero(rest < best)
    for f in flat[np.argsort(rest[flat])]:
        if rest[f] >= best:
            break
        s, p = divmod(int(f), lb.shape[1])
        n_exact += 1
        if (v := dist(s, p)) < best:
            best, where = v, (s, p)
    pair = model.pair_names(where[1]) if where[1] >= 0 else None
    max_pen = float(max(0.0, -d.min())) if len(d) else 0.0
    return StateCheck(colliding, best, pair, where[0], max_pen, n_exact, int(active.sum()))


def test_the_exact_walk_and_the_bounds_are_the_numpy_versions():
    """The validator's bounds (numba) and its walk along each pair (Python floats, bisect)
    give the numpy version's answer, exact-distance count included, on a smooth motion of both
    arms near home past the block resting on the table (the walk jumps)."""
    robot, mesh = scene()
    model = collision_model(robot, "block", mesh.vertices)
    rng = np.random.default_rng(2)
    ends = np.tile(robot.q_home, (2, 1))
    for a in robot.arm_names:
        arm = robot.arm(a)
        home = robot.q_home[arm.q_idx]
        ends[:, arm.q_idx] = np.clip(
            home + rng.uniform(-0.2, 0.2, (2, arm.dof)), arm.lower, arm.upper
        )
    q = ends[0] + np.linspace(0.0, 1.0, 400)[:, None] * (ends[1] - ends[0])
    n = len(q)
    obj_T = np.tile(np.eye(4), (n, 1, 1))
    obj_T[:, :3, 3] = (0.45, 0.0, robot.table.height_m - mesh.bounds[0][2])
    T = model.shape_poses(q, np.full((n, 2), JAW), np.full(n, -1), obj_T)
    active = np.ones((n, len(model.pairs)), dtype=bool)
    resting = (model.pairs == model.table_index).any(1) & (model.pairs == model.object_index).any(1)
    active[:, resting] = False
    counted = active & (np.arange(n) % 3 > 0)[:, None]
    for within in (0.05, 0.002):  # 2 mm: no pair comes that near, so the best-first pass
        got = model.check(T, active, counted, within, 1e-4)  # reads the bounds of the
        assert got == _reference_check(model, T, active, counted, within, 1e-4)  # jumped-over
        assert 200 < got.n_exact < 0.1 * n * len(model.pairs)  # states
    assert got.min_clearance_m > within and not got.colliding


def test_the_validator_reads_collada_meshes_as_the_planner_does(tmp_path) -> None:
    """A URDF's ``.dae`` collision mesh (published descriptions ship them) loads in the
    independent validator (trimesh, through pycollada) with the extent coal's loader gives the
    planner, not a crash of the queries stage (``missing pip install pycollada``)."""
    import xml.etree.ElementTree as ET

    import coal

    from pipeline.motion.validator.urdf import _geometry

    dae = next(_example_meshes().glob("panda_description/meshes/visual/link1.dae"))
    col = ET.fromstring(f'<collision><geometry><mesh filename="{dae}"/></geometry></collision>')
    hull = _geometry(col, tmp_path, ())
    planner = coal.MeshLoader().load(str(dae), np.ones(3))
    ours = np.array([hull.point(i) for i in range(hull.num_points)])
    theirs = np.asarray(planner.vertices())
    assert len(ours) > 8
    assert np.allclose(ours.min(0), theirs.min(0), atol=1e-6)
    assert np.allclose(ours.max(0), theirs.max(0), atol=1e-6)


def _example_meshes():
    """The robots folder of example-robot-data (a test dependency), as the loader finds it."""
    from pipeline.inputs.robot import description_path

    urdf = "package://example-robot-data/robots/panda_description/urdf/panda.urdf"
    return description_path({"name": "t", "package_dirs": []}, urdf).parent.parent.parent
