"""Batched collision checks: known free and known colliding configurations of every robot."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from pipeline.robot.collision import CATEGORIES
from pipeline.robot.robot import Robot

from .helpers import ROBOTS

# points just inside the front of each torso box (world frame, m)
TORSO = {
    "nextage": (0.06, -0.05, 0.35),
    "hrp2kai": (0.08, -0.05, 0.15),
    "hrp5p": (0.12, -0.05, 0.3),
}


def _orientations(approach: np.ndarray, n: int = 8) -> np.ndarray:
    """(n, 3, 3) TCP rotations with z = approach, rolled about it."""
    z = approach / np.linalg.norm(approach)
    a = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    y0 = np.cross(z, a)
    y0 /= np.linalg.norm(y0)
    out = []
    for t in np.linspace(0, 2 * np.pi, n, endpoint=False):
        y = np.cos(t) * y0 + np.sin(t) * np.cross(z, y0)
        out.append(np.stack([np.cross(y, z), y, z], axis=1))
    return np.array(out)


def _targets(p, approach) -> np.ndarray:
    R = _orientations(np.asarray(approach, dtype=float))
    T = np.tile(np.eye(4), (len(R), 1, 1))
    T[:, :3, :3] = R
    T[:, :3, 3] = p
    return T


def _solve(robot: Robot, arm: str, p, approach, free_of=(), base=None, **kw) -> np.ndarray:
    """One robot configuration (nq,) putting the arm's TCP at p, free of the given categories."""
    T = np.concatenate([_targets(p, a) for a in np.reshape(approach, (-1, 3))])
    if free_of:
        q, st = robot.ik_free(arm, T, base_q=base, attempts=6, categories=tuple(free_of), **kw)
    else:
        q, st = robot.ik(arm, T)
    ok = np.flatnonzero(st == "ok")
    assert len(ok), f"{robot.name}/{arm}: no IK solution at {p}: {st}"
    return robot.full_q({arm: q[ok[0]]}, base)[0]


def _cube(size: float) -> list[tuple[np.ndarray, np.ndarray]]:
    m = trimesh.creation.box(extents=(size, size, size))
    return [(np.asarray(m.vertices), np.asarray(m.faces))]


@pytest.mark.parametrize("name", ROBOTS)
def test_home_is_free(robots: dict[str, Robot], name: str) -> None:
    robot = robots[name]
    assert robot.check(robot.q_home[None]).tolist() == ["ok"]
    assert robot.scene.table_body_overlap() == []


@pytest.mark.parametrize("name", ROBOTS)
def test_hand_inside_torso_is_self_collision(robots: dict[str, Robot], name: str) -> None:
    robot = robots[name]
    approaches = [(0.0, 1.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (-1.0, 1.0, 0.0)]
    q = _solve(robot, "right", TORSO[name], approaches)
    assert robot.check(q[None]).tolist() == ["self_collision"]
    assert any("gripper" in a + b for a, b in robot.scene.colliding_pairs(q, "self"))


@pytest.mark.parametrize("name", ROBOTS)
def test_hand_below_table_top_is_table_collision(robots: dict[str, Robot], name: str) -> None:
    robot = robots[name]
    t = robot.table
    assert t is not None
    for arm, y in (("right", -0.15), ("left", 0.15)):
        p = (t.center_xy_m[0], y, t.height_m - 0.01)
        q = _solve(robot, arm, p, (0.0, 0.0, -1.0), free_of=["self_collision"])
        assert robot.check(q[None]).tolist() == ["table_collision"]
        above = _solve(
            robot,
            arm,
            (p[0], p[1], t.height_m + 0.03),
            (0.0, 0.0, -1.0),
            free_of=["self_collision"],
        )
        assert robot.check(above[None], categories=("table_collision",)).tolist() == ["ok"]


@pytest.mark.parametrize("name", ROBOTS)
def test_hands_at_one_point_is_arm_collision(robots: dict[str, Robot], name: str) -> None:
    robot = robots[name]
    box = robot.handover_box
    assert box is not None
    p = 0.5 * (np.asarray(box.min_m) + np.asarray(box.max_m))
    free = ("self_collision", "table_collision")
    # opposite approaches with rolls 90° apart in _orientations: both pad pairs on one line
    q_r, st_r = robot.ik_free("right", _targets(p, (0.0, 1.0, 0.0)), attempts=6, categories=free)
    q_l, st_l = robot.ik_free("left", _targets(p, (0.0, -1.0, 0.0)), attempts=6, categories=free)
    both = [k for k in (0, 2, 4, 6) if st_r[k] == "ok" and st_l[k] == "ok"]
    assert both, f"{name}: no common hand-over roll: {st_r} {st_l}"
    q = robot.full_q({"right": q_r[both[0]], "left": q_l[both[0]]})[0]
    assert robot.check(q[None]).tolist() == ["arm_collision"]
    # the same right-arm configuration with the left arm at home is free
    q_right = robot.full_q({"right": robot.arm_q("right", q)})
    assert robot.check(q_right).tolist() == ["ok"]


def test_object_on_table_follows_jaw_width(robots: dict[str, Robot]) -> None:
    robot = robots["nextage"]
    robot.add_object("cube50", _cube(0.05))
    t = robot.table
    assert t is not None
    p = (t.center_xy_m[0], -0.15, t.height_m + 0.025)
    q = _solve(robot, "right", p, (0.0, 0.0, -1.0), free_of=["self_collision"])
    world_T_obj = np.eye(4)
    world_T_obj[:3, 3] = p
    Q = np.stack([q, q])
    status = robot.check(
        Q, jaw_m={"right": np.array([0.08, 0.03])}, obj="cube50", world_T_obj=world_T_obj
    )
    assert status.tolist() == ["ok", "object_collision"]


def test_held_object_vs_table_and_holding_gripper(robots: dict[str, Robot]) -> None:
    robot = robots["nextage"]
    robot.add_object("cube50", _cube(0.05))
    t = robot.table
    assert t is not None
    p = (t.center_xy_m[0], -0.15, t.height_m + 0.02)  # cube bottom 5 mm below the table top
    q = _solve(robot, "right", p, (0.0, 0.0, -1.0), free_of=["self_collision"])
    kw = {"jaw_m": {"right": 0.03}, "obj": "cube50", "held_by": "right", "tcp_T_obj": np.eye(4)}
    assert robot.check(q[None], **kw).tolist() == ["object_collision"]
    assert robot.check(q[None], object_vs_table=False, **kw).tolist() == ["ok"]  # pads ignored
    lifted = _solve(
        robot, "right", (p[0], p[1], p[2] + 0.1), (0.0, 0.0, -1.0), free_of=["self_collision"]
    )
    assert robot.check(lifted[None], **kw).tolist() == ["ok"]


def test_one_object_pose_for_all_rows_equals_it_stacked(robots: dict[str, Robot]) -> None:
    """extended_q converts a single object pose once: the same rows as that pose given per row,
    bit for bit, in the world and held."""
    robot = robots["nextage"]
    robot.add_object("cube50", _cube(0.05))
    scene = robot.scene
    gen = np.random.default_rng(3)
    lo, hi = robot.model.model.lowerPositionLimit, robot.model.model.upperPositionLimit
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=5).as_matrix()
    T[:3, 3] = gen.uniform(-0.3, 0.3, 3)
    for n in (0, 1, 6):
        Q = gen.uniform(lo, hi, (n, robot.nq))
        for mode in ("world", "right"):
            one = scene.extended_q(Q, {"right": 0.03}, (mode, T))
            stacked = scene.extended_q(Q, {"right": 0.03}, (mode, np.repeat(T[None], n, 0)))
            assert one.shape == stacked.shape and one.tobytes() == stacked.tobytes(), (n, mode)
    Q = gen.uniform(lo, hi, (6, robot.nq))
    world = scene.extended_q(Q, None, ("world", T))
    assert not np.array_equal(world, scene.extended_q(Q, None, ("world", np.eye(4))))


def test_batch_equals_rows_and_status_values(robots: dict[str, Robot]) -> None:
    robot = robots["hrp5p"]
    gen = np.random.default_rng(4)
    lo, hi = robot.model.model.lowerPositionLimit, robot.model.model.upperPositionLimit
    Q = gen.uniform(lo, hi, (200, robot.nq))
    batch = robot.check(Q)
    rows = np.array([robot.check(q[None])[0] for q in Q[:40]])
    assert batch[:40].tolist() == rows.tolist()
    assert set(np.unique(batch)) <= {"ok", *CATEGORIES}
    assert (batch == "ok").any() and (batch == "self_collision").any()


def test_disabled_pairs_are_not_checked(robots: dict[str, Robot]) -> None:
    robot = robots["nextage"]
    scene = robot.scene
    links = {
        frozenset((scene.info[i].link, scene.info[j].link))
        for pairs in scene._pair_sets.values()
        for i, j in pairs
    }
    assert frozenset(("RARM_JOINT0_Link", "RARM_JOINT1_Link")) not in links  # adjacent
    assert frozenset(("RARM_JOINT5_Link", "right_gripper")) not in links  # one body
    assert frozenset(("RARM_JOINT1_Link", "CHEST_JOINT0_Link")) in links
    assert frozenset(("right_gripper", "left_gripper")) in links


def test_threads_give_the_same_statuses() -> None:
    """A robot loaded with 2 collision threads (the benchmarks) checks batches alike."""
    from .helpers import load

    one, two = load("hrp5p"), load("hrp5p", n_threads=2)
    gen = np.random.default_rng(8)
    lo, hi = one.model.model.lowerPositionLimit, one.model.model.upperPositionLimit
    Q = gen.uniform(lo, hi, (300, one.nq))
    assert two.scene.n_threads == 2
    assert two.check(Q).tolist() == one.check(Q).tolist()


# Two gripper finger boxes of nextage at a paper-scale hand-over release (left finger_right,
# right finger_left): they overlap by 0.224 mm (the separating-axis test below finds no gap), yet
# coal's boolean GJK at its default tolerance (1e-6) reports them apart.
_FINGER_HALF = (0.0135, 0.006, 0.03675)
_OVERLAP_POSES = (
    (
        (-0.9730574536545968, -0.07712576914230518, 0.2172804814552841, 0.3772094244962156),
        (-0.22563614078514801, 0.1247696085306495, -0.9661888411478853, 0.010173198503998688),
        (0.04740805689771639, -0.9891835828203561, -0.13881035847467055, 0.2822799585423113),
    ),
    (
        (-0.5180566779981739, 0.04172391172837667, 0.8543280362785592, 0.4014884108885405),
        (0.8553461713531504, 0.025800270676010206, 0.5174140249206164, -0.036928094410072915),
        (-0.00045335747927915655, 0.9987960058105595, -0.04905439066861133, 0.2789085264716167),
    ),
)


def _sat_overlap(T1: np.ndarray, T2: np.ndarray, half: np.ndarray) -> float:
    """The smallest overlap of two equal boxes over the 15 separating axes (> 0: they overlap)."""
    A, B, t = T1[:3, :3], T2[:3, :3], T2[:3, 3] - T1[:3, 3]
    axes = [*A.T, *B.T, *(np.cross(a, b) for a in A.T for b in B.T)]
    gaps = []
    for ax in axes:
        if np.linalg.norm(ax) > 1e-9:
            ax = ax / np.linalg.norm(ax)
            gaps.append(half @ np.abs(A.T @ ax) + half @ np.abs(B.T @ ax) - abs(t @ ax))
    return float(min(gaps))


@pytest.mark.parametrize("broadphase", [True, False])
def test_pooled_check_finds_overlap_default_gjk_misses(robots, broadphase: bool) -> None:
    import coal
    import pinocchio as pin

    T = [np.vstack([np.array(p), [0, 0, 0, 1]]) for p in _OVERLAP_POSES]
    half = np.array(_FINGER_HALF)
    assert _sat_overlap(T[0], T[1], half) > 2e-4  # a real overlap of 0.22 mm
    scene = robots["nextage"].scene
    geom = pin.GeometryModel()
    for k, world_T in enumerate(T):
        box = coal.Box(*(2 * half))
        geom.addGeometryObject(pin.GeometryObject(f"finger_{k}", 0, pin.SE3(world_T), box))
    pool = scene._pool([(0, 1)], geom, broadphase=broadphase)
    assert scene._run(pool, scene.q_default[None]).tolist() == [True]
