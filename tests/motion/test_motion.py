"""Motion planning: planners around an obstacle, Cartesian moves, plan expansion, Alg. 1.

Scenes are built from the Nextage model and a box ("block") registered as the object, with
grasps and key configurations from the feasibility module, so no pipeline data is needed.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pipeline.motion.planner import (
    MotionMemo,
    MotionParams,
    MotionResult,
    SegmentChecker,
    plan_motion,
    plan_segment,
    segment_key,
    segment_seed,
)
from pipeline.motion.replanning import plan_with_replanning
from pipeline.motion.segments import (
    Grip,
    KeyStep,
    Segment,
    build_trajectory,
    expand,
    key_steps,
)
from pipeline.regrasp.blacklist import Transition
from pipeline.regrasp.steps import Step
from tests.conftest import default_config
from tests.motion.conftest import (  # noqa: E402
    FAST,
    check_valid,
    handover_plan,
    mark,
    over_block_segment,
    pick_place_plan,
    scene,
)


@pytest.mark.parametrize("planner", ["rrtconnect", "ddrrt"])
def test_planner_goes_around_the_object(planner):
    robot, _ = scene()
    seg = over_block_segment()
    check = SegmentChecker(robot, "block", seg, 0.005)
    assert check.path_status(np.stack([seg.q_start, seg.q_goal])[:, check.idx]) != "ok"
    res = plan_segment(robot, "block", seg, replace(FAST, planner=planner), seed=3)
    assert res.ok and res.planner == planner, res.cause
    assert np.allclose(res.path[0], seg.q_start) and np.allclose(res.path[-1], seg.q_goal)
    assert len(res.path) > 2
    assert check.path_status(res.path[:, check.idx]) == "ok"
    check_valid(build_trajectory(robot, [seg], [res.path]), seg.world_T_obj, seg.world_T_obj)


@pytest.mark.parametrize("planner", ["rrtconnect", "ddrrt"])
def test_same_seed_same_path(planner):
    robot, _ = scene()
    seg = over_block_segment()
    p = replace(FAST, planner=planner)
    a, b, c = (plan_segment(robot, "block", seg, p, seed=s).path for s in (5, 5, 6))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_blocked_goal_reports_its_cause():
    robot, _ = scene()
    seg = over_block_segment()
    inside = replace(seg, world_T_obj=robot.fk("right", seg.q_goal[robot.arm("right").q_idx]))
    res = plan_segment(robot, "block", inside, FAST)
    assert not res.ok and res.cause == "goal_collision:object_collision"


def test_cartesian_approach_is_a_straight_tcp_line():
    robot, _ = scene()
    steps, a, _ = pick_place_plan()
    segs = expand(robot, steps)
    approach = next(s for s in segs if s.kind == "approach")
    res = plan_segment(robot, "block", approach, FAST)
    assert res.ok and res.planner == "cartesian"
    tcp = robot.fk("right", res.path[:, robot.arm("right").q_idx])[:, :3, 3]
    line = tcp[-1] - tcp[0]
    off = np.cross(tcp - tcp[0], line / np.linalg.norm(line))
    assert np.abs(off).max() < 1e-3 and np.linalg.norm(line) == pytest.approx(0.05, abs=1e-3)


def test_expand_pick_transfer_place():
    robot, _ = scene()
    steps, _, _ = pick_place_plan()
    kinds = [s.kind for s in expand(robot, steps)]
    assert kinds == [
        "transit",
        "approach",
        "grasp",
        "lift",
        "transfer",
        "descend",
        "release",
        "retreat",
        "transit",
    ]
    segs = expand(robot, steps)
    assert segs[0].block == mark(10) and segs[-1].block == mark(12)
    assert segs[4].grasp[robot.arm_names.index("right")] == steps[0].grip.grasp_id


def test_expand_rejects_a_broken_chain():
    robot, _ = scene()
    steps, _, _ = pick_place_plan()
    with pytest.raises(ValueError, match="transfer by left"):
        expand(robot, [steps[0], replace(steps[1], grip=replace(steps[1].grip, arm="left"))])


def test_pick_transfer_place_plans_and_validates():
    robot, _ = scene()
    steps, a, b = pick_place_plan("left")
    for planner in ("rrtconnect", "ddrrt"):
        res = plan_motion(robot, "block", steps, replace(FAST, planner=planner), seed=1)
        assert res.success, (res.cause, res.reports)
        check_valid(res.trajectory, a, b)


def test_a_memo_gives_the_same_motion_and_plans_a_segment_once():
    robot, _ = scene()
    steps, _, _ = pick_place_plan("left")
    alone = plan_motion(robot, "block", steps, FAST, seed=5)
    memo = MotionMemo()
    first = plan_motion(robot, "block", steps, FAST, seed=5, memo=memo)
    again = plan_motion(robot, "block", steps, FAST, seed=5, memo=memo)
    assert alone.success and first.success and again.success
    assert len(memo.segments) == len(set(first.keys)) and memo.hits == len(again.keys)
    for res in (first, again):
        assert res.keys == alone.keys
        assert np.array_equal(res.trajectory.q, alone.trajectory.q)
    # a row's motion time counts the segments it took from the memo
    assert again.time_s >= sum(r.time_s for r in first.reports)


def test_a_segments_motion_depends_on_its_content_not_its_place():
    robot, _ = scene()
    seg = over_block_segment()
    moved = replace(seg, step=7, block=Transition(removed=np.array([3])))
    assert segment_key(moved) == segment_key(seg)
    for other in (replace(seg, q_goal=seg.q_goal + 1e-9), replace(seg, jaw_m=(0.01, 0.02))):
        assert segment_key(other) != segment_key(seg)
    steps, _, _ = handover_plan()
    memo = MotionMemo()
    res = plan_motion(robot, "block", steps, FAST, seed=5, memo=memo)
    searched = [r.segment for r in res.reports if r.planner == FAST.planner]  # seed matters
    k = searched[-1]
    key = segment_key(res.segments[k])
    seed = segment_seed(5, int.from_bytes(key[:8], "little"))  # not segment k's index
    alone = plan_segment(robot, "block", res.segments[k], FAST, seed)
    assert alone.ok and np.array_equal(alone.path, memo.segments[key].path)
    other = plan_segment(robot, "block", res.segments[k], FAST, seed + 1)
    assert not np.array_equal(other.path, alone.path)  # the seed matters for this one


def test_handover_plan_moves_both_arms_and_validates():
    robot, _ = scene()
    steps, a, b = handover_plan()
    res = plan_motion(robot, "block", steps, FAST, seed=2)
    assert res.success, (res.cause, [r for r in res.reports if not r.ok])
    kinds = [s.kind for s in res.segments]
    assert "handover" in kinds and kinds.count("grasp") == 2 and kinds.count("release") == 2
    hand = res.segments[kinds.index("handover")]
    assert hand.arms == ("left", "right") or hand.arms == ("right", "left")
    assert "both" in set(res.trajectory.attached)
    check_valid(res.trajectory, a, b)


def test_key_steps_carry_each_steps_transition():
    marks = [Transition(sources=(1,)), mark(40), mark(42), mark(44), Transition(targets=(2,))]
    steps = [
        Step("pick", 0, 3, "initial", block=marks[0]),
        Step("transfer", 0, 3, "table", 7, edges=(40, 41), block=marks[1]),
        Step("regrasp-on-table", 0, 3, "table", 7, -1, 1, 9, edges=(42, 43), block=marks[2]),
        Step("transfer", 1, 9, "goal", edges=(44, 45), block=marks[3]),
        Step("place", 1, 9, "goal", block=marks[4]),
    ]
    seen = []

    def grip_of(arm, grasp, at, pose, handover):
        seen.append((arm, grasp, at, pose))
        return Grip(arm, grasp, np.eye(4), np.eye(4), 0.04, 0.044, np.zeros(6), np.zeros(6))

    ks = key_steps(steps, grip_of)
    assert [k.block for k in ks] == marks
    assert seen[2] == ("left", 9, "table", 7) and seen[0] == ("right", 3, "initial", -1)


def test_a_carry_to_a_handover_blacklists_that_pair_from_that_predecessor():
    """The dual-arm carry (giver to the hand-over pose, receiver to its pre-grasp) depends on
    where the giver comes from: it blacklists the turn (transfer's leg in -> the pair)."""
    robot, _ = scene()
    steps, _, _ = handover_plan()
    transfer = replace(steps[1], block=Transition(turns=((70, 11, 21),)))
    handover = replace(steps[2], block=Transition(exits=((70, 99),)))
    segs = expand(robot, [steps[0], transfer, handover, *steps[3:]])
    carry = next(s for s in segs if s.kind == "handover")
    assert carry.block == Transition(turns=((70, 11, 99),))
    approach = next(s for s in segs if s.kind == "approach" and s.step == 2)
    assert approach.block == handover.block


def test_alg1_blacklists_until_a_motion_is_found():
    calls = []

    def motion_of(plan):
        seg = Segment(
            "transit",
            0,
            ("right",),
            np.zeros(12),
            np.zeros(12),
            (0.0, 0.0),
            (-1, -1),
            (None, None),
            np.eye(4),
            block=mark(plan),
        )
        ok = plan == 3
        return MotionResult(
            ok,
            None,
            [seg],
            blocked=-1 if ok else 0,
            blocked_by=Transition() if ok else mark(plan),
            cause=None if ok else "no_path",
            time_s=0.5,
        )

    def replan(block):
        calls.append(block)
        return block.exits[0][1] + 1

    out = plan_with_replanning(1, motion_of, replan)
    assert out.success and out.plan == 3 and out.n_replans == 2
    assert calls == [mark(1), mark(2)] and out.causes == {"no_path": 2} and out.motion_s == 1.5
    out = plan_with_replanning(1, motion_of, lambda e: None)
    assert not out.success and out.failure == "no_path" and out.n_replans == 1


def test_motion_section_is_the_planner_params_with_values_only_in_conf():
    assert isinstance(default_config().motion, MotionParams)
    with pytest.raises(TypeError):  # no second copy of the values in the dataclass
        MotionParams()  # type: ignore[call-arg]


def _walled_rrt(max_checks: int, time_limit_s: float) -> tuple[np.ndarray | None, int, float]:
    """RRTConnect in the unit square with a wall at x = 0.5 that has no gap: no path exists."""
    import time

    from pipeline.motion.ddrrt import rrt_connect

    calls = [0]

    def valid(x: np.ndarray) -> np.ndarray:
        return np.abs(x[:, 0] - 0.5) > 0.05

    def motion_ok(a: np.ndarray, b: np.ndarray) -> bool:
        calls[0] += 1
        ts = np.linspace(0.0, 1.0, 50)[:, None]
        return bool(valid(a + ts * (b - a)).all())

    lo, hi = np.zeros(2), np.ones(2)
    t0 = time.perf_counter()
    path = rrt_connect(
        np.array([0.1, 0.5]),
        np.array([0.9, 0.5]),
        lo,
        hi,
        valid,
        motion_ok,
        time_limit_s,
        seed=3,
        max_checks=max_checks,
    )
    return path, calls[0], time.perf_counter() - t0


def test_rrtconnect_stops_at_its_motion_check_budget_not_the_clock():
    path, calls, wall = _walled_rrt(max_checks=200, time_limit_s=30.0)
    assert path is None
    assert 200 <= calls <= 205  # the budget, give or take the checks of the last iteration
    assert wall < 10.0  # far from the 30 s clock
    again = _walled_rrt(max_checks=200, time_limit_s=30.0)
    assert again[1] == calls  # the same work on a second run: independent of machine load


def test_ddrrt_dynamic_domain_shrinks_on_collision_and_rejects_samples():
    """Yershova's dynamic domain: a node's radius is infinite until an extension from it
    collides, then ``radius``; samples outside every node's domain are rejected."""
    from pipeline.motion.ddrrt import DDRRTParams, _extend, _sample, _Tree, ddrrt_connect

    def wall(a: np.ndarray, b: np.ndarray) -> float:
        """Free fraction of the segment a -> b in the unit square with a wall at x = 0.5 that
        has a gap at y > 0.8."""
        ts = np.linspace(0.0, 1.0, 201)
        pts = a + np.outer(ts, b - a)
        blocked = (np.abs(pts[:, 0] - 0.5) < 0.02) & (pts[:, 1] < 0.8)
        return 1.0 if not blocked.any() else float(ts[np.argmax(blocked)] - 1e-9)

    tree = _Tree(np.array([0.45, 0.2]))
    assert np.isinf(tree.radius[0])
    assert _extend(tree, 0, np.array([0.9, 0.2]), 0.1, 0.05, wall) == -1  # into the wall
    assert tree.radius[0] == 0.05 and tree.n == 1
    info = {"rejected": 0.0}
    near, q = _sample(tree, np.zeros(2), np.ones(2), np.random.default_rng(0), 1000, info)
    assert near == 0 and np.linalg.norm(q - tree.x[0]) <= 0.05 and info["rejected"] > 10

    rng = np.random.default_rng(3)
    p = DDRRTParams(step_rad=0.05, radius_rad=0.1, max_iter=20000)
    path, stats = ddrrt_connect(
        np.array([0.1, 0.1]), np.array([0.9, 0.1]), np.zeros(2), np.ones(2), wall, rng, p
    )
    assert path is not None and stats["rejected"] > 0
    assert all(wall(a, b) >= 1.0 for a, b in zip(path[:-1], path[1:], strict=True))
    assert path[:, 1].max() > 0.8  # through the gap


def test_a_regrasp_right_after_the_pick_puts_the_object_back_down_first():
    """A replan around a blacklisted pick may pick with one grasp and regrasp at the same pose
    (start -> rest_init -> start'): the lifted object is lowered back before the release."""
    from tests.motion.conftest import on_table, table_grips

    robot, _ = scene()
    a, b = on_table(0.30, -0.12), on_table(0.40, -0.04, yaw=0.4)
    ga, gb = table_grips("right", a), table_grips("right", b)
    g1, g2 = sorted(set(ga))[0], sorted(set(ga) & set(gb))[0]
    assert g1 != g2 or len(ga) > 1
    if g1 == g2:
        g1 = sorted(set(ga) - {g2})[0]
    steps = [
        KeyStep("pick", ga[g1], mark(1)),
        KeyStep("regrasp-on-table", ga[g2], mark(2)),
        KeyStep("transfer", gb[g2], mark(3)),
        KeyStep("place", gb[g2], mark(4)),
    ]
    kinds = [s.kind for s in expand(robot, steps)]
    lift = kinds.index("lift")
    assert kinds[lift + 1 : lift + 4] == ["descend", "release", "retreat"]


def test_a_failed_lift_after_a_regrasp_blocks_every_way_out_of_its_grip(monkeypatch):
    """The lift out of the grip a regrasp takes carries the next transfer's ``departure`` (the
    grip's own grasp and lift configurations decide it, not where the object goes) and Alg. 1
    gets that when it fails; the regrasp's other segments and the transfer keep their own."""
    import pipeline.motion.planner as planner
    from tests.motion.conftest import on_table, table_grips

    robot, _ = scene()
    a, b = on_table(0.30, -0.12), on_table(0.40, -0.04, yaw=0.4)
    ga, gb = table_grips("right", a), table_grips("right", b)
    g2 = sorted(set(ga) & set(gb))[0]
    g1 = sorted(set(ga) - {g2})[0]
    steps = [
        KeyStep("pick", ga[g1], mark(1)),
        KeyStep("regrasp-on-table", ga[g2], mark(2)),
        KeyStep("transfer", gb[g2], mark(3), departure=mark(31)),
        KeyStep("place", gb[g2], mark(4)),
    ]
    segs = expand(robot, steps)
    lifts = [s for s in segs if s.kind == "lift"]
    assert [s.step for s in lifts] == [0, 1]  # the pick's, and the regrasp's new grasp's
    assert lifts[0].block == mark(1) and lifts[1].block == mark(31)
    assert {s.block for s in segs if s.step == 1 and s.kind != "lift"} == {mark(2)}
    assert {s.block for s in segs if s.step == 2} == {mark(3)}

    cartesian = planner.cartesian_path

    def fail_second_lift(robot, seg, check, params):  # noqa: ANN001, ANN202
        if seg.kind == "lift" and seg.step == 1:
            return None, "cartesian_discontinuity"
        return cartesian(robot, seg, check, params)

    monkeypatch.setattr(planner, "cartesian_path", fail_second_lift)
    res = plan_motion(robot, "block", steps, FAST)
    assert not res.success and res.segments[res.blocked].kind == "lift"
    assert res.blocked_by == mark(31) and res.cause == "cartesian_discontinuity"


def test_a_regrasp_at_the_goal_then_the_place_releases_the_new_grasp_where_it_was_taken():
    """A replan around a blocked place may carry the object to the goal with one grasp, regrasp
    there and place with another (seen on hrp5p x connector: pick g298, transfer, regrasp
    g298 -> g31 at the goal, place g31). The new grasp is not lifted: grasp, then release and
    retreat, and the object ends at the goal pose."""
    from tests.motion.conftest import on_table, table_grips

    robot, _ = scene()
    a, b = on_table(0.30, -0.12), on_table(0.40, -0.04, yaw=0.4)
    ga, gb = table_grips("right", a), table_grips("right", b)
    both = sorted(set(ga) & set(gb))
    g1 = both[0]
    g2 = next(g for g in sorted(gb) if g != g1)
    steps = [
        KeyStep("pick", ga[g1], mark(1)),
        KeyStep("transfer", gb[g1], mark(2)),
        KeyStep("regrasp-on-table", gb[g2], mark(3)),
        KeyStep("place", gb[g2], mark(4)),
    ]
    segs = expand(robot, steps)
    by_step = [[s.kind for s in segs if s.block == mark(k)] for k in (3, 4)]
    assert by_step == [
        ["release", "retreat", "transit", "approach", "grasp"],  # the regrasp: no lift
        ["release", "retreat", "transit"],  # the place, then home
    ]
    assert segs[-1].grasp == (-1, -1)
    np.testing.assert_allclose(segs[-1].world_T_obj, gb[g2].world_T_obj, atol=1e-9)


def test_a_regrasp_by_the_same_arm_at_another_width_changes_its_jaw_at_rest():
    """After its release the arm waits at the old grip's pre-grasp, centimetres from the object,
    its jaw at the old open width; a width is known clear only there and at the new grip's
    pre-grasp (each at its own width) and at rest. A new grasp of another width (wider or
    narrower) is reached via home, where the jaw changes; one of the same width directly."""
    from tests.motion.conftest import JAW, on_table, table_grips

    robot, _ = scene()
    right = robot.arm("right").q_idx
    a, b = on_table(0.30, -0.12), on_table(0.40, -0.04, yaw=0.4)
    ga, gb = table_grips("right", a), table_grips("right", b)
    both = sorted(set(ga) & set(gb))
    g1, g2 = both[0], both[1]
    via_home = ["release", "retreat", "transit", "preshape", "transit", "approach", "grasp"]
    for width, order in (
        (JAW + 0.03, via_home),
        (JAW + 0.001, via_home),
        (gb[g1].open_jaw_m, ["release", "retreat", "transit", "approach", "grasp"]),
    ):
        new = replace(gb[g2], open_jaw_m=width)
        steps = [
            KeyStep("pick", ga[g1], mark(1)),
            KeyStep("transfer", gb[g1], mark(2)),
            KeyStep("regrasp-on-table", new, mark(3)),
            KeyStep("place", new, mark(4)),
        ]
        segs = expand(robot, steps, jaw_start={"right": width})
        regrasp = [s for s in segs if s.block == mark(3)]
        assert [s.kind for s in regrasp] == order
        np.testing.assert_array_equal(regrasp[2].q_start[right], gb[g1].q_pregrasp)
        np.testing.assert_array_equal(regrasp[-3].q_goal[right], new.q_pregrasp)
        if "preshape" in order:
            pre = regrasp[3]
            np.testing.assert_array_equal(pre.q_start, robot.q_home)
            assert pre.jaw_m[robot.arm_names.index("right")] == width
            first = [s.kind for s in segs if s.block == mark(1)]  # from rest, at the new width
            assert first[:3] == ["preshape", "transit", "approach"]
            np.testing.assert_array_equal(segs[0].q_start, robot.q_home)


@pytest.mark.parametrize("robot_name", ["nextage", "talos"])
def test_levers_bound_every_moving_points_displacement(robot_name):
    """verify_step_m rests on Robot.levers: along a straight joint line no point of an arm's
    links or gripper moves farther than sum |dq_i| * lever_i (checked on the geometry's AABB
    corners and the TCP, for random lines)."""
    import pinocchio as pin

    from tests.robot.helpers import load

    robot = load(robot_name)
    rng = np.random.default_rng(0)
    model, geom = robot.model.model, robot.model.geom
    data, gdata = model.createData(), geom.createData()

    def points(q):
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, geom, gdata)
        out = []
        for k, go in enumerate(geom.geometryObjects):
            go.geometry.computeLocalAABB()
            lo, hi = (
                np.asarray(go.geometry.aabb_local.min_),
                np.asarray(go.geometry.aabb_local.max_),
            )
            corners = np.array(
                [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
            )
            M = gdata.oMg[k]
            out.append(corners @ M.rotation.T + M.translation)
        return np.concatenate(out)

    for arm in robot.arm_names:
        a = robot.arm(arm)
        lever = robot.levers(arm)
        for _ in range(5):
            q0 = robot.q_home
            q1 = q0.copy()
            q0[a.q_idx] = rng.uniform(a.lower, a.upper)
            q1[a.q_idx] = np.clip(q0[a.q_idx] + rng.normal(0, 0.05, a.dof), a.lower, a.upper)
            bound = float(np.abs(q1 - q0)[a.q_idx] @ lever)
            moved = np.linalg.norm(points(q1) - points(q0), axis=1).max()
            tcp = np.linalg.norm(
                robot.fk(arm, q1[a.q_idx])[:3, 3] - robot.fk(arm, q0[a.q_idx])[:3, 3]
            )
            assert moved <= bound + 1e-9 and tcp <= bound + 1e-9


def test_a_failed_descend_blocks_every_way_into_its_grip(monkeypatch):
    """The descend onto a transfer's grip carries the step's ``arrival`` (its lift and grasp
    configurations decide it, not the predecessor) and Alg. 1 gets that when it fails; the
    transfer to the lift keeps the step's own edge."""
    import pipeline.motion.planner as planner

    robot, _ = scene()
    pick, carry, place = pick_place_plan()[0]
    steps = [pick, replace(carry, arrival=mark(21)), place]
    by_kind = {s.kind: s for s in expand(robot, steps) if s.step == 1}
    assert by_kind["descend"].block == mark(21) and by_kind["transfer"].block == mark(11)

    cartesian = planner.cartesian_path

    def fail_descend(robot, seg, check, params):  # noqa: ANN001, ANN202
        if seg.kind == "descend":
            return None, "cartesian_ik_fail"
        return cartesian(robot, seg, check, params)

    monkeypatch.setattr(planner, "cartesian_path", fail_descend)
    res = plan_motion(robot, "block", steps, FAST)
    assert not res.success and res.segments[res.blocked].kind == "descend"
    assert res.blocked_by == mark(21) and res.cause == "cartesian_ik_fail"
