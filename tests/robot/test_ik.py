"""Batched IK: FK(IK(x)) = x within tolerance, success on reachable targets, statuses."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from pipeline.robot.chain import pose_error
from pipeline.robot.robot import Robot

from .helpers import ROBOTS

TOL_M, TOL_RAD = 1e-4, 1e-3


def _errors(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    e = np.empty(6)
    pos, rot = [], []
    for a, b in zip(A, B, strict=True):
        pose_error(a, b, e)
        pos.append(np.linalg.norm(e[:3]))
        rot.append(np.linalg.norm(e[3:]))
    return np.array(pos), np.array(rot)


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("arm", ["right", "left"])
def test_fk_of_ik_is_the_target(robots: dict[str, Robot], name: str, arm: str) -> None:
    robot = robots[name]
    a = robot.arm(arm)
    gen = np.random.default_rng(3)
    targets = robot.fk(arm, gen.uniform(a.lower, a.upper, (500, a.dof)))
    q, status = robot.ik(arm, targets)
    ok = status == "ok"
    assert ok.mean() >= 0.99, f"{name}/{arm}: success {ok.mean():.3f}"
    assert np.all((q >= a.lower - 1e-12) & (q <= a.upper + 1e-12))
    pos, rot = _errors(robot.fk(arm, q[ok]), targets[ok])
    assert pos.max() < TOL_M and rot.max() < TOL_RAD
    assert set(np.unique(status)) <= {"ok", "ik_fail"}


def test_home_target_returns_home(robots: dict[str, Robot]) -> None:
    robot = robots["nextage"]
    home = robot.arm("right").home
    q, status = robot.ik("right", robot.fk("right", home[None]))
    assert status[0] == "ok"
    np.testing.assert_allclose(q[0], home, atol=1e-9)


def test_unreachable_targets(robots: dict[str, Robot]) -> None:
    robot = robots["hrp5p"]
    T = np.tile(np.eye(4), (2, 1, 1))
    T[0, :3, 3] = (3.0, 0.0, 0.0)  # 3 m away: out of reach, no iterations spent
    T[1, :3, 3] = (0.0, 0.4, 0.45)  # the other side of the body, inside the reach sphere
    q, status = robot.ik("right", T)
    assert status[0] == "out_of_reach"
    assert status[1] in ("ik_fail", "ok")
    assert q.shape == (2, 9)


def test_redundant_arm_stays_near_home_for_a_near_target(robots: dict[str, Robot]) -> None:
    robot = robots["hrp5p"]
    a = robot.arm("left")
    q_near = a.home + 0.05
    q, status = robot.ik("left", robot.fk("left", q_near[None]))
    assert status[0] == "ok"
    assert np.linalg.norm(q[0] - a.home) <= np.linalg.norm(q_near - a.home) + 1e-6


def test_batch_shapes_and_seed(robots: dict[str, Robot]) -> None:
    robot = robots["nextage"]
    a = robot.arm("right")
    target = robot.fk("right", a.home[None] + 0.1)
    q, status = robot.ik("right", target, seed=a.home + 0.1)  # 6 dof: the seed is the solution
    assert q.shape == (1, 6) and status.shape == (1,) and status[0] == "ok"
    np.testing.assert_allclose(q[0], a.home + 0.1, atol=1e-9)
    q0, s0 = robots["hrp2kai"].ik("right", np.empty((0, 4, 4)))
    assert q0.shape == (0, 7) and s0.shape == (0,)


def test_ik_free_rows_do_not_depend_on_the_batch(robots: dict[str, Robot]) -> None:
    robot = robots["hrp2kai"]
    a = robot.arm("right")
    T = robot.fk("right", np.random.default_rng(5).uniform(a.lower, a.upper, (120, a.dof)))
    q_all, s_all = robot.ik_free("right", T)
    parts = [robot.ik_free("right", T[i : i + 7]) for i in range(0, len(T), 7)]
    np.testing.assert_array_equal(np.concatenate([p[0] for p in parts]), q_all)
    assert np.concatenate([p[1] for p in parts]).tolist() == s_all.tolist()
    assert (s_all == "ok").any() and set(np.unique(s_all)) <= {
        "ok",
        "ik_fail",
        "self_collision",
        "table_collision",
        "arm_collision",
    }


def _random_poses(gen: np.random.Generator, n: int, centre: np.ndarray, half: float) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = Rotation.random(n, random_state=int(gen.integers(2**31))).as_matrix()
    T[:, :3, 3] = centre + gen.uniform(-half, half, (n, 3))
    return T


@pytest.mark.parametrize("name", ROBOTS)
def test_the_wrist_bound_only_skips_rows_the_solver_fails(
    robots: dict[str, Robot], name: str
) -> None:
    """The unreachable-target cut changes no result: the same q and ok as the solver without
    it, on reachable (FK) targets and on random poses around the shoulder; and it does cut."""
    from pipeline.robot.ik import IKSolver

    robot = robots[name]
    a = robot.arm("right")
    gen = np.random.default_rng(11)
    reachable = robot.fk("right", gen.uniform(a.lower, a.upper, (200, a.dof)))
    centre = a.chain.parent_T_joint[0][:3, 3]
    T = np.concatenate([reachable, _random_poses(gen, 400, centre, 0.7)])
    cut = IKSolver(a.chain, a.home, robot.ik_params)
    full = IKSolver(a.chain, a.home, robot.ik_params)
    full.bound.active = False
    q1, ok1 = cut.solve(T)
    q0, ok0 = full.solve(T)
    np.testing.assert_array_equal(q1, q0)
    np.testing.assert_array_equal(ok1, ok0)
    may = cut.bound.may_reach(T)
    assert may[:200].all()  # FK targets are reachable by construction
    assert (~may).sum() >= 50 and not ok0[~may].any()


def test_the_wrist_bound_holds_for_chains_with_offsets_and_prismatic_joints() -> None:
    """Every FK pose of random chains (revolute or prismatic first joint, a prismatic joint
    in the middle, tilted axes and offsets) passes the bound; poses far enough fail it."""
    from scipy.spatial.transform import Rotation

    from pipeline.robot.chain import PRISMATIC, REVOLUTE, SerialChain, fk
    from pipeline.robot.ik import IKParams, WristBound

    gen = np.random.default_rng(2)
    for first in (REVOLUTE, PRISMATIC):
        dof = 6
        P = np.tile(np.eye(4), (dof, 1, 1))
        P[:, :3, :3] = Rotation.random(dof, random_state=3).as_matrix()
        P[:, :3, 3] = gen.uniform(-0.2, 0.2, (dof, 3))
        axis = gen.normal(size=(dof, 3))
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)
        kind = np.array([first, REVOLUTE, PRISMATIC, REVOLUTE, REVOLUTE, REVOLUTE])
        lower = np.where(kind == PRISMATIC, -0.1, -np.pi)
        upper = np.where(kind == PRISMATIC, 0.15, np.pi)
        tip = np.eye(4)
        tip[:3, 3] = (0.05, -0.02, 0.18)
        chain = SerialChain(P, axis, kind, tip, lower, upper)
        bound = WristBound(chain, IKParams())
        T = fk(chain, gen.uniform(lower, upper, (20_000, dof)))
        assert bound.may_reach(T).all()
        far = T.copy()
        far[:, :3, 3] += 3.0
        assert not bound.may_reach(far).any()


@pytest.mark.parametrize("name", ROBOTS)
def test_threads_give_the_same_solutions(robots: dict[str, Robot], name: str) -> None:
    """The threaded batch kernel (online planning, ``n_threads`` > 1) solves every row alone:
    the same q and ok, bit for bit, as one thread, on solvable and on failing rows."""
    from pipeline.robot.ik import IKSolver

    robot = robots[name]
    a = robot.arm("left")
    gen = np.random.default_rng(23)
    reachable = robot.fk("left", gen.uniform(a.lower, a.upper, (150, a.dof)))
    T = np.concatenate([reachable, _random_poses(gen, 150, a.chain.parent_T_joint[0][:3, 3], 0.5)])
    one = IKSolver(a.chain, a.home, robot.ik_params)
    two = IKSolver(a.chain, a.home, robot.ik_params, n_threads=2)
    if numba.config.NUMBA_NUM_THREADS >= 2:
        assert two._batch(len(T)).__name__ == "_solve_batch_threads"  # the threaded kernel
    assert two._batch(20).__name__ == "_solve_batch"  # a few rows stay in this thread
    q1, ok1 = one.solve(T)
    q2, ok2 = two.solve(T)
    np.testing.assert_array_equal(q2, q1)
    np.testing.assert_array_equal(ok2, ok1)
    assert ok1.any() and not ok1.all()
