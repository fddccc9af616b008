"""The broad phase of the collision checks: boxes that prove, before coal, that shapes are apart.

The broad phase (object rows and large batches of robot rows in
:meth:`pipeline.robot.collision.CollisionScene.check`, every row of
:meth:`~pipeline.robot.collision.CollisionScene.check_pairs`) proves, before coal, that a row
cannot collide:

1. every geometry (and each convex part of the object) is bounded by its local AABB (coal's,
   plus any swept-sphere radius), placed by forward kinematics in numba and inflated by
   :data:`AABB_MARGIN_M` (1 mm) on every side: an oriented box that contains the shape;
2. for each active pair, the two boxes' world AABBs are compared, and where they overlap the
   15 axes of the separating-axis test look for a plane between the oriented boxes (the |R|
   terms get 1e-9, so that near-parallel edges cannot fake a separation);
3. a row all of whose pairs are separated is ``ok`` without a coal call; every other row goes
   to coal with all its pairs (object rows), or with the robot pairs whose boxes may touch
   (:func:`near_pairs`), one pooled call per geometry pair over its rows
   (``CollisionScene._near_collides``): a pair whose boxes are apart cannot collide, so the
   statuses are those of coal on every pair of every row.

It is conservative: a shape lies inside its box, so separated boxes mean separated shapes, and
the 1 mm margin is far above both the rounding of the numba kinematics against pinocchio's
(~1e-15 m) and coal's tolerances (GJK to 1e-9 m, security margin 0); the statuses are
therefore the ones coal gives on every row. A scene with a joint type it does not model
(anything but revolute, prismatic, unbounded revolute, free-flyer) sends every row to coal.

These are the kernels (numba) and their numpy front-ends; :mod:`pipeline.robot.collision` calls
them. A scene with more than one thread (the online stages: ``queries``, ``plan``) splits a
batch of at least 2 x :data:`ROWS_PER_THREAD` rows over numba's threads; each row is computed
alone, so the boxes and answers are the serial kernels' bytes.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pinocchio as pin

from pipeline.robot.threads import numba_threads

AABB_MARGIN_M = 1e-3  # broad-phase boxes are inflated by this much (metres)
ROWS_PER_THREAD = 128  # the box kernels cost ~3-5 us a row; a parallel region ~10 us


def boxes_may_touch(
    a_T_box: np.ndarray,
    half_a: np.ndarray,
    b_T_box: np.ndarray,
    half_b: np.ndarray,
    ia: np.ndarray,
    ib: np.ndarray,
    pairs: np.ndarray,
    margin_m: float = AABB_MARGIN_M,
) -> np.ndarray:
    """The broad phase of the module docstring on given boxes (any one frame, metres).

    a_T_box: (m_a, g_a, 4, 4) box centres, half_a: (g_a, 3) half extents; b likewise; row r
    pairs set ``ia[r]`` of a with set ``ib[r]`` of b, (n,) int; pairs: (k, 2) [box of a, box
    of b]. Returns (n,) bool: False where every pair is provably apart (boxes inflated by
    ``margin_m``, AABBs then the separating-axis test), True where some pair may touch.

    With a negative ``margin_m`` (boxes shrunk) True means that some pair surely overlaps: the
    shrunk boxes have no separating axis, so the boxes themselves overlap by at least
    ``-margin_m`` (a penetration coal cannot miss).
    """
    boxes = []
    for T, half in ((a_T_box, half_a), (b_T_box, half_b)):
        R, p, h = T[..., :3, :3], T[..., :3, 3], np.maximum(np.asarray(half) + margin_m, 0.0)
        extent = np.einsum("ngij,gj->ngi", np.abs(R), h)
        out = np.empty((*T.shape[:2], 6, 3))
        out[:, :, 0], out[:, :, 1], out[:, :, 2] = p - extent, p + extent, p
        out[:, :, 3:6] = np.swapaxes(R, -1, -2)
        boxes.append((out, h))
    (box_a, h_a), (box_b, h_b) = boxes
    order = np.argsort(pairs[:, 1], kind="stable")
    return any_overlap(box_a, box_b, ia, ib, np.ascontiguousarray(pairs[order]), h_a, h_b)


def local_boxes(geom: pin.GeometryModel) -> np.ndarray:
    """(g, 2, 3): each geometry's AABB in its own frame (coal's, plus any swept sphere)."""
    out = np.zeros((len(geom.geometryObjects), 2, 3))
    for k, go in enumerate(geom.geometryObjects):
        shape = go.geometry.clone()
        shape.computeLocalAABB()
        swept = getattr(shape, "getSweptSphereRadius", None)  # BVH models have none
        r = float(swept()) if swept is not None else 0.0
        out[k] = np.array(shape.aabb_local.min_) - r, np.array(shape.aabb_local.max_) + r
    return out


def joint_kind(joint: pin.JointModel) -> tuple[int, np.ndarray] | None:
    """(kind, unit axis) of a joint for :func:`geometry_boxes`: 1 revolute, 2 prismatic,
    3 free-flyer, 4 unbounded revolute (q = cos, sin); None for other joint types."""
    name = joint.shortname()
    for kind, prefix in ((1, "JointModelR"), (2, "JointModelP"), (4, "JointModelRUB")):
        if name in (f"{prefix}X", f"{prefix}Y", f"{prefix}Z"):
            return kind, np.eye(3)[ord(name[-1]) - ord("X")]
    unaligned = {
        "JointModelRevoluteUnaligned": 1,
        "JointModelPrismaticUnaligned": 2,
        "JointModelRevoluteUnboundedUnaligned": 4,
    }
    if name in unaligned:
        axis = np.asarray(joint.extract().axis, dtype=np.float64)
        return unaligned[name], axis / np.linalg.norm(axis)
    if name == "JointModelFreeFlyer":
        return 3, np.zeros(3)
    return None


@nb.njit(cache=True, nogil=True)
def _boxes_apart(ca, Ua, ha, cb, Ub, hb, R, A, t) -> bool:  # noqa: ANN001
    """Whether two oriented boxes (centre (3,), axes as rows (3, 3), half extents (3,)) are
    disjoint: a separating axis among the 15 of the SAT (Gottschalk et al.); the |R| terms get
    1e-9 so that near-parallel edge axes cannot fake a separation. R, A: (3, 3) and t: (3,)
    scratch arrays."""
    for i in range(3):  # R: b's axes in a's frame; t: b's centre in a's frame
        t[i] = Ua[i, 0] * (cb[0] - ca[0]) + Ua[i, 1] * (cb[1] - ca[1]) + Ua[i, 2] * (cb[2] - ca[2])
        for j in range(3):
            R[i, j] = Ua[i, 0] * Ub[j, 0] + Ua[i, 1] * Ub[j, 1] + Ua[i, 2] * Ub[j, 2]
            A[i, j] = abs(R[i, j]) + 1e-9
    for i in range(3):
        if abs(t[i]) > ha[i] + hb[0] * A[i, 0] + hb[1] * A[i, 1] + hb[2] * A[i, 2]:
            return True
    for j in range(3):
        proj = t[0] * R[0, j] + t[1] * R[1, j] + t[2] * R[2, j]
        if abs(proj) > hb[j] + ha[0] * A[0, j] + ha[1] * A[1, j] + ha[2] * A[2, j]:
            return True
    for i in range(3):
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            ra = ha[i1] * A[i2, j] + ha[i2] * A[i1, j]
            rb = hb[j1] * A[i, j2] + hb[j2] * A[i, j1]
            if abs(t[i2] * R[i1, j] - t[i1] * R[i2, j]) > ra + rb:
                return True
    return False


@nb.njit(cache=True, nogil=True)
def _union(box_a, pairs):  # noqa: ANN001, ANN202
    """(m, 2, 3): per configuration of a, the AABB of its boxes that appear in ``pairs``."""
    m = box_a.shape[0]
    a_ids = np.unique(pairs[:, 0])
    union = np.empty((m, 2, 3))
    union[:, 0], union[:, 1] = np.inf, -np.inf
    for c in range(m):
        for p in a_ids:
            for d in range(3):
                union[c, 0, d] = min(union[c, 0, d], box_a[c, p, 0, d])
                union[c, 1, d] = max(union[c, 1, d], box_a[c, p, 1, d])
    return union


@nb.njit(cache=True, nogil=True)
def _overlap_rows(lo, hi, box_a, box_b, ia, ib, pairs, half_a, half_b, mask, union):  # noqa: ANN001
    """Rows lo..hi-1 of :func:`_overlaps`."""
    k = pairs.shape[0]
    every = mask.shape[1] > 1
    Rs, As, ts = np.empty((3, 3)), np.empty((3, 3)), np.empty(3)
    for r in range(lo, hi):
        A, B = box_a[ia[r]], box_b[ib[r]]
        lo_u, hi_u = union[ia[r], 0], union[ia[r], 1]
        last, near_union = -1, False
        for t in range(k):
            p, q = pairs[t, 0], pairs[t, 1]
            if q != last:
                last = q
                near_union = True
                for d in range(3):
                    if B[q, 0, d] > hi_u[d] or lo_u[d] > B[q, 1, d]:
                        near_union = False
            if not near_union:
                continue
            apart = False
            for d in range(3):
                if A[p, 0, d] > B[q, 1, d] or B[q, 0, d] > A[p, 1, d]:
                    apart = True
            if apart:
                continue
            if not _boxes_apart(
                A[p, 2], A[p, 3:6], half_a[p], B[q, 2], B[q, 3:6], half_b[q], Rs, As, ts
            ):
                if every:
                    mask[r, t] = True
                else:
                    mask[r, 0] = True
                    break


@nb.njit(cache=True, nogil=True)
def _overlaps(box_a, box_b, ia, ib, pairs, half_a, half_b, mask):  # noqa: ANN001, ANN202
    """The kernel of :func:`any_overlap` and :func:`near_pairs`: sets ``mask[r, t]`` where
    pair t may overlap in row r (mask (n, k) bool), or only ``mask[r, 0]`` at the first such
    pair of row r (mask (n, 1)). Returns mask."""
    union = _union(box_a, pairs)
    _overlap_rows(0, ia.shape[0], box_a, box_b, ia, ib, pairs, half_a, half_b, mask, union)
    return mask


@nb.njit(cache=True, nogil=True, parallel=True)
def _overlaps_threads(box_a, box_b, ia, ib, pairs, half_a, half_b, mask, chunks):  # noqa: ANN001, ANN202
    """:func:`_overlaps` with the rows in ``chunks`` blocks over numba's threads (each row
    alone: the same mask)."""
    union = _union(box_a, pairs)
    n = ia.shape[0]
    step = (n + chunks - 1) // chunks
    for c in nb.prange(chunks):
        lo, hi = c * step, min(n, (c + 1) * step)
        _overlap_rows(lo, hi, box_a, box_b, ia, ib, pairs, half_a, half_b, mask, union)
    return mask


def _overlap_kernel(box_a, box_b, ia, ib, pairs, half_a, half_b, mask, threads):  # noqa: ANN001, ANN202
    if threads > 1:
        nb.set_num_threads(threads)
        return _overlaps_threads(box_a, box_b, ia, ib, pairs, half_a, half_b, mask, threads)
    return _overlaps(box_a, box_b, ia, ib, pairs, half_a, half_b, mask)


def any_overlap(
    box_a: np.ndarray,
    box_b: np.ndarray,
    ia: np.ndarray,
    ib: np.ndarray,
    pairs: np.ndarray,
    half_a: np.ndarray,
    half_b: np.ndarray,
    threads: int = 1,
) -> np.ndarray:
    """(n,) bool: for row r, some pair (p, q) of ``pairs`` (k, 2), sorted by q, whose boxes of
    configurations ``ia[r]`` of ``box_a`` and ``ib[r]`` of ``box_b`` may overlap: their world
    AABBs overlap and no separating axis of the two oriented boxes is found. A geometry q whose
    AABB misses the union of the row's A boxes is skipped with all its pairs.

    box_a, box_b: (m, g, 6, 3) per configuration and geometry, as
    :meth:`CollisionScene.world_boxes` returns; half_a, half_b: (g, 3) their oriented boxes'
    half extents. threads: numba threads over the rows (:func:`threads_for`); the same answer.
    """
    mask = np.zeros((len(ia), 1), dtype=bool)
    return _overlap_kernel(box_a, box_b, ia, ib, pairs, half_a, half_b, mask, threads)[:, 0]


def near_pairs(
    box_a: np.ndarray,
    box_b: np.ndarray,
    ia: np.ndarray,
    ib: np.ndarray,
    pairs: np.ndarray,
    half_a: np.ndarray,
    half_b: np.ndarray,
    threads: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """Every (row, pair) of :func:`any_overlap` that may overlap, not only the first per row:
    (rows (m,), pair indices into ``pairs`` (m,)), by row then pair. Arguments as there."""
    mask = np.zeros((len(ia), len(pairs)), dtype=bool)  # near rows only: (n, k) bytes
    found = _overlap_kernel(box_a, box_b, ia, ib, pairs, half_a, half_b, mask, threads)
    rows, which = np.nonzero(found)
    return rows.astype(np.int64), which.astype(np.int64)


@nb.njit(cache=True, nogil=True)
def _mul4(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out = a @ b`` for rigid transforms (4, 4) (last row 0, 0, 0, 1)."""
    for i in range(3):
        for j in range(4):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]
        out[i, 3] += a[i, 3]
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@nb.njit(cache=True, nogil=True)
def geometry_boxes(Q: np.ndarray, tree: tuple, geoms: tuple, margin: float) -> np.ndarray:
    """(n, g, 6, 3) broad-phase bounds (see :meth:`CollisionScene.world_boxes`) of geometries
    ``geoms`` = (joints (g,), placements (g, 4, 4), local AABBs (g, 2, 3)), for configurations
    Q (n, nq) of a tree of joints ``tree`` = (parents (J,), kinds (J,) (0 fixed, 1 revolute,
    2 prismatic, 3 free-flyer, 4 unbounded revolute with q = (cos, sin)), unit axes (J, 3),
    joint placements (J, 4, 4), first q index (J,))."""
    out = np.empty((Q.shape[0], geoms[0].shape[0], 6, 3))
    _box_rows(0, Q.shape[0], Q, tree, geoms, margin, out)
    return out


@nb.njit(cache=True, nogil=True, parallel=True)
def geometry_boxes_threads(
    Q: np.ndarray, tree: tuple, geoms: tuple, margin: float, chunks: int
) -> np.ndarray:
    """:func:`geometry_boxes` with the rows in ``chunks`` blocks over numba's threads (each row
    alone: the same boxes)."""
    n = Q.shape[0]
    out = np.empty((n, geoms[0].shape[0], 6, 3))
    step = (n + chunks - 1) // chunks
    for c in nb.prange(chunks):
        _box_rows(c * step, min(n, (c + 1) * step), Q, tree, geoms, margin, out)
    return out


@nb.njit(cache=True, nogil=True)
def _box_rows(
    lo: int, hi: int, Q: np.ndarray, tree: tuple, geoms: tuple, margin: float, out: np.ndarray
) -> None:
    """Rows lo..hi-1 of :func:`geometry_boxes` into ``out``."""
    parents, kinds, axes, joint_placement, idx_q = tree
    geom_joint, geom_placement, local = geoms
    J, g = parents.shape[0], geom_joint.shape[0]
    oMi = np.zeros((J, 4, 4))
    M, W, T = np.zeros((4, 4)), np.zeros((4, 4)), np.zeros((4, 4))
    for r in range(lo, hi):
        for d in range(4):
            oMi[0, d, d] = 1.0
        for j in range(1, J):
            M[:] = 0.0
            for d in range(4):
                M[d, d] = 1.0
            i, kind = idx_q[j], kinds[j]
            if kind == 1 or kind == 4:  # Rodrigues: I + sin K + (1 - cos) K^2
                x, y, z = axes[j, 0], axes[j, 1], axes[j, 2]
                if kind == 1:
                    c, s = np.cos(Q[r, i]), np.sin(Q[r, i])
                else:  # q = (cos, sin)
                    h = np.sqrt(Q[r, i] ** 2 + Q[r, i + 1] ** 2)
                    c, s = Q[r, i] / h, Q[r, i + 1] / h
                v = 1.0 - c
                M[0, 0], M[0, 1], M[0, 2] = c + x * x * v, x * y * v - z * s, x * z * v + y * s
                M[1, 0], M[1, 1], M[1, 2] = y * x * v + z * s, c + y * y * v, y * z * v - x * s
                M[2, 0], M[2, 1], M[2, 2] = z * x * v - y * s, z * y * v + x * s, c + z * z * v
            elif kind == 2:
                for d in range(3):
                    M[d, 3] = Q[r, i] * axes[j, d]
            elif kind == 3:  # xyz, quaternion xyzw
                w = np.sqrt(
                    Q[r, i + 3] ** 2 + Q[r, i + 4] ** 2 + Q[r, i + 5] ** 2 + Q[r, i + 6] ** 2
                )
                qx, qy, qz, qw = Q[r, i + 3] / w, Q[r, i + 4] / w, Q[r, i + 5] / w, Q[r, i + 6] / w
                M[0, 0], M[0, 1] = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw)
                M[0, 2], M[1, 0] = 2 * (qx * qz + qy * qw), 2 * (qx * qy + qz * qw)
                M[1, 1], M[1, 2] = 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)
                M[2, 0], M[2, 1] = 2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw)
                M[2, 2] = 1 - 2 * (qx * qx + qy * qy)
                M[0, 3], M[1, 3], M[2, 3] = Q[r, i], Q[r, i + 1], Q[r, i + 2]
            _mul4(oMi[parents[j]], joint_placement[j], W)
            _mul4(W, M, oMi[j])
        for k in range(g):
            _mul4(oMi[geom_joint[k]], geom_placement[k], T)
            for d in range(3):
                c = T[d, 3]
                e = 0.0
                for t in range(3):
                    c += T[d, t] * (local[k, 0, t] + local[k, 1, t]) / 2.0
                    e += abs(T[d, t]) * ((local[k, 1, t] - local[k, 0, t]) / 2.0 + margin)
                out[r, k, 0, d], out[r, k, 1, d], out[r, k, 2, d] = c - e, c + e, c
                for t in range(3):
                    out[r, k, 3 + t, d] = T[d, t]


def boxes(Q: np.ndarray, tree: tuple, geoms: tuple, margin: float, threads: int = 1) -> np.ndarray:
    """:func:`geometry_boxes`, over ``threads`` numba threads (:func:`threads_for`) when more
    than one: the same boxes."""
    if threads > 1:
        nb.set_num_threads(threads)
        return geometry_boxes_threads(Q, tree, geoms, margin, threads)
    return geometry_boxes(Q, tree, geoms, margin)


def threads_for(n_rows: int, n_threads: int) -> int:
    """Numba threads for a broad-phase kernel over ``n_rows`` rows: at most ``n_threads`` and
    numba's, one per :data:`ROWS_PER_THREAD` rows (1: the calling thread)."""
    return numba_threads(n_rows, n_threads, ROWS_PER_THREAD)
