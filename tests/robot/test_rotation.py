"""as_quat: scipy's quaternions bit for bit, its checks' fixed cost only where needed."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline.robot.rotation import _orthonormal, as_quat


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def _scipy(R: np.ndarray) -> np.ndarray:
    return np.asarray(Rotation.from_matrix(R).as_quat()).reshape(-1, 4)


def test_rotations_and_their_products_get_scipys_bits() -> None:
    """Random rotations, products of two and three (what FK chains make), one by one and in
    batches: the same bits as scipy with its checks."""
    R = Rotation.random(60_000, random_state=11).as_matrix()
    two = R[:20_000] @ R[20_000:40_000]
    three = two @ R[40_000:]
    for M in (R, two, three, R[:1], three[:7]):
        assert _orthonormal(np.ascontiguousarray(M), 1e-13)
        assert np.array_equal(_bits(as_quat(M)), _bits(_scipy(M)))


@pytest.mark.parametrize("shear", [1e-12, 1e-9, 1e-3])
def test_a_matrix_that_is_not_a_rotation_takes_scipys_whole_path(shear: float) -> None:
    """One sheared matrix in the batch: the stricter check fails, and scipy makes its nearest
    rotation (an SVD) as it would alone; the bits are scipy's with its checks, which differ
    from its conversion alone for the larger shears (so the fast path would be wrong)."""
    R = Rotation.random(5, random_state=3).as_matrix()
    R[2, 0, 1] += shear
    assert not _orthonormal(R, 1e-13)
    assert np.array_equal(_bits(as_quat(R)), _bits(_scipy(R)))
    if shear >= 1e-9:
        fast = Rotation.from_matrix(R, assume_valid=True).as_quat()
        assert not np.array_equal(_bits(fast), _bits(_scipy(R)))


def test_a_reflection_is_refused_as_scipy_refuses_it() -> None:
    R = np.diag([1.0, 1.0, -1.0])[None]
    with pytest.raises(ValueError, match="determinant"):
        as_quat(R)


def test_no_matrices_no_quaternions() -> None:
    assert as_quat(np.zeros((0, 3, 3))).shape == (0, 4)
