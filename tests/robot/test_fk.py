"""FK: the Nextage URDF against the joint table of facts §1.1; numba kernels vs pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pipeline.robot.chain import fk_jacobian
from pipeline.robot.robot import Robot

from .helpers import ROBOTS

# facts §1.1, typed in by hand: joint -> (parent joint, xyz, rpy, axis, lower, upper)
NEXTAGE_TABLE = {
    "CHEST_JOINT0": (None, (0, 0, 0), (0, 0, 0), (0, 0, 1), -2.84489, 2.84489),
    "HEAD_JOINT0": ("CHEST_JOINT0", (0, 0, 0.5695), (0, 0, 0), (0, 0, 1), -1.22173, 1.22173),
    "HEAD_JOINT1": ("HEAD_JOINT0", (0, 0, 0), (0, 0, 0), (0, 1, 0), -0.349066, 1.22173),
    "LARM_JOINT0": (
        "CHEST_JOINT0",
        (0, 0.145, 0.370296),
        (-0.261799, 0, 0),
        (0, 0, 1),
        -1.53589,
        1.53589,
    ),
    "LARM_JOINT1": ("LARM_JOINT0", (0, 0, 0), (0, 0, 0), (0, 1, 0), -2.44346, 1.0472),
    "LARM_JOINT2": ("LARM_JOINT1", (0, 0.095, -0.25), (0, 0, 0), (0, 1, 0), -2.75762, 0),
    "LARM_JOINT3": ("LARM_JOINT2", (-0.03, 0, 0), (0, 0, 0), (0, 0, 1), -1.8326, 2.87979),
    "LARM_JOINT4": ("LARM_JOINT3", (0, 0, -0.235), (0, 0, 0), (0, 1, 0), -1.74533, 1.74533),
    "LARM_JOINT5": ("LARM_JOINT4", (-0.047, 0, -0.09), (0, 0, 0), (1, 0, 0), -2.84489, 2.84489),
    "RARM_JOINT0": (
        "CHEST_JOINT0",
        (0, -0.145, 0.370296),
        (0.261799, 0, 0),
        (0, 0, 1),
        -1.53589,
        1.53589,
    ),
    "RARM_JOINT1": ("RARM_JOINT0", (0, 0, 0), (0, 0, 0), (0, 1, 0), -2.44346, 1.0472),
    "RARM_JOINT2": ("RARM_JOINT1", (0, -0.095, -0.25), (0, 0, 0), (0, 1, 0), -2.75762, 0),
    "RARM_JOINT3": ("RARM_JOINT2", (-0.03, 0, 0), (0, 0, 0), (0, 0, 1), -2.87979, 1.8326),
    "RARM_JOINT4": ("RARM_JOINT3", (0, 0, -0.235), (0, 0, 0), (0, 1, 0), -1.74533, 1.74533),
    "RARM_JOINT5": ("RARM_JOINT4", (-0.047, 0, -0.09), (0, 0, 0), (1, 0, 0), -2.84489, 2.84489),
}
URDF = "data/raw/robots/nextage/nextage.urdf"


def _rot(axis, angle: float) -> np.ndarray:
    """Rodrigues' formula: (3, 3)."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    return _rot((0, 0, 1), y) @ _rot((0, 1, 0), p) @ _rot((1, 0, 0), r)


def hand_fk(q: dict[str, float]) -> dict[str, np.ndarray]:
    """World pose (4, 4) of every joint's child link frame, from the table alone."""
    out: dict[str, np.ndarray] = {}
    for name, (parent, xyz, rpy, axis, _, _) in NEXTAGE_TABLE.items():
        origin = np.eye(4)
        origin[:3, :3] = _rpy(*rpy)
        origin[:3, 3] = xyz
        motion = np.eye(4)
        motion[:3, :3] = _rot(axis, q[name])
        out[name] = (np.eye(4) if parent is None else out[parent]) @ origin @ motion
    return out


def test_nextage_urdf_matches_joint_table() -> None:
    model = pin.buildModelFromUrdf(URDF)
    data = model.createData()
    assert sorted(model.names[1:]) == sorted(NEXTAGE_TABLE)
    gen = np.random.default_rng(0)
    for name, (*_, lo, hi) in NEXTAGE_TABLE.items():
        j = model.getJointId(name)
        assert model.lowerPositionLimit[model.joints[j].idx_q] == pytest.approx(lo, abs=1e-12)
        assert model.upperPositionLimit[model.joints[j].idx_q] == pytest.approx(hi, abs=1e-12)
    for _ in range(100):
        q = gen.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        pin.forwardKinematics(model, data, q)
        by_name = {n: float(q[model.joints[model.getJointId(n)].idx_q]) for n in NEXTAGE_TABLE}
        expected = hand_fk(by_name)
        for name, T in expected.items():
            np.testing.assert_allclose(data.oMi[model.getJointId(name)].homogeneous, T, atol=1e-9)


def test_nextage_tcp_is_table_fk_times_flange_times_gripper(robots: dict[str, Robot]) -> None:
    robot = robots["nextage"]
    gen = np.random.default_rng(1)
    flange = np.eye(4)
    flange[:3, :3] = _rpy(0, -np.pi / 2, 0)
    flange[:3, 3] = (-0.053, 0, 0)
    for arm, prefix in (("right", "RARM"), ("left", "LARM")):
        a = robot.arm(arm)
        Q = gen.uniform(a.lower, a.upper, (100, a.dof))
        got = robot.fk(arm, Q)
        for q, T in zip(Q, got, strict=True):
            joints = {n: 0.0 for n in NEXTAGE_TABLE} | {
                f"{prefix}_JOINT{i}": q[i] for i in range(6)
            }
            expected = hand_fk(joints)[f"{prefix}_JOINT5"] @ flange @ robot.flange_T_tcp(arm)
            np.testing.assert_allclose(T, expected, atol=1e-9)


@pytest.mark.parametrize("name", ROBOTS)
def test_kernel_fk_and_jacobian_match_pinocchio(robots: dict[str, Robot], name: str) -> None:
    robot = robots[name]
    model = robot.model.model
    data = model.createData()
    gen = np.random.default_rng(2)
    for arm in robot.arm_names:
        a = robot.arm(arm)
        c = a.chain
        for _ in range(20):
            q = robot.q_home
            q[a.q_idx] = gen.uniform(a.lower, a.upper)
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            J_pin = pin.getFrameJacobian(model, data, a.tcp_frame, pin.LOCAL_WORLD_ALIGNED)
            T, J = np.empty((4, 4)), np.empty((6, a.dof))
            fk_jacobian(c.parent_T_joint, c.axis, c.kind, c.last_T_tcp, q[a.q_idx], T, J, True)
            np.testing.assert_allclose(T, data.oMf[a.tcp_frame].homogeneous, atol=1e-12)
            np.testing.assert_allclose(J, J_pin[:, a.q_idx], atol=1e-12)


def test_single_configuration_gives_one_pose(robots: dict[str, Robot]) -> None:
    robot = robots["nextage"]
    T = robot.fk("right", robot.arm("right").home)
    assert T.shape == (4, 4)
    np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-12)
