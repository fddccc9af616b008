"""A segment's conservative sphere proxy: compiled checks with lazy FK and early exit (pure).

:class:`SegmentProxy` holds, for one motion segment (its moving arms; every other joint, the
jaws and a resting object fixed at the segment's start), every shape the exact check
(:meth:`pipeline.robot.robot.Robot.check`) tests that can move:

* moving shapes: the moving arms' links, their grippers' boxes (fingers at the segment's jaw
  width) and a held object's convex parts, as spheres (:mod:`pipeline.motion.spheres`) in the
  frame of the moving joint that carries them;
* fixed shapes: the body, an idle arm with its gripper, a resting object (or one held by the
  idle arm), as spheres in the world;
* the environment: the table and the scene's obstacles in closed form (boxes, cylinders) or
  as triangles (meshes: coal checks their surface too);
* the pairs: exactly the robot's collision pairs (self, table, arm, object; the disabled and
  adjacent pairs left out as the exact check leaves them) with at least one moving side.

Spheres contain the shapes, so spheres apart ⇒ shapes apart: :meth:`SegmentProxy.free` says
True only where the exact check says 'ok' (never a false free; where it says False, ask coal),
given that the shapes that do not move are apart at the segment's start (pairs of them are
left out; the planner checks the start with coal first).
The kernels compute forward kinematics joint by joint, test each joint's pairs as soon as both
sides are placed (bounding sphere first, then the spheres) and stop at the first pair that may
touch. :meth:`SegmentProxy.clearance` gives a lower bound of the distance per pair
(sphere distance), and :meth:`SegmentProxy.exact_distance` coal's distance of chosen pairs.
"""

from __future__ import annotations

import functools
import weakref
from dataclasses import dataclass
from typing import Any

import coal
import numba as nb
import numpy as np
import pinocchio as pin

from pipeline.motion.spheres import shape_spheres
from pipeline.robot.chain import _matmul4, _motion
from pipeline.robot.gjk import GJK_TOLERANCE
from pipeline.robot.robot import Robot

MM, MF, ENV = 0, 1, 2  # pair kinds: moving-moving, moving-fixed, moving-environment
BOX, CYLINDER, MESH, CAPSULE, SPHERE = 0, 1, 2, 3, 4
_PRIMITIVES = (coal.Box, coal.Cylinder, coal.Capsule, coal.Sphere)
FREE_EPS_M = 1e-7  # spheres closer than this count as touching


class SegmentProxy:
    """The proxy of one segment; ``x``: the moving arms' joints (d,) rad in segment arm order.

    robot: with the object registered; arms: the moving arms; q_start: (nq,) rad the fixed
    joints; check_kw: the exact check's keyword arguments (jaw_m, obj, held_by, tcp_T_obj,
    object_vs_table or world_T_obj).
    """

    def __init__(
        self, robot: Robot, arms: tuple[str, ...], q_start: np.ndarray, check_kw: dict
    ) -> None:
        scene = robot.scene
        obj = check_kw.get("obj")
        held_by = check_kw.get("held_by")
        pose = None
        if obj is not None:
            pose = (held_by, check_kw["tcp_T_obj"]) if held_by else None
            pose = pose or ("world", check_kw["world_T_obj"])
        moving: dict[int, int] = {}  # robot joint id -> index into x: the arms' chains
        P: list[np.ndarray] = []
        A: list[np.ndarray] = []
        K: list[int] = []
        parent: list[int] = []
        for a in arms:
            arm = robot.arm(a)
            c = arm.chain
            for k, jid in enumerate(arm.joint_ids):
                moving[int(jid)] = len(P)
                P.append(c.parent_T_joint[k])
                A.append(c.axis[k])
                K.append(c.kind[k])
                parent.append(len(P) - 2 if k else -1)
        self.P = np.ascontiguousarray(P, dtype=np.float64).reshape(-1, 4, 4)
        self.A = np.ascontiguousarray(A, dtype=np.float64).reshape(-1, 3)
        self.K = np.asarray(K, dtype=np.int64)
        self.parent = np.asarray(parent, dtype=np.int64)
        Q0 = scene.extended_q(np.asarray(q_start)[None], check_kw.get("jaw_m"), pose)[0]
        shapes, env = _shapes(scene, moving, Q0, obj, None if pose is None else pose[0])
        mode = None if pose is None else pose[0]
        vs_table = bool(check_kw.get("object_vs_table", True))
        key = (tuple(arms), obj, mode, vs_table)
        cache = _STRUCTURE.setdefault(scene, {})
        if key not in cache:
            pairs = _pairs(scene, obj, mode, vs_table)
            cache[key] = _structure(shapes, env, pairs, len(self.K))
        st = cache[key]
        self.keys, self.m_joint = st.keys, st.m_joint
        self.p_kind, self.p_a, self.p_b = st.p_kind, st.p_a, st.p_b
        self.p_start, self.g_start, self.n_pairs = st.p_start, st.g_start, len(st.p_kind)
        self.shapes = shapes
        mkeys, fkeys, ekeys = st.keys[MM], st.keys[MF], st.keys[ENV]
        self.m_bc, self.m_br, self.m_s, self.ms_c, self.ms_r = _sphere_sets(
            [shapes[k] for k in mkeys]
        )
        self.f_bc, self.f_br, self.f_s, self.fs_c, self.fs_r = _sphere_sets(
            [shapes[k] for k in fkeys]
        )
        self.e_kind, self.e_T, self.e_h, self.e_t, self.tri, self.e_bc, self.e_br = _environment(
            [shapes[k] for k in ekeys]
        )
        self._fixed_tf: dict[tuple[str, int], coal.Transform3s] = {}
        self._chains: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # _pair_chains

    # ------------------------------------------------------------------ checks
    def _args(self) -> tuple:
        return (
            self.P, self.A, self.K, self.parent, self.g_start, self.p_start,
            self.p_kind, self.p_a, self.p_b,
            self.m_joint, self.m_bc, self.m_br, self.m_s, self.ms_c, self.ms_r,
            self.f_bc, self.f_br, self.f_s, self.fs_c, self.fs_r,
            self.e_kind, self.e_T, self.e_h, self.e_t, self.tri, self.e_bc, self.e_br,
        )  # fmt: skip

    def free(self, x: np.ndarray, skip: np.ndarray | None = None) -> np.ndarray:
        """(n,) bool for states x (n, d): True ⇒ the exact check says 'ok' (on every pair but
        those of ``skip`` (pairs,) bool, which the caller decides otherwise)."""
        X = np.ascontiguousarray(np.asarray(x, dtype=np.float64).reshape(-1, len(self.K)))
        out = np.empty(len(X), dtype=np.bool_)
        none = np.empty(0, dtype=np.bool_) if skip is None else skip
        _batch(X, FREE_EPS_M, np.empty((len(X), 0)), out, self._args(), none)
        return out

    def hard_pairs(self, x: np.ndarray, limit: int = 8) -> tuple[np.ndarray, list]:
        """The robot's own shape pairs whose spheres touch at every state of x (k, d) (the
        segment's start and goal: two links a joint or two apart, or a forearm and its palm,
        held close by their joints wherever the arm goes): the proxy cannot clear them near
        there, and would send every state to the whole-robot check for them. Returns (pairs,)
        bool over the proxy's pairs and their scene geometry indices [(i, j)], at most
        ``limit`` (empty: none). A pair that touches at one end only is left to the proxy: it
        is near for a stretch, not for the whole motion."""
        lb = self.clearance(np.asarray(x, dtype=np.float64).reshape(-1, len(self.K)), np.inf)
        mask = np.zeros(self.n_pairs, dtype=np.bool_)
        out: list[tuple[int, int]] = []
        for p in np.flatnonzero((lb <= FREE_EPS_M).all(axis=0) & (self.p_kind != ENV)):
            a, b = self.keys[MM][self.p_a[p]], self.keys[int(self.p_kind[p])][self.p_b[p]]
            if a[0] == "g" and b[0] == "g" and len(out) < limit:
                mask[p] = True
                out.append((int(a[1]), int(b[1])))
        return mask, out

    def scan(
        self,
        x: np.ndarray,
        order: np.ndarray,
        start: int,
        want: int,
        skip: np.ndarray | None = None,
    ) -> tuple[np.ndarray, int]:
        """The next (at most ``want``) states of x (n, d), taken in ``order`` from position
        ``start`` on, that the proxy does not prove free, and the position after the last
        state looked at: the proxy stops as soon as it has found ``want`` of them. ``skip``
        (pairs,) bool: pairs it leaves out, which the caller checks (:meth:`hard_pairs`)."""
        found = np.empty(want, dtype=np.int64)
        none = np.empty(0, dtype=np.bool_) if skip is None else skip
        n, nxt = _scan(x, order, start, found, FREE_EPS_M, self._args(), none)
        return found[:n], int(nxt)

    def clearance(self, x: np.ndarray, fine_below_m: float) -> np.ndarray:
        """(n, pairs) lower bounds (m) of each pair's distance at states x (n, d): the sphere
        distance where the bounding spheres are closer than ``fine_below_m``, else theirs."""
        X = np.ascontiguousarray(np.asarray(x, dtype=np.float64).reshape(-1, len(self.K)))
        out = np.empty((len(X), self.n_pairs))
        none = np.empty(0, dtype=np.bool_)
        _batch(X, fine_below_m, out, np.empty(len(X), dtype=np.bool_), self._args(), none)
        return out

    def joint_frames(self, x: np.ndarray) -> np.ndarray:
        """(M, 4, 4) world frames of the moving joints at state x (d,)."""
        T = np.empty((len(self.K), 4, 4))
        _fk_all(np.ascontiguousarray(x, dtype=np.float64), self.P, self.A, self.K, self.parent, T)
        return T

    def exact_distance(self, x: np.ndarray, pairs: np.ndarray) -> np.ndarray:
        """(k,) coal's distance (m, <= 0 when touching) of the pairs (indices) at state x."""
        T = self.joint_frames(x)
        req, res = self._dist_req
        out = np.empty(len(pairs))
        placed: dict[tuple[str, int], object] = {}
        for n, p in enumerate(pairs):
            a = self.keys[MM][self.p_a[p]]
            b = self.keys[int(self.p_kind[p])][self.p_b[p]]
            res.clear()
            out[n] = coal.distance(
                self.shapes[a][0], self._placed(a, T, placed), self.shapes[b][0],
                self._placed(b, T, placed), req, res,
            )  # fmt: skip
        return out

    @functools.cached_property
    def _dist_req(self) -> tuple[coal.DistanceRequest, coal.DistanceResult]:
        req = coal.DistanceRequest()
        req.gjk_tolerance = GJK_TOLERANCE
        return req, coal.DistanceResult()

    def _placed(self, key: tuple[str, int], T: np.ndarray, cache: dict) -> coal.Transform3s:
        """The shape's world placement at joint frames T (fixed ones built once)."""
        tf = cache.get(key) or self._fixed_tf.get(key)
        if tf is None:
            _, m, place = self.shapes[key]
            W = place if m < 0 else T[m] @ place
            tf = coal.Transform3s(W[:3, :3].copy(), W[:3, 3].copy())
            (cache if m >= 0 else self._fixed_tf)[key] = tf
        return tf


def _shapes(scene, moving: dict[int, int], Q0: np.ndarray, obj: str | None, mode: str | None):  # noqa: ANN001, ANN202
    """Each shape by key: (coal shape, carrying moving joint m or -1, placement in joint m's
    frame or in the world), for every geometry of the scene at Q0 and the object's parts on
    the joint of ``mode``; and the indices of the environment's (table, obstacles)."""
    model, geom = scene.model, scene.geom
    data, gdata = model.createData(), pin.GeometryData(geom)
    pin.forwardKinematics(model, data, Q0)
    pin.updateGeometryPlacements(model, data, geom, gdata)
    oMi = [data.oMi[j].homogeneous for j in range(model.njoints)]
    inv = {jid: np.linalg.inv(oMi[jid]) for jid in moving}

    def carrier(joint: int) -> int:
        """The robot joint id of the moving joint carrying a body of ``joint``, or -1."""
        while joint != 0:
            if joint in moving:
                return joint
            joint = int(model.parents[joint])
        return -1

    shapes: dict[tuple[str, int], tuple[coal.CollisionGeometry, int, np.ndarray]] = {}
    env: set[int] = set()
    for i, (go, info) in enumerate(zip(geom.geometryObjects, scene.info, strict=True)):
        oMg = gdata.oMg[i].homogeneous
        if info.owner in ("table", "obstacle"):
            env.add(i)
            shapes[("g", i)] = (go.geometry, -1, oMg)
            continue
        j = carrier(int(go.parentJoint))
        shapes[("g", i)] = (
            (go.geometry, -1, oMg) if j < 0 else (go.geometry, moving[j], inv[j] @ oMg)
        )
    if obj is not None and mode is not None:
        joint = scene._object_joint[mode]
        j, wTo = carrier(joint), oMi[joint]
        m, place = (-1, wTo) if j < 0 else (moving[j], inv[j] @ wTo)
        for k, part in enumerate(scene._object_parts[obj]):
            shapes[("o", k)] = (part, m, place)
    return shapes, env


@dataclass(frozen=True)
class _Structure:
    """Which shapes move and which pairs a segment's proxy tests, in kernel order: the same
    for every segment with the same moving arms and object mode (cached per scene)."""

    keys: dict[int, list[tuple[str, int]]]  # MM: moving shapes, MF: fixed, ENV: environment
    m_joint: np.ndarray  # (moving shapes,) the moving joint carrying each
    p_kind: np.ndarray  # (pairs,) MM | MF | ENV
    p_a: np.ndarray  # (pairs,) the moving side (index into keys[MM])
    p_b: np.ndarray  # (pairs,) the other side (index into keys[p_kind])
    p_start: np.ndarray  # (joints + 1,) pairs tested once joint m is placed: p_start[m]:...
    g_start: np.ndarray  # (joints + 1,) moving shapes carried by joint m


_STRUCTURE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _pairs(scene, obj: str | None, mode: str | None, vs_table: bool) -> list:  # noqa: ANN001
    """The exact check's pairs (self, arm, table; the object's on joint ``mode``), by key."""
    pairs: list[tuple[tuple[str, int], tuple[str, int]]] = []
    for cat in ("self", "arm", "table"):
        pairs += [(("g", i), ("g", j)) for i, j in scene._pair_sets[cat]]
    if obj is not None:
        for i, info in enumerate(scene.info):
            if info.owner == "table" and not (vs_table and mode != "world"):
                continue
            if info.link == scene.gripper_link.get(mode):
                continue
            pairs += [(("o", k), ("g", i)) for k in range(len(scene._object_parts[obj]))]
    return pairs


def _structure(shapes: dict, env: set[int], pairs: list, n_joints: int) -> _Structure:
    """The pairs with a moving side, moving side first, sorted by the joint that places
    both sides; fixed shapes tested in closed form (table, obstacles, fixed primitives)."""
    mov = {k: v[1] >= 0 for k, v in shapes.items()}
    envk = {
        k: not mov[k] and ((k[0] == "g" and k[1] in env) or isinstance(v[0], _PRIMITIVES))
        for k, v in shapes.items()
    }
    keep = []
    for a, b in pairs:
        if envk[a]:
            a, b = b, a
        if not mov[a] and not envk[b] and mov[b]:
            a, b = b, a
        if mov[a]:  # fixed-fixed pairs do not change along the segment
            keep.append((a, b))
    mkeys = sorted({k for p in keep for k in p if mov[k]}, key=lambda k: (shapes[k][1], k))
    fkeys = sorted({b for _, b in keep if not mov[b] and not envk[b]})
    ekeys = sorted({b for _, b in keep if envk[b]})
    mi = {k: n for n, k in enumerate(mkeys)}
    fi = {k: n for n, k in enumerate(fkeys)}
    ei = {k: n for n, k in enumerate(ekeys)}
    rows = []
    for a, b in keep:
        if envk[b]:
            rows.append((shapes[a][1], ENV, mi[a], ei[b]))
        elif mov[b]:
            rows.append((max(shapes[a][1], shapes[b][1]), MM, mi[a], mi[b]))
        else:
            rows.append((shapes[a][1], MF, mi[a], fi[b]))
    rows.sort()
    arr = np.array(rows, dtype=np.int64).reshape(-1, 4)
    m_joint = np.array([shapes[k][1] for k in mkeys], dtype=np.int64)
    return _Structure(
        keys={MM: mkeys, MF: fkeys, ENV: ekeys},
        m_joint=m_joint,
        p_kind=arr[:, 1].copy(),
        p_a=arr[:, 2].copy(),
        p_b=arr[:, 3].copy(),
        p_start=np.searchsorted(arr[:, 0], np.arange(n_joints + 1)).astype(np.int64),
        g_start=np.searchsorted(m_joint, np.arange(n_joints + 1)).astype(np.int64),
    )


def _sphere_sets(items: list) -> tuple[np.ndarray, ...]:
    """Per shape its bounding sphere (in its placement frame) and its spheres' range; all
    spheres stacked (placed: local shapes in their joint frame, fixed ones in the world)."""
    bc, br, start, cs, rs = [], [], [0], [], []
    for shape, _, place in items:
        c, r = shape_spheres(shape)
        c = c @ place[:3, :3].T + place[:3, 3]
        lo, hi = (c - r[:, None]).min(axis=0), (c + r[:, None]).max(axis=0)
        centre = (lo + hi) / 2.0
        bc.append(centre)
        br.append(float(np.max(np.linalg.norm(c - centre, axis=1) + r)))
        cs.append(c)
        rs.append(r)
        start.append(start[-1] + len(r))
    return (
        np.ascontiguousarray(bc, dtype=np.float64).reshape(-1, 3),
        np.asarray(br, dtype=np.float64),
        np.asarray(start, dtype=np.int64),
        np.ascontiguousarray(np.concatenate(cs) if cs else np.zeros((0, 3))),
        np.concatenate(rs) if rs else np.zeros(0),
    )


def _environment(items: list) -> tuple[np.ndarray, ...]:
    """The table and obstacles: kind, env_T_world, half extents (box) or (radius, half length,
    0) (cylinder), triangle ranges into world triangles (meshes), bounding spheres."""
    kind: list[int] = []
    Tinv: list[np.ndarray] = []
    half: list[Any] = []
    start, tris, bc, br = [0], [], [], []
    for shape, _, W in items:
        Tinv.append(np.linalg.inv(W))
        n_tri = 0
        if isinstance(shape, coal.Box):
            kind.append(BOX)
            h = np.asarray(shape.halfSide, dtype=np.float64)
            half.append(h)
            bc.append(W[:3, 3])
            br.append(float(np.linalg.norm(h)))
        elif isinstance(shape, (coal.Cylinder, coal.Capsule)):
            cap = isinstance(shape, coal.Capsule)
            kind.append(CAPSULE if cap else CYLINDER)
            half.append([shape.radius, shape.halfLength, 0.0])
            bc.append(W[:3, 3])
            br.append(
                float(
                    shape.radius + shape.halfLength
                    if cap
                    else np.hypot(shape.radius, shape.halfLength)
                )
            )
        elif isinstance(shape, coal.Sphere):
            kind.append(SPHERE)
            half.append([shape.radius, 0.0, 0.0])
            bc.append(W[:3, 3])
            br.append(float(shape.radius))
        else:  # a mesh: its triangles in the world
            kind.append(MESH)
            half.append([0.0, 0.0, 0.0])
            V = np.asarray(shape.vertices(), dtype=np.float64).reshape(-1, 3)
            F = np.array(
                [[t[0], t[1], t[2]] for t in (shape.tri_indices(k) for k in range(shape.num_tris))],
                dtype=np.int64,
            )
            Vw = V @ W[:3, :3].T + W[:3, 3]
            tris.append(Vw[F])
            n_tri = len(F)
            c = (Vw.min(axis=0) + Vw.max(axis=0)) / 2.0
            bc.append(c)
            br.append(float(np.linalg.norm(Vw - c, axis=1).max()))
        start.append(start[-1] + n_tri)
    return (
        np.asarray(kind, dtype=np.int64),
        np.ascontiguousarray(Tinv, dtype=np.float64).reshape(-1, 4, 4),
        np.ascontiguousarray(half, dtype=np.float64).reshape(-1, 3),
        np.asarray(start, dtype=np.int64),
        np.ascontiguousarray(np.concatenate(tris) if tris else np.zeros((0, 3, 3))),
        np.ascontiguousarray(bc, dtype=np.float64).reshape(-1, 3),
        np.asarray(br, dtype=np.float64),
    )


# ---------------------------------------------------------------------- kernels
# ---------------------------------------------------------------------- kernels
# One flat loop per state: helpers take scalars only (an array passed to a compiled call
# costs reference counting; with ~30 arrays per pair that was 80 us a state, now ~1 us).
@nb.njit(cache=True, nogil=True)
def _fk_all(x, P, A, K, parent, T):  # noqa: ANN001, ANN202
    tmp, tmp2 = np.empty((4, 4)), np.empty((4, 4))
    for m in range(len(K)):
        _fk_joint(m, x, P, A, K, parent, T, tmp, tmp2)


@nb.njit(cache=True, nogil=True)
def _fk_joint(m, x, P, A, K, parent, T, tmp, tmp2):  # noqa: ANN001, ANN202
    _motion(K[m], A[m], x[m], tmp)
    if parent[m] < 0:
        _matmul4(P[m], tmp, T[m])
    else:
        _matmul4(T[parent[m]], P[m], tmp2)
        _matmul4(tmp2, tmp, T[m])


@nb.njit(cache=True, nogil=True, inline="always")
def _norm3(dx, dy, dz):  # noqa: ANN001, ANN202
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@nb.njit(cache=True, nogil=True, inline="always")
def _prim_dist(k, lx, ly, lz, h0, h1, h2):  # noqa: ANN001, ANN202
    """Distance from a point (local coordinates) to a box / cylinder / capsule / sphere."""
    if k == BOX:
        return _norm3(max(abs(lx) - h0, 0.0), max(abs(ly) - h1, 0.0), max(abs(lz) - h2, 0.0))
    if k == CYLINDER:
        dr = max(np.sqrt(lx * lx + ly * ly) - h0, 0.0)
        dz = max(abs(lz) - h1, 0.0)
        return np.sqrt(dr * dr + dz * dz)
    if k == CAPSULE:
        return max(_norm3(lx, ly, max(abs(lz) - h1, 0.0)) - h0, 0.0)
    return max(_norm3(lx, ly, lz) - h0, 0.0)


@nb.njit(cache=True, nogil=True)
def _env_dist(e, px, py, pz, e_kind, e_T, e_h, e_t, tri):  # noqa: ANN001, ANN202
    """Distance from the world point (px, py, pz) to environment shape e (0 inside)."""
    k = e_kind[e]
    if k == MESH:
        best = np.inf
        for t in range(e_t[e], e_t[e + 1]):
            d = _point_triangle(px, py, pz, tri, t)
            if d < best:
                best = d
        return best
    lx = e_T[e, 0, 0] * px + e_T[e, 0, 1] * py + e_T[e, 0, 2] * pz + e_T[e, 0, 3]
    ly = e_T[e, 1, 0] * px + e_T[e, 1, 1] * py + e_T[e, 1, 2] * pz + e_T[e, 1, 3]
    lz = e_T[e, 2, 0] * px + e_T[e, 2, 1] * py + e_T[e, 2, 2] * pz + e_T[e, 2, 3]
    return _prim_dist(k, lx, ly, lz, e_h[e, 0], e_h[e, 1], e_h[e, 2])


@nb.njit(cache=True, nogil=True)
def _point_triangle(px, py, pz, tri, t):  # noqa: ANN001, ANN202
    """Distance from point (px, py, pz) to triangle tri[t] (3, 3) (Ericson, Real-Time
    Collision Detection, 5.1.5), in scalars."""
    ax, ay, az = tri[t, 0, 0], tri[t, 0, 1], tri[t, 0, 2]
    abx, aby, abz = tri[t, 1, 0] - ax, tri[t, 1, 1] - ay, tri[t, 1, 2] - az
    acx, acy, acz = tri[t, 2, 0] - ax, tri[t, 2, 1] - ay, tri[t, 2, 2] - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return np.sqrt(apx * apx + apy * apy + apz * apz)
    bpx, bpy, bpz = px - tri[t, 1, 0], py - tri[t, 1, 1], pz - tri[t, 1, 2]
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return np.sqrt(bpx * bpx + bpy * bpy + bpz * bpz)
    cpx, cpy, cpz = px - tri[t, 2, 0], py - tri[t, 2, 1], pz - tri[t, 2, 2]
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return np.sqrt(cpx * cpx + cpy * cpy + cpz * cpz)
    vc = d1 * d4 - d3 * d2
    vb = d5 * d2 - d1 * d6
    va = d3 * d6 - d5 * d4
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        u, w = d1 / (d1 - d3), 0.0
    elif vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        u, w = 0.0, d2 / (d2 - d6)
    elif va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        u, w = 1.0 - w, w
    else:
        den = 1.0 / (va + vb + vc)
        u, w = vb * den, vc * den
    qx = ax + abx * u + acx * w - px
    qy = ay + aby * u + acy * w - py
    qz = az + abz * u + acz * w - pz
    return np.sqrt(qx * qx + qy * qy + qz * qz)


@nb.njit(cache=True, nogil=True)
def _spheres_lb(a, kind, b, stop, T, wc, placed, G):  # noqa: ANN001, ANN202
    """Pair (a, kind, b)'s lower bound over its spheres (the moving sides' placed in ``wc``
    once per state); returns as soon as it is below ``stop``."""
    (P, A, K, parent, g_start, p_start, p_kind, p_a, p_b, m_joint, m_bc, m_br, m_s, ms_c, ms_r,
     f_bc, f_br, f_s, fs_c, fs_r, e_kind, e_T, e_h, e_t, tri, e_bc, e_br) = G  # fmt: skip
    for s2 in (a, b) if kind == MM else (a, a):
        if not placed[s2]:
            j = m_joint[s2]
            for s in range(m_s[s2], m_s[s2 + 1]):
                cx, cy, cz = ms_c[s, 0], ms_c[s, 1], ms_c[s, 2]
                for r in range(3):
                    wc[s, r] = T[j, r, 0] * cx + T[j, r, 1] * cy + T[j, r, 2] * cz + T[j, r, 3]
            placed[s2] = True
    d = np.inf
    for s in range(m_s[a], m_s[a + 1]):
        sx, sy, sz, sr = wc[s, 0], wc[s, 1], wc[s, 2], ms_r[s]
        if kind == ENV:
            d = min(d, _env_dist(b, sx, sy, sz, e_kind, e_T, e_h, e_t, tri) - sr)
        elif kind == MM:
            for u in range(m_s[b], m_s[b + 1]):
                d = min(d, _norm3(sx - wc[u, 0], sy - wc[u, 1], sz - wc[u, 2]) - sr - ms_r[u])
        else:
            for u in range(f_s[b], f_s[b + 1]):
                e = _norm3(sx - fs_c[u, 0], sy - fs_c[u, 1], sz - fs_c[u, 2])
                d = min(d, e - sr - fs_r[u])
        if d < stop:
            return d
    return d


@nb.njit(cache=True, nogil=True)
def _state(x, stop, out, T, wc, wbc, placed, tmp, tmp2, G, skip):  # noqa: ANN001, ANN202
    """Lazy FK joint by joint and each joint's pairs once both sides are placed. With
    ``out`` of length 0: stops at the first pair whose bound is below ``stop`` (returns False);
    else writes every pair's lower bound into ``out`` (spheres where below ``stop``). G: the
    proxy's arrays (:meth:`SegmentProxy._args`); ``skip`` (pairs,) bool, or empty: pairs a
    check leaves out (the caller checks them, :meth:`SegmentProxy.hard_pairs`)."""
    (P, A, K, parent, g_start, p_start, p_kind, p_a, p_b, m_joint, m_bc, m_br, m_s, ms_c, ms_r,
     f_bc, f_br, f_s, fs_c, fs_r, e_kind, e_T, e_h, e_t, tri, e_bc, e_br) = G  # fmt: skip
    check_only = len(out) == 0
    placed[:] = False
    for m in range(len(K)):
        _fk_joint(m, x, P, A, K, parent, T, tmp, tmp2)
        for g in range(g_start[m], g_start[m + 1]):  # bounding spheres of the shapes on m
            cx, cy, cz = m_bc[g, 0], m_bc[g, 1], m_bc[g, 2]
            for r in range(3):
                wbc[g, r] = T[m, r, 0] * cx + T[m, r, 1] * cy + T[m, r, 2] * cz + T[m, r, 3]
        for p in range(p_start[m], p_start[m + 1]):
            if check_only and len(skip) and skip[p]:
                continue
            a, kind, b = p_a[p], p_kind[p], p_b[p]
            ax, ay, az = wbc[a, 0], wbc[a, 1], wbc[a, 2]
            if kind == ENV:
                d = _norm3(ax - e_bc[b, 0], ay - e_bc[b, 1], az - e_bc[b, 2]) - m_br[a] - e_br[b]
                if d < stop:
                    d = _env_dist(b, ax, ay, az, e_kind, e_T, e_h, e_t, tri) - m_br[a]
            elif kind == MM:
                d = _norm3(ax - wbc[b, 0], ay - wbc[b, 1], az - wbc[b, 2]) - m_br[a] - m_br[b]
            else:
                d = _norm3(ax - f_bc[b, 0], ay - f_bc[b, 1], az - f_bc[b, 2]) - m_br[a] - f_br[b]
            if d < stop:
                d = _spheres_lb(a, kind, b, stop if check_only else -np.inf, T, wc, placed, G)
                if check_only and d < stop:
                    return False
            if not check_only:
                out[p] = d
    return True


@nb.njit(cache=True, nogil=True)
def _batch(X, stop, out, res, G, skip):  # noqa: ANN001, ANN202
    """Per state of X (n, d): ``res[i]`` whether it is free (``out`` (n, 0)), or every pair's
    lower bound into ``out[i]`` (spheres where the bounding ones are nearer than ``stop``)."""
    K, ms_r, m_br = G[2], G[14], G[11]
    T = np.empty((len(K), 4, 4))
    wc = np.empty((len(ms_r), 3))
    wbc = np.empty((len(m_br), 3))
    placed = np.zeros(len(m_br), dtype=np.bool_)
    tmp, tmp2 = np.empty((4, 4)), np.empty((4, 4))
    for i in range(len(X)):
        res[i] = _state(X[i], stop, out[i], T, wc, wbc, placed, tmp, tmp2, G, skip)


@nb.njit(cache=True, nogil=True)
def _scan(X, order, start, found, stop, G, skip):  # noqa: ANN001, ANN202
    """From position ``start`` of ``order``, the states of X not proven free into ``found``
    until it is full; returns their count and the next position."""
    K, ms_r, m_br = G[2], G[14], G[11]
    T = np.empty((len(K), 4, 4))
    wc = np.empty((len(ms_r), 3))
    wbc = np.empty((len(m_br), 3))
    placed = np.zeros(len(m_br), dtype=np.bool_)
    tmp, tmp2, none = np.empty((4, 4)), np.empty((4, 4)), np.empty(0)
    n, p = 0, start
    while p < len(order) and n < len(found):
        i = order[p]
        p += 1
        if not _state(X[i], stop, none, T, wc, wbc, placed, tmp, tmp2, G, skip):
            found[n] = i
            n += 1
    return n, p


CERTIFY_STRIDE = 16  # states between the anchors whose clearance is computed
CERTIFY_MARGIN_M = 1e-6  # a state is proven free with at least this much clearance left
# (coal's distances are exact to GJK_TOLERANCE, 1e-9 m)
FINE_BELOW_M = 0.05  # pairs whose bounding spheres are nearer get their spheres' distance


def pair_steps(proxy: SegmentProxy, joint_step: np.ndarray) -> np.ndarray:
    """(pairs,) metres: a bound on how much each pair's distance changes between consecutive
    states of a straight motion whose joints move ``joint_step`` (d,) times their levers per
    state (``|b - a| / k * SegmentChecker.lever``). A moving shape moves at most the sum over
    the joints before it on its chain (itself included); a pair of shapes on one chain moves
    relative to itself by the joints between them only (in the upstream shape's frame the
    downstream one is moved by those joints alone, and a distance is the same in any frame);
    a pair on two chains by the sum of both sides."""
    w = np.asarray(joint_step, dtype=np.float64)
    cum = np.zeros(len(w) + 1)  # cum[m]: joints up to m on its chain; cum[-1] = 0
    for m in range(len(w)):  # a chain's parents come before their children
        cum[m] = w[m] + cum[proxy.parent[m]]
    i1, i2, sign = _pair_chains(proxy)
    return np.maximum(cum[i1] + sign * cum[i2], 0.0)


def _pair_chains(proxy: SegmentProxy) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per pair (i1, i2, sign) with its step ``cum[i1] + sign * cum[i2]`` (:func:`pair_steps`;
    index -1 reads 0): the moving side alone, the downstream side less the upstream one on
    one chain, or both sides on two chains."""
    if proxy._chains is not None:
        return proxy._chains
    ancestors = []
    for m in range(len(proxy.K)):
        up, k = {m}, int(proxy.parent[m])
        while k >= 0:
            up.add(k)
            k = int(proxy.parent[k])
        ancestors.append(up)
    n = proxy.n_pairs
    i1, i2, sign = np.zeros(n, np.int64), np.full(n, -1, np.int64), np.ones(n)
    for p in range(n):
        ja = int(proxy.m_joint[proxy.p_a[p]])
        i1[p] = ja
        if proxy.p_kind[p] != MM:
            continue
        jb = int(proxy.m_joint[proxy.p_b[p]])
        if ja in ancestors[jb]:
            i1[p], i2[p], sign[p] = jb, ja, -1.0
        elif jb in ancestors[ja]:
            i2[p], sign[p] = jb, -1.0
        else:
            i2[p] = jb
    proxy._chains = (i1, i2, sign)
    return proxy._chains


def _exact_near(
    proxy: SegmentProxy,
    states: np.ndarray,
    at: np.ndarray,
    lb: np.ndarray,
    need: np.ndarray,
    step: np.ndarray,
) -> None:
    """Raise the anchors' bounds ``lb`` (anchors, pairs) in place to coal's distance where
    they are below ``need`` (pairs,): anchor by anchor in order, a pair's last exact distance
    e, taken s states before, bounds it here by e - s * step (its :func:`pair_steps`), and
    coal is asked only where that is short too."""
    short = lb < need
    cols = np.flatnonzero(short.any(axis=0))  # the pairs short somewhere
    if len(cols) == 0:
        return
    sub, sub_need, sub_step = lb[:, cols], need[cols], step[cols]
    last_e, last_at = np.full(len(cols), -np.inf), np.zeros(len(cols))
    for i in np.flatnonzero(short[:, cols].any(axis=1)):
        row = np.maximum(sub[i], last_e - (at[i] - last_at) * sub_step)
        near = np.flatnonzero(row < sub_need)
        if len(near):  # coal's distance of the pairs still kept near
            e = proxy.exact_distance(states[at[i]], cols[near])
            row[near] = np.maximum(row[near], e)
            last_e[near], last_at[near] = e, at[i]
        sub[i] = row
    lb[:, cols] = sub


def certified(proxy: SegmentProxy, states: np.ndarray, joint_step: np.ndarray) -> np.ndarray:
    """(k,) bool: states (k, d) of one straight motion whose joints move ``joint_step`` (d,)
    times their levers between consecutive states (:func:`pair_steps`), proven collision-free
    without being checked: state j is within ``(c_p - CERTIFY_MARGIN_M) / s_p`` states of an
    anchor (every CERTIFY_STRIDE-th state) for every pair p, where c_p is the pair's proxy
    clearance at the anchor (coal's distance where the spheres keep it near) and s_p its step.
    Spheres contain the shapes and no pair's distance changes by more than its step between
    two states, so the exact check would say 'ok' at every such state; the rest must be
    checked."""
    k = len(states)
    out = np.zeros(k, dtype=bool)
    if k == 0 or proxy.n_pairs == 0:
        return out
    step = pair_steps(proxy, joint_step)
    at = np.arange(0, k, CERTIFY_STRIDE)
    lb = proxy.clearance(states[at], FINE_BELOW_M)
    need = CERTIFY_STRIDE * step + CERTIFY_MARGIN_M  # to reach the next anchor
    _exact_near(proxy, states, at, lb, need, step)
    slack = lb - CERTIFY_MARGIN_M
    moving = step > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = np.where(moving, slack / np.where(moving, step, 1.0), np.inf)
    reach[~moving & (slack <= 0.0)] = -np.inf  # a still pair that is not clear: nothing
    radius = reach.min(axis=1)  # states an anchor certifies on either side: |j - a| < radius
    j = np.arange(k)
    lo = j // CERTIFY_STRIDE  # the anchors on either side of each state
    hi = np.minimum(lo + 1, len(at) - 1)
    out |= (j - at[lo]) < radius[lo]
    out |= np.abs(at[hi] - j) < radius[hi]
    return out
