"""The motion planner's sphere proxy: it never calls a colliding state free, its clearance
certifies only free states, and the planner's answers are the same with it and without.

Scenes: the Nextage block scene of the motion tests (conftest), plus obstacles of every kind
(box, cylinder, mesh) in the arms' way; states drawn at random in the joint limits and along
segment lines, so that many are in collision and many are near-contact.
"""

from __future__ import annotations

from dataclasses import replace

import coal
import numpy as np
import pytest
import trimesh

from pipeline.inputs.robot import load_robot
from pipeline.motion.planner import SegmentChecker, bisection_order, plan_motion
from pipeline.motion.proxy import MM, SegmentProxy, certified, pair_steps
from pipeline.motion.segments import Segment, expand
from pipeline.motion.spheres import shape_spheres
from pipeline.robot.gripper import convex_shape
from pipeline.robot.obstacles import Obstacle
from tests.conftest import default_config, make_config
from tests.motion.conftest import handover_plan, over_block_segment, pick_place_plan, scene


def _segments(robot) -> list:  # noqa: ANN001
    """Transit, approach, a held-object lift and a two-arm hand-over segment."""
    out = [over_block_segment()]
    for steps, _, _ in (pick_place_plan(), handover_plan()):
        out += [s for s in expand(robot, steps, None, None, True, True) if s.arms]
    return out


def _cluttered(robot):  # noqa: ANN001, ANN202
    """The robot with a box, a cylinder and a mesh (an icosphere) over the table."""
    top = robot.table.height_m
    T = [np.eye(4) for _ in range(3)]
    for k, (x, y, z) in enumerate(((0.22, -0.33, 0.08), (0.22, 0.33, 0.10), (0.50, 0.25, 0.06))):
        T[k][:3, 3] = (x, y, top + z)
    ico = trimesh.creation.icosphere(subdivisions=1, radius=0.06)
    obstacles = (
        Obstacle("box", "box", T[0], size_m=(0.08, 0.10, 0.16)),
        Obstacle("can", "cylinder", T[1], radius_m=0.04, length_m=0.2),
        Obstacle("ball", "mesh", T[2], vertices=ico.vertices, faces=ico.faces),
    )
    out = robot.in_scene(None, obstacles)
    out.add_object("block", [(scene()[1].vertices, scene()[1].faces)])
    return out


def _states(chk: SegmentChecker, rng: np.random.Generator) -> np.ndarray:
    a, b = chk.seg.q_start[chk.idx], chk.seg.q_goal[chk.idx]
    line = a + np.linspace(0.0, 1.0, 60)[:, None] * (b - a)
    wide = rng.uniform(chk.lower, chk.upper, (200, len(a)))
    near = np.clip(a + rng.normal(0.0, 0.3, (140, len(a))), chk.lower, chk.upper)
    return np.vstack([line, wide, near])


@pytest.mark.parametrize("cluttered", [False, True])
def test_proxy_never_frees_a_colliding_state(cluttered: bool) -> None:
    robot, _ = scene()
    if cluttered:
        robot = _cluttered(robot)
    rng = np.random.default_rng(7)
    n_ok = n_freed = n_seg = 0
    for seg in _segments(scene()[0]):
        chk = SegmentChecker(robot, "block", seg, 0.005, use_proxy=False)
        if not chk.valid(seg.q_start[chk.idx][None])[0]:
            continue  # the proxy's premise: the fixed shapes are apart at the start (checked)
        n_seg += 1
        proxy = SegmentProxy(robot, seg.arms, seg.q_start, chk.kw)
        x = _states(chk, rng)
        exact = chk.valid(x)
        free = proxy.free(x)
        assert not np.any(free & ~exact), f"{seg.kind} {seg.arms}: proxy frees colliding states"
        n_ok, n_freed = n_ok + int(exact.sum()), n_freed + int(free.sum())
    assert n_seg >= 10 and n_ok > 500
    assert n_freed > 0.4 * n_ok  # it is worth asking: it clears most free states


def test_clearance_is_below_coal_distance() -> None:
    robot = _cluttered(scene()[0])
    rng = np.random.default_rng(3)
    seg = over_block_segment()
    chk = SegmentChecker(robot, "block", seg, 0.005, use_proxy=False)
    proxy = SegmentProxy(robot, seg.arms, seg.q_start, chk.kw)
    x = _states(chk, rng)[::10]
    lb = proxy.clearance(x, 1.0)  # spheres for every pair nearer than 1 m
    n_apart = 0
    for i in range(len(x)):
        exact = proxy.exact_distance(x[i], np.arange(proxy.n_pairs))
        apart = lb[i] > 0.0  # a positive bound holds; overlapping spheres say nothing
        assert np.all(lb[i][apart] <= exact[apart] + 1e-9)
        n_apart += int(apart.sum())
    assert n_apart > 1000


def test_certified_states_are_free_and_collisions_are_not_certified() -> None:
    robot = _cluttered(scene()[0])
    rng = np.random.default_rng(11)
    n_cert = n_bad = 0
    for seg in _segments(scene()[0])[:8]:
        chk = SegmentChecker(robot, "block", seg, 0.005, 0.001, use_proxy=False)
        if not chk.valid(seg.q_start[chk.idx][None])[0]:
            continue
        proxy = SegmentProxy(robot, seg.arms, seg.q_start, chk.kw)
        for _ in range(4):
            a, b = rng.uniform(chk.lower, chk.upper, (2, len(chk.idx)))
            s = chk.states(a, b)
            cert = certified(proxy, s, np.abs(b - a) * chk.lever / len(s))
            ok = chk.valid(s)
            assert not np.any(cert & ~ok), f"{seg.kind}: a colliding state was certified"
            n_cert, n_bad = n_cert + int(cert.sum()), n_bad + int((~ok).sum())
    assert n_cert > 1000 and n_bad > 100  # both kinds of states were there


def test_a_pair_on_one_chain_moves_by_the_joints_between_its_shapes() -> None:
    """Turning an arm's first joint alone moves every shape beyond it rigidly: the distance of
    two such shapes cannot change (step 0), their distance to the table and to the other arm
    can (by the joint's lever); no pair's step exceeds the global bound (the sum)."""
    robot = _cluttered(scene()[0])
    seg = next(s for s in _segments(scene()[0]) if len(s.arms) == 2)  # a hand-over's
    chk = SegmentChecker(robot, "block", seg, 0.005, 0.001, use_proxy=False)
    proxy = SegmentProxy(robot, seg.arms, seg.q_start, chk.kw)
    w = np.zeros(len(chk.idx))
    w[0] = 1e-3  # the first arm's first joint, 1 mm of lever a state
    s = pair_steps(proxy, w)
    ja, jb = proxy.m_joint[proxy.p_a], proxy.m_joint[proxy.p_b]
    n_first = len(robot.arm(seg.arms[0]).q_idx)
    on_first = ja < n_first
    one_chain = (proxy.p_kind == MM) & on_first & (jb < n_first) & (ja > 0) & (jb > 0)
    assert one_chain.any() and np.all(s[one_chain] == 0.0)
    env = (proxy.p_kind != MM) & on_first
    assert env.any() and np.all(s[env] == pytest.approx(1e-3))
    rng = np.random.default_rng(2)
    w = rng.uniform(0.0, 1e-3, len(chk.idx))
    assert np.all(pair_steps(proxy, w) <= w.sum() + 1e-15)


def test_hard_pairs_go_to_coal_alone_and_answers_stay_coals(tmp_path) -> None:  # noqa: ANN001
    """HRP-5P's shoulder links and its forearms and palms are held within a few millimetres
    of each other by their joints: their spheres touch at home, so the proxy leaves these
    hard pairs to coal, pair by pair, and clears the rest itself. Every state's status and
    every line's first colliding state are still those of the whole check without a proxy,
    and far fewer states reach the whole check."""
    cfg = make_config(tmp_path, ["robot=hrp5p"])
    robot = load_robot(cfg.robot, cfg.gripper)
    box = trimesh.creation.box(extents=(0.05, 0.05, 0.1))
    robot.add_object("box", [(box.vertices, box.faces)])
    T = np.eye(4)
    T[:3, 3] = (*robot.table.center_xy_m, robot.table.height_m + 0.05)
    q0 = robot.q_home.copy()
    seg = Segment("transit", 0, ("right", "left"), q0, q0, (0.05, 0.05), (-1, -1), (None, None), T)
    on = SegmentChecker(robot, "box", seg, 0.005, 0.001)
    off = SegmentChecker(robot, "box", seg, 0.005, 0.001, use_proxy=False)
    mask, hard = on.hard
    assert len(hard) >= 2 and mask.sum() == len(hard)
    rng = np.random.default_rng(4)
    a = q0[on.idx]
    x = np.clip(a + rng.normal(0.0, 0.5, (600, len(a))), on.lower, on.upper)
    assert np.array_equal(on.status(x), off.status(x))
    assert 50 < int((off.status(x) != "ok").sum()) < 550  # both kinds of states were there
    n_bad = 0
    for k in range(30):
        s = on.states(x[k], x[k + 30])
        got = on.first_bad(s)
        assert got == off.first_bad(s)
        assert on.all_free(s) == (got[0] < 0)
        n_bad += got[0] >= 0
    assert 0 < n_bad < 30
    assert on.n_hard > 0 and on.n_exact < 0.5 * off.n_exact


def test_plans_are_the_same_with_and_without_the_proxy() -> None:
    robot, _ = scene()
    params = default_config().motion
    for steps, _, _ in (pick_place_plan(), handover_plan()):
        on = plan_motion(robot, "block", steps, params, seed=1)
        off = plan_motion(robot, "block", steps, replace(params, proxy=False), seed=1)
        assert on.success and off.success
        assert on.trajectory is not None and off.trajectory is not None
        assert np.array_equal(on.trajectory.q, off.trajectory.q)
        assert [r.planner for r in on.reports] == [r.planner for r in off.reports]


def test_motion_checks_answer_the_same_in_any_order() -> None:
    """``all_free`` (bisection order) and ``first_bad`` (in order) agree on every line, with
    the proxy and without; ``first_bad`` names the same first colliding state either way."""
    robot = _cluttered(scene()[0])
    rng = np.random.default_rng(5)
    n_free = n_bad = 0
    for seg in _segments(scene()[0])[:8]:
        on = SegmentChecker(robot, "block", seg, 0.02)
        off = SegmentChecker(robot, "block", seg, 0.02, use_proxy=False)
        for _ in range(6):
            a = seg.q_start[on.idx]
            b = np.clip(a + rng.normal(0.0, 0.6, len(a)), on.lower, on.upper)
            s = on.states(a, b)
            truth = bool(off.valid(s).all())
            assert on.all_free(s) == off.all_free(s) == truth
            assert on.first_bad(s) == off.first_bad(s)
            assert (on.first_bad(s)[0] < 0) == truth
            n_free, n_bad = n_free + truth, n_bad + (not truth)
    assert n_free >= 5 and n_bad >= 5  # both kinds of lines were there


@pytest.mark.parametrize("n", [1, 2, 7, 64, 1000])
def test_bisection_order_is_a_permutation_middle_first(n: int) -> None:
    order = bisection_order(n)
    assert sorted(order.tolist()) == list(range(n))
    if n >= 7:
        assert abs(int(order[0]) - n // 2) <= n // 4  # a middle state first, not an end


@pytest.mark.parametrize(
    "shape",
    [
        coal.Box(0.1, 0.04, 0.3),
        coal.Cylinder(0.03, 0.25),
        coal.Capsule(0.02, 0.2),
        coal.Sphere(0.05),
        "hull",
    ],
    ids=["box", "cylinder", "capsule", "sphere", "hull"],
)
def test_spheres_contain_the_shape(shape) -> None:  # noqa: ANN001
    rng = np.random.default_rng(0)
    if shape == "hull":
        pts = rng.normal(size=(40, 3)) * (0.05, 0.02, 0.1)
        hull = trimesh.convex.convex_hull(pts)
        samples = trimesh.sample.volume_mesh(hull, 4000)
        samples = np.vstack([samples, hull.vertices, trimesh.sample.sample_surface(hull, 2000)[0]])
        shape = convex_shape(hull.vertices, hull.faces)
    elif isinstance(shape, coal.Box):
        samples = rng.uniform(-1, 1, (5000, 3)) * np.asarray(shape.halfSide)
        samples = np.vstack([samples, np.sign(samples) * np.asarray(shape.halfSide)])
    else:
        r = shape.radius
        h = getattr(shape, "halfLength", 0.0)
        u = rng.normal(size=(5000, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        if isinstance(shape, coal.Sphere):
            samples = u * r
        else:  # the side surface and the ends: the solid's farthest points
            ang = rng.uniform(0, 2 * np.pi, 5000)
            z = rng.uniform(-h, h, 5000)
            side = np.column_stack([r * np.cos(ang), r * np.sin(ang), z])
            ends = side * (1, 1, 0) + (0, 0, h) * np.sign(z)[:, None]
            if isinstance(shape, coal.Capsule):
                ends = u * r + (0, 0, h) * np.sign(u[:, 2:3])
            samples = np.vstack([side, ends])
    c, rad = shape_spheres(shape)
    d = np.linalg.norm(samples[:, None, :] - c[None], axis=2) - rad[None]
    assert np.all(d.min(axis=1) <= 1e-9), "a point of the shape lies outside every sphere"
    assert len(rad) <= 12
