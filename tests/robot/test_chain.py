"""The numba pose error (log map) against scipy, including rotations near pi."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from pipeline.robot.chain import pose_error

vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
    lambda v: np.linalg.norm(v) > 1e-3
)


@settings(max_examples=200, deadline=None)
@given(axis=vectors, angle=st.floats(0.0, np.pi), base=vectors, base_angle=st.floats(0, 3.0))
def test_rotation_error_is_the_log_of_the_relative_rotation(axis, angle, base, base_angle):
    R0 = Rotation.from_rotvec(np.asarray(base) / np.linalg.norm(base) * base_angle)
    rotvec = np.asarray(axis) / np.linalg.norm(axis) * angle
    T, target = np.eye(4), np.eye(4)
    T[:3, :3] = R0.as_matrix()
    target[:3, :3] = (Rotation.from_rotvec(rotvec) * R0).as_matrix()  # target = R_err @ R
    target[:3, 3] = (0.1, -0.2, 0.3)
    e = np.empty(6)
    pose_error(T, target, e)
    np.testing.assert_allclose(e[:3], (0.1, -0.2, 0.3), atol=1e-12)
    assert abs(np.linalg.norm(e[3:]) - angle) < 1e-6
    if angle < np.pi - 1e-3:
        np.testing.assert_allclose(e[3:], rotvec, atol=1e-6)
    else:  # at pi the axis sign is ambiguous
        np.testing.assert_allclose(np.abs(e[3:]), np.abs(rotvec), atol=1e-3)
