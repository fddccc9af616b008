"""Quaternions of rotation matrices: scipy's, bit for bit, without its checks' fixed cost.

``Rotation.from_matrix(R).as_quat()`` first checks every matrix (its determinant, and
``R Rᵀ`` against the identity; a matrix that fails is replaced by its nearest rotation, an
SVD), then converts. On the batches of a few dozen rows that IK and the collision checks pass
it, those checks cost ~6x the conversion (~190 vs ~30 µs a call). :func:`as_quat` makes a
stricter check in numba (``R Rᵀ`` within ``ORTHONORMAL_TOL`` of the identity, entry by entry,
and a positive determinant); where every matrix passes it, scipy's check would pass too, so its
conversion alone (``assume_valid=True``) gives the same bits; otherwise scipy does it all.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from scipy.spatial.transform import Rotation

# scipy accepts |R Rᵀ - I| <= 1e-12 off the diagonal; this is 10x stricter, which leaves room
# for the few ulps by which two ways of summing R Rᵀ may differ
ORTHONORMAL_TOL = 1e-13


@nb.njit(cache=True, nogil=True)
def _orthonormal(R: np.ndarray, tol: float) -> bool:
    """Whether every (3, 3) matrix of R (n, 3, 3) is a rotation to ``tol`` (see module)."""
    for n in range(R.shape[0]):
        for i in range(3):
            for j in range(i, 3):
                s = R[n, i, 0] * R[n, j, 0] + R[n, i, 1] * R[n, j, 1] + R[n, i, 2] * R[n, j, 2]
                if abs(s - (1.0 if i == j else 0.0)) > tol:
                    return False
        det = (
            R[n, 0, 0] * (R[n, 1, 1] * R[n, 2, 2] - R[n, 1, 2] * R[n, 2, 1])
            - R[n, 0, 1] * (R[n, 1, 0] * R[n, 2, 2] - R[n, 1, 2] * R[n, 2, 0])
            + R[n, 0, 2] * (R[n, 1, 0] * R[n, 2, 1] - R[n, 1, 1] * R[n, 2, 0])
        )
        if det <= 0.5:
            return False
    return True


def as_quat(R: np.ndarray) -> np.ndarray:
    """(n, 4) scalar-last unit quaternions of rotation matrices R (n, 3, 3), equal bit for bit
    to ``Rotation.from_matrix(R).as_quat()``."""
    R = np.ascontiguousarray(R, dtype=np.float64).reshape(-1, 3, 3)
    valid = _orthonormal(R, ORTHONORMAL_TOL)
    return np.asarray(Rotation.from_matrix(R, assume_valid=valid).as_quat()).reshape(-1, 4)
