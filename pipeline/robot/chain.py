"""Serial-chain kinematics compiled with numba: FK, TCP Jacobian, batched damped least squares.

A :class:`SerialChain` is the arm from the world frame to its TCP as plain arrays extracted from a
(reduced) pinocchio model: for joint ``i`` the fixed placement ``parent_T_joint[i]`` (the locked
joints and fixed links already folded in), its unit axis in the joint frame and its type
(revolute or prismatic); then ``last_T_tcp``. FK is
``world_T_tcp = Π_i (parent_T_joint[i] · exp(axis_i q_i)) · last_T_tcp``.
Tests check these kernels against pinocchio.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np
import pinocchio as pin

from pipeline.errors import RobotModelError

REVOLUTE, PRISMATIC = 0, 1


@dataclass(frozen=True)
class SerialChain:
    """One arm as arrays; ``dof`` joints, world frame = model root, metres/radians."""

    parent_T_joint: np.ndarray  # (dof, 4, 4) float64
    axis: np.ndarray  # (dof, 3) float64, unit, in the joint frame
    kind: np.ndarray  # (dof,) int64, REVOLUTE | PRISMATIC
    last_T_tcp: np.ndarray  # (4, 4) float64
    lower: np.ndarray  # (dof,) float64
    upper: np.ndarray  # (dof,) float64

    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.axis.shape[0])


def extract_chain(
    model: pin.Model, joint_ids: list[int], tcp_frame: int, where: str = "arm"
) -> SerialChain:
    """The chain of ``joint_ids`` (root to tip order) ending at frame ``tcp_frame``.

    ``joint_ids`` must be exactly the moving joints that support the frame (others locked).
    """
    frame = model.frames[tcp_frame]
    support = [j for j in model.supports[frame.parentJoint] if j != 0]
    if list(support) != list(joint_ids):
        names = [model.names[j] for j in support]
        raise RobotModelError(f"{where}: the chain to the TCP moves joints {names}")
    data = model.createData()
    q0 = pin.neutral(model)
    pin.forwardKinematics(model, data, q0)
    parent_T_joint, axes, kinds = [], [], []
    for j in joint_ids:
        jm = model.joints[j]
        if jm.nq != 1 or jm.nv != 1:
            raise RobotModelError(
                f"{where}: joint '{model.names[j]}' is {jm.shortname()}; arms need 1-DoF revolute "
                "or prismatic joints with limits"
            )
        parent_T_joint.append(model.jointPlacements[j].homogeneous)
        S = np.asarray(data.joints[j].S).reshape(6)  # motion subspace: [linear; angular]
        lin, ang = S[:3], S[3:]
        if np.linalg.norm(ang) > 0.5:
            axes.append(ang / np.linalg.norm(ang))
            kinds.append(REVOLUTE)
        else:
            axes.append(lin / np.linalg.norm(lin))
            kinds.append(PRISMATIC)
    idx = [model.joints[j].idx_q for j in joint_ids]
    return SerialChain(
        parent_T_joint=np.ascontiguousarray(parent_T_joint, dtype=np.float64),
        axis=np.ascontiguousarray(axes, dtype=np.float64),
        kind=np.asarray(kinds, dtype=np.int64),
        last_T_tcp=np.ascontiguousarray(frame.placement.homogeneous, dtype=np.float64),
        lower=np.asarray(model.lowerPositionLimit[idx], dtype=np.float64),
        upper=np.asarray(model.upperPositionLimit[idx], dtype=np.float64),
    )


@nb.njit(cache=True, nogil=True)
def _motion(kind: int, axis: np.ndarray, q: float, out: np.ndarray) -> None:
    """``out`` (4, 4) = exp of the joint motion: a rotation about / translation along ``axis``."""
    for r in range(4):
        for c in range(4):
            out[r, c] = 1.0 if r == c else 0.0
    if kind == PRISMATIC:
        out[0, 3] = axis[0] * q
        out[1, 3] = axis[1] * q
        out[2, 3] = axis[2] * q
        return
    x, y, z = axis[0], axis[1], axis[2]
    c, s = np.cos(q), np.sin(q)
    t = 1.0 - c
    out[0, 0] = t * x * x + c
    out[0, 1] = t * x * y - s * z
    out[0, 2] = t * x * z + s * y
    out[1, 0] = t * x * y + s * z
    out[1, 1] = t * y * y + c
    out[1, 2] = t * y * z - s * x
    out[2, 0] = t * x * z - s * y
    out[2, 1] = t * y * z + s * x
    out[2, 2] = t * z * z + c


@nb.njit(cache=True, nogil=True)
def _matmul4(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out = a @ b`` for rigid (4, 4) transforms (last row 0 0 0 1)."""
    for r in range(3):
        for c in range(4):
            acc = a[r, 0] * b[0, c] + a[r, 1] * b[1, c] + a[r, 2] * b[2, c]
            if c == 3:
                acc += a[r, 3]
            out[r, c] = acc
    out[3, 0] = 0.0
    out[3, 1] = 0.0
    out[3, 2] = 0.0
    out[3, 3] = 1.0


@nb.njit(cache=True, nogil=True)
def fk_jacobian(
    P: np.ndarray,
    A: np.ndarray,
    K: np.ndarray,
    tip: np.ndarray,
    q: np.ndarray,
    T: np.ndarray,
    J: np.ndarray,
    want_jacobian: bool,
) -> None:
    """World TCP pose ``T`` (4, 4) and its world-aligned Jacobian ``J`` (6, dof) at ``q``.

    ``J`` rows: linear velocity of the TCP point (m/s per unit), then angular velocity.
    """
    dof = A.shape[0]
    cur = np.eye(4)
    tmp = np.empty((4, 4))
    mot = np.empty((4, 4))
    origins = np.empty((dof, 3))
    axes_w = np.empty((dof, 3))
    for i in range(dof):
        _matmul4(cur, P[i], tmp)
        for k in range(3):
            origins[i, k] = tmp[k, 3]
            axes_w[i, k] = tmp[k, 0] * A[i, 0] + tmp[k, 1] * A[i, 1] + tmp[k, 2] * A[i, 2]
        _motion(K[i], A[i], q[i], mot)
        _matmul4(tmp, mot, cur)
    _matmul4(cur, tip, T)
    if not want_jacobian:
        return
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    for i in range(dof):
        wx, wy, wz = axes_w[i, 0], axes_w[i, 1], axes_w[i, 2]
        if K[i] == PRISMATIC:
            J[0, i], J[1, i], J[2, i] = wx, wy, wz
            J[3, i], J[4, i], J[5, i] = 0.0, 0.0, 0.0
        else:
            rx, ry, rz = px - origins[i, 0], py - origins[i, 1], pz - origins[i, 2]
            J[0, i] = wy * rz - wz * ry
            J[1, i] = wz * rx - wx * rz
            J[2, i] = wx * ry - wy * rx
            J[3, i], J[4, i], J[5, i] = wx, wy, wz


@nb.njit(cache=True, nogil=True)
def fk_batch(P: np.ndarray, A: np.ndarray, K: np.ndarray, tip: np.ndarray, Q: np.ndarray):
    """World TCP poses for configurations ``Q`` (n, dof) -> (n, 4, 4)."""
    n = Q.shape[0]
    out = np.empty((n, 4, 4))
    J = np.empty((6, A.shape[0]))
    for t in range(n):
        fk_jacobian(P, A, K, tip, Q[t], out[t], J, False)
    return out


def fk(chain: SerialChain, q: np.ndarray) -> np.ndarray:
    """world_T_tcp: (n, 4, 4) float64, metres, for q: (n, dof) rad; (dof,) gives (4, 4)."""
    q = np.asarray(q, dtype=np.float64)
    Q = np.ascontiguousarray(q.reshape(-1, chain.dof))
    out = fk_batch(chain.parent_T_joint, chain.axis, chain.kind, chain.last_T_tcp, Q)
    return out[0] if q.ndim == 1 else out


@nb.njit(cache=True, nogil=True)
def pose_error(T: np.ndarray, target: np.ndarray, e: np.ndarray) -> None:
    """``e`` (6,) = [p_target - p, log(R_target R^T)] in the world frame (m, rad)."""
    for k in range(3):
        e[k] = target[k, 3] - T[k, 3]
    # R_err = Rt @ R^T
    R = np.empty((3, 3))
    for r in range(3):
        for c in range(3):
            R[r, c] = target[r, 0] * T[c, 0] + target[r, 1] * T[c, 1] + target[r, 2] * T[c, 2]
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    cos_a = min(1.0, max(-1.0, 0.5 * (tr - 1.0)))
    vx, vy, vz = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    if cos_a > 0.999999:
        f = 0.5 + (1.0 - cos_a) / 12.0  # first terms of a / (2 sin a)
        e[3], e[4], e[5] = f * vx, f * vy, f * vz
        return
    a = np.arccos(cos_a)
    s = np.sin(a)
    if s > 1e-6:
        f = a / (2.0 * s)
        e[3], e[4], e[5] = f * vx, f * vy, f * vz
        return
    # a close to pi: axis from the diagonal of R = 2 n n^T - I
    d0, d1, d2 = R[0, 0], R[1, 1], R[2, 2]
    if d0 >= d1 and d0 >= d2:
        x = np.sqrt(max(0.0, 0.5 * (d0 + 1.0)))
        y, z = R[0, 1] / (2.0 * x), R[0, 2] / (2.0 * x)
    elif d1 >= d2:
        y = np.sqrt(max(0.0, 0.5 * (d1 + 1.0)))
        x, z = R[0, 1] / (2.0 * y), R[1, 2] / (2.0 * y)
    else:
        z = np.sqrt(max(0.0, 0.5 * (d2 + 1.0)))
        x, y = R[0, 2] / (2.0 * z), R[1, 2] / (2.0 * z)
    e[3], e[4], e[5] = a * x, a * y, a * z
