"""Batched inverse kinematics for one arm: Levenberg–Marquardt in numba, seeded from a table.

For each target the solver runs a damped least-squares / Levenberg–Marquardt iteration
(Sugihara's damping ``λ = E + λ0``, ``E`` the weighted squared error) with the joints clipped to
their limits, first from the caller's seed (the home posture by default), then from the
configurations of the nearest neighbours of the target in a precomputed table of FK samples
(scipy ``cKDTree`` over position + scaled rotation). Redundant arms (dof > 6) move in the
null space of the task towards the home posture at every step. A target is solved when the
position error is below ``tol_m`` and the rotation error below ``tol_rad``.

A target the arm provably cannot reach is not iterated on (:class:`WristBound`): the last
joint's origin is rigid in the TCP frame, so the target fixes where it must be, and no
configuration puts it farther from the first joint's axis circle than the links between can
stretch. Such rows fail exactly as the solver would fail them (``ok`` False, ``q`` the seed);
an unreachable target costs the solver all its restarts (~30x a solved one), so this only
saves time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np
from scipy.spatial import cKDTree

from pipeline.robot.chain import REVOLUTE, SerialChain, fk, fk_jacobian, pose_error
from pipeline.robot.rotation import as_quat
from pipeline.robot.threads import numba_threads


@dataclass(frozen=True)
class IKParams:
    """Settings of :class:`IKSolver`: tolerances (metres, radians), damping, iteration counts
    and the seed table."""

    tol_m: float = 1e-4
    tol_rad: float = 1e-3
    rot_weight: float = 0.5  # metres per radian in the LM error metric
    damping: float = 1e-6  # λ0 of the LM damping
    error_damping: float = 0.3  # λ = error_damping * E + λ0 (Sugihara: 1)
    null_gain: float = 0.5  # per-step pull towards home in the null space (dof > 6)
    iters_null: int = 5  # null-space steps after convergence (dof > 6)
    iters_first: int = 15  # iterations from the caller's seed
    iters_table: int = 40  # iterations from each table seed
    n_table_seeds: int = 8
    table_size: int = 60_000
    table_rot_scale_m: float = 0.3  # weight of the rotation (quaternion) in the seed lookup
    table_seed: int = 7919  # not 0: callers often draw test targets with seed 0
    table_eps: float = 1.0  # approximate nearest neighbours (scipy cKDTree eps)


@nb.njit(cache=True, nogil=True)
def _chol_solve(H: np.ndarray, b: np.ndarray, L: np.ndarray, x: np.ndarray) -> None:
    """Solve ``H x = b`` for a symmetric positive definite (n, n) ``H``; ``L`` is scratch."""
    n = H.shape[0]
    for i in range(n):
        for j in range(i + 1):
            s = H[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = np.sqrt(max(s, 1e-300))
            else:
                L[i, j] = s / L[j, j]
    for i in range(n):  # forward: L y = b
        s = b[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):  # backward: L^T x = y
        s = x[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]


@nb.njit(cache=True, nogil=True)
def _lm_step(P, A, K, tip, target, q, prm, with_null, home, T, J, e, H, L, g, dq, z, x):
    """One LM step at ``q``; returns True (and no step) when ``q`` is within tolerance."""
    tol_m, tol_rad, wr, lam0, null_gain = prm[0], prm[1], prm[2], prm[3], prm[4]
    dof = A.shape[0]
    fk_jacobian(P, A, K, tip, q, T, J, True)
    pose_error(T, target, e)
    ep = np.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
    er = np.sqrt(e[3] ** 2 + e[4] ** 2 + e[5] ** 2)
    converged = ep < tol_m and er < tol_rad
    if converged and not with_null:
        return True
    lam = prm[5] * 0.5 * (ep * ep + (wr * er) ** 2) + lam0
    for i in range(dof):
        s = 0.0
        for k in range(3):
            s += J[k, i] * e[k] + wr * wr * J[k + 3, i] * e[k + 3]
        g[i] = s
        for j in range(i + 1):
            s = 0.0
            for k in range(3):
                s += J[k, i] * J[k, j] + wr * wr * J[k + 3, i] * J[k + 3, j]
            H[i, j] = s
            H[j, i] = s
    for i in range(dof):
        H[i, i] += lam
    _chol_solve(H, g, L, dq)
    if with_null:
        # z = k (home - q);  dq += z - H^-1 (J^T W J) z  (≈ its projection on the null space)
        for i in range(dof):
            z[i] = null_gain * (home[i] - q[i])
        for i in range(dof):
            s = 0.0
            for j in range(dof):
                s += H[i, j] * z[j]
            g[i] = s - lam * z[i]
        _chol_solve(H, g, L, x)
        for i in range(dof):
            dq[i] += z[i] - x[i]
    for i in range(dof):
        q[i] = q[i] + dq[i]
    return converged


@nb.njit(cache=True, nogil=True)
def _solve_one(P, A, K, tip, lo, hi, target, seed, home, prm, max_iter, n_null, q):
    """LM from ``seed``; writes the solution into ``q``; returns True when converged.

    ``prm`` = (tol_m, tol_rad, rot_weight, damping, null_gain). A redundant arm then takes up to
    ``n_null`` steps towards ``home`` in the task's null space, keeping the last converged q.
    """
    dof = A.shape[0]
    T = np.empty((4, 4))
    J = np.empty((6, dof))
    e = np.empty(6)
    H = np.empty((dof, dof))
    L = np.empty((dof, dof))
    g = np.empty(dof)
    dq = np.empty(dof)
    z = np.empty(dof)
    x = np.empty(dof)
    for i in range(dof):
        q[i] = min(hi[i], max(lo[i], seed[i]))
    converged = False
    for _ in range(max_iter + 1):
        if _lm_step(P, A, K, tip, target, q, prm, False, home, T, J, e, H, L, g, dq, z, x):
            converged = True
            break
        for i in range(dof):
            q[i] = min(hi[i], max(lo[i], q[i]))
    if not converged:
        return False
    if dof <= 6 or prm[4] <= 0.0 or n_null <= 0:
        return True
    best = q.copy()
    prev = q.copy()
    for _ in range(n_null):
        prev[:] = q
        if _lm_step(P, A, K, tip, target, q, prm, True, home, T, J, e, H, L, g, dq, z, x):
            best[:] = prev  # the error was evaluated at prev, before this step
        for i in range(dof):
            q[i] = min(hi[i], max(lo[i], q[i]))
    fk_jacobian(P, A, K, tip, q, T, J, False)
    pose_error(T, target, e)
    if (e[0] ** 2 + e[1] ** 2 + e[2] ** 2) < prm[0] ** 2 and (
        e[3] ** 2 + e[4] ** 2 + e[5] ** 2
    ) < prm[1] ** 2:
        best[:] = q
    q[:] = best
    return True


@nb.njit(cache=True, nogil=True)
def _solve_row(P, A, K, tip, lo, hi, targets, seeds, home, prm, max_iter, n_null, q_out, ok, t, q):
    """Row ``t`` of a batch: ``seeds[t, s]`` in turn until one converges; ``q`` is scratch."""
    if ok[t]:
        return
    for s in range(seeds.shape[1]):
        if _solve_one(
            P, A, K, tip, lo, hi, targets[t], seeds[t, s], home, prm, max_iter, n_null, q
        ):
            ok[t] = True
            q_out[t] = q
            return


@nb.njit(cache=True, nogil=True)
def _solve_batch(P, A, K, tip, lo, hi, targets, seeds, home, prm, max_iter, n_null, q_out, ok):
    """For rows with ``ok == False`` try ``seeds[t, s]`` in turn; (n, S, dof) seeds."""
    q = np.empty(A.shape[0])
    for t in range(targets.shape[0]):
        _solve_row(
            P, A, K, tip, lo, hi, targets, seeds, home, prm, max_iter, n_null, q_out, ok, t, q
        )


@nb.njit(cache=True, nogil=True, parallel=True)
def _solve_batch_threads(
    P, A, K, tip, lo, hi, targets, seeds, home, prm, max_iter, n_null, q_out, ok
):
    """:func:`_solve_batch` with the rows split over numba's threads (each row alone, so the
    same q and ok as one thread)."""
    for t in nb.prange(targets.shape[0]):
        q = np.empty(A.shape[0])
        _solve_row(
            P, A, K, tip, lo, hi, targets, seeds, home, prm, max_iter, n_null, q_out, ok, t, q
        )


class WristBound:
    """A necessary condition for a TCP target to be reachable (the module docstring).

    o_n, the origin of the last (revolute) joint, is ``world_T_tcp @ inv(last_T_tcp)``'s
    translation for every q. o_2, the second joint's origin, lies on a circle about the first
    joint's axis (radius ``rho2``, height ``h2`` above o_1), and |o_n - o_2| <= ``reach``: the
    sum of the link offsets between (plus prismatic travel). A solution within the solver's
    tolerances moves o_n by at most ``tol_m + tol_rad * |tcp offset|`` from where the target
    puts it: that is the margin, so a row the solver would solve is never cut.
    """

    def __init__(self, chain: SerialChain, params: IKParams):
        P = chain.parent_T_joint
        off = np.linalg.norm(P[:, :3, 3], axis=1)  # (dof,) |joint k's offset from k-1|
        travel = np.where(chain.kind == REVOLUTE, 0.0, np.maximum(-chain.lower, chain.upper))
        self.tcp_inv = np.linalg.inv(chain.last_T_tcp)
        self.o1 = P[0, :3, 3].copy()
        t1 = P[1, :3, 3] if chain.dof > 1 else np.zeros(3)
        if chain.kind[0] == REVOLUTE:  # o_2 on a circle about the first axis
            self.axis = P[0, :3, :3] @ chain.axis[0]
            a0 = float(chain.axis[0] @ t1)
            self.h2, self.rho2 = a0, float(np.linalg.norm(t1 - a0 * chain.axis[0]))
            reach = float(np.sum(off[2:]) + np.sum(travel[1:-1]))
        else:  # a sphere about o_1
            self.axis, self.h2, self.rho2 = np.array([0.0, 0.0, 1.0]), 0.0, 0.0
            reach = float(np.sum(off[1:]) + np.sum(travel[:-1]))
        lever = float(np.linalg.norm(chain.last_T_tcp[:3, 3]))
        self.limit = reach + params.tol_m + 2.0 * params.tol_rad * lever + 1e-6
        self.active = bool(chain.kind[-1] == REVOLUTE and chain.dof > 1)

    def may_reach(self, world_T_tcp: np.ndarray) -> np.ndarray:
        """(n,) bool: False where no configuration reaches the target (n, 4, 4)."""
        if not self.active:
            return np.ones(len(world_T_tcp), dtype=bool)
        v = (world_T_tcp @ self.tcp_inv)[:, :3, 3] - self.o1
        h = v @ self.axis
        rho = np.linalg.norm(v - h[:, None] * self.axis, axis=1)
        return np.hypot(rho - self.rho2, h - self.h2) <= self.limit


def _features(world_T_tcp: np.ndarray, rot_scale: float) -> np.ndarray:
    """Seed-lookup features (n, 7): position (m) and the unit quaternion scaled to metres."""
    quat = as_quat(world_T_tcp[:, :3, :3])
    return np.concatenate([world_T_tcp[:, :3, 3], rot_scale * quat], axis=1)


class IKSolver:
    """Batched IK for one serial chain (build once per process; holds a seed table)."""

    def __init__(
        self,
        chain: SerialChain,
        home: np.ndarray,
        params: IKParams | None = None,
        n_threads: int = 1,
    ):
        self.chain = chain
        self.n_threads = max(1, int(n_threads))  # numba threads per batch (rows independent)
        self.home = np.asarray(home, dtype=np.float64).copy()
        self.params = params or IKParams()
        p = self.params
        self._prm = np.array(
            [p.tol_m, p.tol_rad, p.rot_weight, p.damping, p.null_gain, p.error_damping]
        )
        self._tree: cKDTree | None = None
        self._table_q: np.ndarray | None = None
        self.bound = WristBound(chain, self.params)

    def _table(self) -> tuple[cKDTree, np.ndarray]:
        if self._tree is None or self._table_q is None:
            p, c = self.params, self.chain
            gen = np.random.default_rng(p.table_seed)
            q = gen.uniform(c.lower, c.upper, size=(p.table_size, c.dof))
            q[0] = self.home
            feats = _features(fk(c, q), p.table_rot_scale_m)
            # q and -q are the same rotation: store both signs of the quaternion
            feats_neg = feats.copy()
            feats_neg[:, 3:] *= -1.0
            self._tree = cKDTree(np.concatenate([feats, feats_neg]))
            self._table_q = np.concatenate([q, q])
        return self._tree, self._table_q

    def _batch(self, n_rows: int):  # type: ignore[no-untyped-def]
        """The batch kernel for ``n_rows`` rows: threaded when there are threads to share."""
        threads = numba_threads(n_rows, self.n_threads)
        if threads <= 1:
            return _solve_batch
        nb.set_num_threads(threads)
        return _solve_batch_threads

    def table_configs(self) -> np.ndarray:
        """The seed table's configurations: (table_size, dof) rad (built on first use)."""
        return self._table()[1][: self.params.table_size]

    def solve(
        self, world_T_tcp: np.ndarray, seed: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """IK for TCP targets.

        world_T_tcp: (n, 4, 4) float64, metres. seed: (dof,) or (n, dof) rad, default home.
        Returns q: (n, dof) float64 rad (the seed where unsolved) and ok: (n,) bool.
        """
        c, p = self.chain, self.params
        targets = np.ascontiguousarray(np.asarray(world_T_tcp, dtype=np.float64).reshape(-1, 4, 4))
        n = len(targets)
        first = self.home if seed is None else np.asarray(seed, dtype=np.float64)
        first = np.ascontiguousarray(np.broadcast_to(first, (n, c.dof))).reshape(n, 1, c.dof)
        q_out = np.array(first[:, 0], dtype=np.float64)
        if n == 0:
            return q_out, np.zeros(0, dtype=np.bool_)
        # the solver skips rows already ok: unreachable rows are marked so until the end
        cut = ~self.bound.may_reach(targets)
        ok = cut.copy()
        args = (c.parent_T_joint, c.axis, c.kind, c.last_T_tcp, c.lower, c.upper, targets)
        batch = self._batch(int(n - cut.sum()))
        batch(*args, first, self.home, self._prm, p.iters_first, p.iters_null, q_out, ok)
        todo = np.flatnonzero(~ok)
        if len(todo) and p.n_table_seeds > 0:
            tree, table_q = self._table()
            k = min(p.n_table_seeds, len(table_q))
            feats = _features(targets[todo], p.table_rot_scale_m)
            _, idx = tree.query(feats, k=k, eps=p.table_eps)
            seeds = np.ascontiguousarray(table_q[np.asarray(idx).reshape(len(todo), k)])
            sub_q, sub_ok = q_out[todo].copy(), np.zeros(len(todo), dtype=np.bool_)
            self._batch(len(todo))(
                *args[:-1],
                targets[todo],
                seeds,
                self.home,
                self._prm,
                p.iters_table,
                p.iters_null,
                sub_q,
                sub_ok,
            )
            q_out[todo], ok[todo] = sub_q, sub_ok
        ok[cut] = False
        return q_out, ok
