"""``CollisionScene.check_pairs`` (per-configuration self checks, a box broad phase before coal)
gives exactly what ``CollisionScene.check`` gives on the combined configurations, and the
hand-over stage's tables are byte-identical with either."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import pinocchio as pin
import pytest

from pipeline.robot.collision import CollisionScene
from pipeline.robot.robot import Robot

from .helpers import ROBOTS

CATS = (("self_collision", "arm_collision"), ("arm_collision",), ("self_collision",))
ALL = ("self_collision", "arm_collision", "object_collision")


def reference_check_pairs(  # noqa: ANN201
    self,
    arm_q,
    jaw_m,
    rows,
    categories=CATS[0],
    held=None,
    grippers_apart=None,
    only_fingers_of=None,
):
    """The unoptimised path: every combination through ``check`` (one coal query per pair),
    every pair checked (``grippers_apart`` and ``only_fingers_of``, the caller's proofs, are
    not used)."""
    n = len(next(iter(rows.values())))
    q = np.array(np.broadcast_to(self.robot.q_home, (n, self.robot.nq)))
    for a in arm_q:
        q[:, self.robot.arms[a].q_idx] = arm_q[a][rows[a]]
    jaw = {a: jaw_m[a][rows[a]] for a in arm_q}
    if held is None:
        return self.check(q, jaw, categories=categories)
    arm, obj, tcp_T_obj = held
    return self.check(
        q, jaw, obj=obj, held_by=arm, tcp_T_obj=tcp_T_obj[rows[arm]], categories=categories
    )


def _random_pairs(robot: Robot, m: int, n: int, seed: int):
    """Per arm m configurations, half random in the joint range, half with the TCP near the
    hand-over box centre (so that the two arms meet), and n random combinations."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    box = robot.handover_box
    centre = (np.asarray(box.min_m) + np.asarray(box.max_m)) / 2.0 if box else np.zeros(3)
    arm_q, jaw, rows = {}, {}, {}
    for a in robot.arm_names:
        arm = robot.arm(a)
        mid, span = (arm.lower + arm.upper) / 2.0, (arm.upper - arm.lower) / 2.0
        T = np.tile(np.eye(4), (4 * m, 1, 1))
        T[:, :3, :3] = Rotation.random(4 * m, random_state=seed).as_matrix()
        T[:, :3, 3] = centre + rng.uniform(-0.1, 0.1, (4 * m, 3))
        q, st = robot.ik(a, T)
        near = q[st == "ok"][: m // 2]
        far = mid + span * rng.uniform(-0.8, 0.8, (m - len(near), arm.dof))
        arm_q[a] = np.concatenate([near, far])
        jaw[a] = rng.uniform(0.0, robot.grippers[a].stroke_max_m, m)
        rows[a] = rng.integers(0, m, n)
    return arm_q, jaw, rows


@pytest.mark.parametrize("name", ROBOTS)
def test_check_pairs_equals_check(robots: dict[str, Robot], name: str) -> None:
    robot = robots[name]
    arm_q, jaw, rows = _random_pairs(robot, 80, 4000, seed=7)
    for cats in CATS:
        got = robot.scene.check_pairs(arm_q, jaw, rows, categories=cats)
        want = reference_check_pairs(robot.scene, arm_q, jaw, rows, cats)
        np.testing.assert_array_equal(got, want)
    # the sample is not trivial: free rows and both kinds of collision
    st = set(robot.scene.check_pairs(arm_q, jaw, rows).tolist())
    assert {"ok", "self_collision", "arm_collision"} <= st, st


@pytest.mark.parametrize("name", ROBOTS)
def test_check_pairs_with_a_held_object_equals_check(robots: dict[str, Robot], name: str) -> None:
    """A 12 cm box held by one arm, 6 cm in front of its TCP: against the other arm (the
    broad phase), the giver's own arm, the body and the table (once per configuration)."""
    import trimesh

    robot = robots[name]
    m = trimesh.creation.box(extents=(0.12, 0.12, 0.12))
    robot.add_object("cube12", [(np.asarray(m.vertices), np.asarray(m.faces))])
    arm_q, jaw, rows = _random_pairs(robot, 80, 4000, seed=11)
    tcp_T_obj = np.tile(np.eye(4), (80, 1, 1))
    tcp_T_obj[:, 2, 3] = 0.06
    seen = set()
    for giver in robot.arm_names:
        for cats in (("arm_collision", "object_collision"), ("object_collision",), ALL):
            held = (giver, "cube12", tcp_T_obj)
            got = robot.scene.check_pairs(arm_q, jaw, rows, categories=cats, held=held)
            want = reference_check_pairs(robot.scene, arm_q, jaw, rows, cats, held)
            np.testing.assert_array_equal(got, want)
            seen |= set(got.tolist())
    assert "object_collision" in seen and "ok" in seen, seen


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("max_near", [0.0, 0.5, 1.0])  # the probe skips it, either, never
def test_object_broad_phase_drops_no_collision(
    robots: dict[str, Robot], name: str, max_near: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``check`` with an object (held, or resting near the TCP) equals coal on every row."""
    from pipeline.robot import collision_objects

    monkeypatch.setattr(collision_objects, "MAX_NEAR_FRACTION", max_near)
    monkeypatch.setattr(collision_objects, "PROBE_ROWS", 64)
    import trimesh

    robot = robots[name]
    scene = robot.scene
    m = trimesh.creation.box(extents=(0.1, 0.04, 0.16))
    robot.add_object("slab", [(np.asarray(m.vertices), np.asarray(m.faces))])
    arm_q, jaw, rows = _random_pairs(robot, 300, 300, seed=5)
    rng = np.random.default_rng(1)
    tcp_T_obj = np.tile(np.eye(4), (300, 1, 1))
    tcp_T_obj[:, :3, 3] = rng.uniform(-0.1, 0.1, (300, 3))
    for arm in robot.arm_names:
        q = robot.full_q({arm: arm_q[arm]})
        world_T_obj = robot.fk(arm, arm_q[arm]) @ tcp_T_obj
        cases = [
            ({"held_by": arm, "tcp_T_obj": tcp_T_obj}, arm, True),
            ({"held_by": arm, "tcp_T_obj": tcp_T_obj, "object_vs_table": False}, arm, False),
            ({"world_T_obj": world_T_obj}, "world", True),
        ]
        for kw, mode, vs_table in cases:
            got = robot.check(
                q, {arm: jaw[arm]}, obj="slab", categories=("object_collision",), **kw
            )
            pose = (mode, tcp_T_obj if mode != "world" else world_T_obj)
            Q = scene.extended_q(q, {arm: jaw[arm]}, pose)
            want = scene._run(scene._object_pool("slab", mode, vs_table), Q)
            np.testing.assert_array_equal(got == "object_collision", want)
            assert 0 < want.sum() < len(want)


@contextmanager
def without_broad_phase(scene: CollisionScene) -> Iterator[None]:
    """The scene as one with a joint type the broad phase does not model: every row goes to
    coal, each category as one pool of all its pairs (the unoptimised path)."""
    saved, scene._tree_arrays = scene._tree_arrays, False
    try:
        assert scene._tree() is None
        yield
    finally:
        scene._tree_arrays = saved


def test_without_the_broad_phase_the_results_are_the_same(robots: dict[str, Robot]) -> None:
    """A scene with a joint type the broad phase does not model sends every row to coal."""
    robot = robots["nextage"]
    arm_q, jaw, rows = _random_pairs(robot, 80, 2000, seed=2)
    got = robot.scene.check_pairs(arm_q, jaw, rows)
    with without_broad_phase(robot.scene):
        np.testing.assert_array_equal(robot.scene.check_pairs(arm_q, jaw, rows), got)


ROBOT_CATS = ("self_collision", "table_collision", "arm_collision")


@pytest.mark.parametrize("name", ROBOTS)
def test_check_with_per_pair_coal_equals_one_pool_per_category(
    robots: dict[str, Robot], name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``check``'s robot categories pair by pair (the boxes, then coal only on the pairs that
    may touch, one call per pair; forced here on any batch) give the statuses of one pool per
    category on every row, in a cell with obstacles, for every category subset; the sample
    holds every status."""
    from pipeline.robot import collision
    from pipeline.robot.obstacles import Obstacle, pose

    monkeypatch.setattr(collision, "PAIR_ROWS", 1)
    monkeypatch.setattr(collision, "MAX_NEAR_PAIRS", np.inf)
    monkeypatch.setattr(collision, "BOX_ROWS", 1000)  # several blocks
    base = robots[name]
    arm_q, jaw, rows = _random_pairs(base, 200, 3000, seed=13)
    q = np.array(np.broadcast_to(base.q_home, (3000, base.nq)))
    for a in base.arm_names:
        q[:, base.arm(a).q_idx] = arm_q[a][rows[a]]
    jaws = {a: jaw[a][rows[a]] for a in base.arm_names}
    box = base.handover_box
    centre = (np.asarray(box.min_m) + np.asarray(box.max_m)) / 2.0 if box else np.zeros(3)
    post = Obstacle("post", "box", pose(tuple(centre + [0.0, 0.0, 0.05]), (0, 0, 0)), (0.1,) * 3)
    robot = base.in_scene(None, (post,))
    seen: set[str] = set()
    for cats in (ROBOT_CATS, ("table_collision",), ("self_collision", "arm_collision")):
        assert robot.scene._pairwise(robot.scene.extended_q(q), cats)
        got = robot.scene.check(q, jaws, categories=cats)
        with without_broad_phase(robot.scene):
            want = robot.scene.check(q, jaws, categories=cats)
        np.testing.assert_array_equal(got, want)
        seen |= set(got.tolist())
    assert {"ok", *ROBOT_CATS} <= seen, seen


def test_check_goes_pair_by_pair_only_on_large_batches_of_few_near_pairs(
    robots: dict[str, Robot],
) -> None:
    """The choice between the two paths: a small batch, or one whose rows have many pairs
    whose boxes may touch (random whole-robot configurations), stays with the pools; a batch
    of configurations near home goes pair by pair."""
    from pipeline.robot import collision

    robot = robots["nextage"]
    scene = robot.scene
    cats = ROBOT_CATS
    home = scene.extended_q(np.broadcast_to(robot.q_home, (collision.PAIR_ROWS, robot.nq)))
    assert scene._pairwise(home, cats)
    assert not scene._pairwise(home[: collision.PAIR_ROWS - 1], cats)
    arm_q, jaw, rows = _random_pairs(robot, 200, collision.PAIR_ROWS, seed=13)
    q = np.array(np.broadcast_to(robot.q_home, (collision.PAIR_ROWS, robot.nq)))
    for a in robot.arm_names:
        q[:, robot.arm(a).q_idx] = arm_q[a][rows[a]]
    assert not scene._pairwise(scene.extended_q(q), cats)


def test_world_boxes_follow_pinocchio(robots: dict[str, Robot]) -> None:
    """The broad phase's forward kinematics places every geometry where pinocchio does."""
    robot = robots["nextage"]
    scene = robot.scene
    arm_q, jaw, _ = _random_pairs(robot, 5, 1, seed=3)
    q = robot.full_q(arm_q)
    Q = scene.extended_q(q, jaw)
    boxes = scene.world_boxes(Q)
    data, gdata = scene.model.createData(), scene.geom.createData()
    for r in range(len(Q)):
        pin.framesForwardKinematics(scene.model, data, Q[r])
        pin.updateGeometryPlacements(scene.model, data, scene.geom, gdata)
        for k in range(len(scene.info)):
            R = gdata.oMg[k].rotation
            np.testing.assert_allclose(boxes[r, k, 3:6].T, R, atol=1e-12)
            lo, hi = scene._local_box[k]
            centre = R @ ((lo + hi) / 2.0) + gdata.oMg[k].translation
            np.testing.assert_allclose(boxes[r, k, 2], centre, atol=1e-12)
            assert np.all(boxes[r, k, 0] < centre) and np.all(centre < boxes[r, k, 1])


@pytest.mark.parametrize("with_object", [False, True])
def test_handover_tables_are_byte_identical_to_the_unoptimised_path(
    smoke_data, tmp_path, monkeypatch: pytest.MonkeyPatch, with_object: bool
) -> None:
    """The smoke hand-over stage with ``check_pairs`` and the broad phase, and with the
    one-query-per-row path with every row going to coal (one pool per category), with and
    without the held object in the approach check."""
    from pipeline import catalog
    from tests.conftest import run_stage

    src, _ = smoke_data
    out = {}
    for label in ("new", "old"):
        dst = tmp_path / label
        shutil.copytree(src / "processed", dst / "processed")
        shutil.rmtree(dst / "processed" / "handover", ignore_errors=True)
        with monkeypatch.context() as mp:
            if label == "old":  # one query per combination, every row to coal, pools
                mp.setattr(CollisionScene, "check_pairs", reference_check_pairs)
                mp.setattr(CollisionScene, "_tree", lambda self: None)
            cfg = run_stage(
                dst,
                "handover",
                [
                    "robot=nextage",
                    "object=ttube",
                    "scale=smoke",
                    "compute=sequential",
                    f"handover.approach_object_check={str(with_object).lower()}",
                ],
            )
        d = catalog.output_dir(cfg, "handover", robot="nextage", object="ttube")
        out[label] = {p.name: p.read_bytes() for p in sorted(d.glob("*.parquet"))}
    assert len(out["new"]) == 3
    assert out["new"] == out["old"]


def _pair_clear_reference(g, obj_T_grasp, jaw_m, left, right):  # noqa: ANN001, ANN202
    """gripper_pair_clear before the separating-axis step: AABBs, then coal per near pair."""
    from pipeline.feasibility.handover import gripper_aabbs, gripper_parts
    from pipeline.robot.gripper import GripperObjectChecker

    box = gripper_aabbs(g, obj_T_grasp, jaw_m)
    a, b = box[left], box[right]
    overlap = (a[:, :, None, 0] <= b[:, None, :, 1]) & (b[:, None, :, 0] <= a[:, :, None, 1])
    near = overlap.all(axis=-1).any(axis=(1, 2))
    out = np.ones(len(left), dtype=bool)
    for gl in np.unique(left[near]):
        rows = np.flatnonzero(near & (left == gl))
        checker = GripperObjectChecker(g, gripper_parts(g, obj_T_grasp[gl], float(jaw_m[gl])))
        out[rows] = ~checker.collides(obj_T_grasp[right[rows]], jaw_m[right[rows]])
    return out


def test_gripper_pair_clearance_equals_the_coal_only_path(smoke_data) -> None:
    """Every (left, right) pair of the smoke grasps, and of the grasps turned by 1-5 degrees
    (near-touching pairs), with and without the separating-axis step."""
    from scipy.spatial.transform import Rotation

    from pipeline import catalog, io
    from pipeline.feasibility.handover import gripper_pair_clear
    from pipeline.robot.gripper import Gripper
    from tests.robot.helpers import gripper_config

    _, cfg = smoke_data
    grasps = io.read_table(
        catalog.path(cfg, "grasps", gripper="robotiq85", object="ttube"), "grasps"
    )
    G = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
    jaw = grasps["jaw_width_m"].to_numpy()
    turn = np.tile(np.eye(4), (len(G), 1, 1))
    turn[:, :3, :3] = Rotation.from_rotvec(
        np.random.default_rng(0).uniform(-0.09, 0.09, (len(G), 3))
    ).as_matrix()
    G = np.concatenate([G, turn @ G])
    jaw = np.concatenate([jaw, jaw])
    g = Gripper.from_config(gripper_config("robotiq85"))
    k = len(G)
    left, right = np.repeat(np.arange(k), k), np.tile(np.arange(k), k)
    got = gripper_pair_clear(g, G, jaw, left, right)
    want = _pair_clear_reference(g, G, jaw, left, right)
    np.testing.assert_array_equal(got, want)
    assert 0 < (~want).sum() < len(want)


def test_a_touching_pair_gets_the_same_answer_whatever_was_checked_before(
    robots: dict[str, Robot], monkeypatch: pytest.MonkeyPatch
) -> None:
    """hrp5p's waist box touching a shoulder cylinder (|distance| <= 2 um, paper-scale
    hand-over rows): each row's status is the same alone, after any other of them, reversed,
    pooled and pair by pair. With pinocchio's cached GJK guess (each query started from the
    last one of the same pair) the pair-by-pair answers of 5 of these 8 rows depended on the
    row before."""
    from pathlib import Path

    from pipeline.robot import collision

    X = np.loadtxt(Path(__file__).parents[1] / "data" / "hrp5p_touching.txt")
    scene = robots["hrp5p"].scene
    cats = ("self_collision", "table_collision", "arm_collision")

    def statuses(Q: np.ndarray, pairs: bool) -> list[str]:
        with monkeypatch.context() as mp:
            mp.setattr(collision, "PAIR_ROWS", 1 if pairs else 10**9)
            mp.setattr(collision, "MAX_NEAR_PAIRS", np.inf)
            robot_q = Q[:, : scene.robot.nq]
            jaw = {a: 2 * Q[:, i] for a, i in scene.finger_q.items()}
            return scene.check(robot_q, jaw, categories=cats).tolist()

    want = statuses(X, pairs=False)
    assert {"ok", "self_collision"} <= set(want)  # both answers occur
    for pairs in (False, True):
        assert statuses(X, pairs) == want
        assert statuses(X[::-1], pairs) == want[::-1]
        for k in range(len(X)):
            assert statuses(X[[k]], pairs) == [want[k]]
            for m in range(len(X)):
                assert statuses(X[[m, k]], pairs)[1] == want[k]


def test_threaded_broad_phase_kernels_equal_the_serial_ones(robots: dict[str, Robot]) -> None:
    """The box and overlap kernels split over numba's threads give the serial kernels' bytes:
    each row is computed alone (the chunking only decides which thread computes it)."""
    from pipeline.robot import broadphase as bp

    robot = robots["nextage"]
    scene = robot.scene
    arm_q, jaw, rows = _random_pairs(robot, 40, 700, seed=5)
    Q = scene.extended_q(
        robot.full_q({a: arm_q[a][rows[a]] for a in arm_q}), {a: jaw[a][rows[a]] for a in jaw}
    )
    gos = scene.geom.geometryObjects
    joints = np.array([int(go.parentJoint) for go in gos], dtype=np.int64)
    placements = np.array([go.placement.homogeneous for go in gos])
    args = (np.ascontiguousarray(Q), scene._tree(), (joints, placements, scene._local_box), 1e-3)
    serial = bp.geometry_boxes(*args)
    assert serial.tobytes() == bp.geometry_boxes_threads(*args, 3).tobytes()
    pairs = np.array(scene._pair_sets["arm"], dtype=np.int64)
    pairs = np.ascontiguousarray(pairs[np.argsort(pairs[:, 1], kind="stable")])
    idx, h = np.arange(len(Q)), scene._half
    one = bp.any_overlap(serial, serial, idx, idx, pairs, h, h)
    assert 0 < one.sum() < len(Q)  # the case is not trivial
    np.testing.assert_array_equal(one, bp.any_overlap(serial, serial, idx, idx, pairs, h, h, 2))
    for got, want in zip(
        bp.near_pairs(serial, serial, idx, idx, pairs, h, h, 2),
        bp.near_pairs(serial, serial, idx, idx, pairs, h, h),
        strict=True,
    ):
        np.testing.assert_array_equal(got, want)
    assert bp.threads_for(bp.ROWS_PER_THREAD - 1, 2) == 1 and bp.threads_for(10**6, 1) == 1
