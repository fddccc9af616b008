"""The validator's collision model of robot, grippers, table and object (not the planner's).

Nothing here comes from :mod:`pipeline.robot.collision` (its pools, pair filter or disabled-pairs
file) nor from pinocchio's URDF loader: :meth:`CollisionModel.for_robot` parses the URDF itself
(:mod:`~pipeline.motion.validator.urdf`), makes its shapes and pairs
(:mod:`~pipeline.motion.validator.build`), and evaluates the kinematic tree by a batched numpy
forward kinematics (:meth:`CollisionModel.link_poses`). Pairs that collide at the home
configuration with open jaws are listed in :attr:`CollisionModel.home_colliding` and reported
as a warning, never dropped silently.

Distances: signed coal distances (negative = penetration depth). A bounding sphere per shape
gives every (state, pair) a lower bound on its distance (numba); coal computes the exact
distance where the bound is below ``exact_within_m``; the minimum clearance is then made exact by
evaluating the remaining (state, pair) in increasing order of their bound until the bound exceeds
the minimum found (best first), so a skipped pair can never hide a smaller clearance.
"""

from __future__ import annotations

import bisect
import logging
import weakref
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import coal
import numba as nb
import numpy as np

from pipeline.motion.validator.build import OBJECT, model_fields
from pipeline.motion.validator.shapes import Shape, coal_tf, gripper_boxes
from pipeline.motion.validator.urdf import Joint, axis_motion

if TYPE_CHECKING:
    from pipeline.robot.robot import Robot

log = logging.getLogger(__name__)


@dataclass
class StateCheck:
    """What :meth:`CollisionModel.check` found over m states."""

    colliding: list[tuple[int, str, str, str, float]]  # (state, category, a, b, depth m)
    min_clearance_m: float  # over the pairs that count for clearance; inf if none
    clearance_pair: tuple[str, str] | None
    clearance_state: int
    max_penetration_m: float  # 0 if none
    n_exact: int  # coal distance calls
    n_pairs: int  # (state, pair) checked


@dataclass
class CollisionModel:
    """The independent collision model of one robot with one object (build with
    :meth:`for_robot`; coal objects are not picklable: build it in the process that uses it)."""

    arm_names: tuple[str, ...]
    joints: list[Joint]
    link_index: dict[str, int]
    q_source: np.ndarray  # (n_joints,) index into robot q, -1: constant
    q_const: np.ndarray  # (n_joints,) value of the constant joints
    shapes: list[Shape]
    link_of: np.ndarray  # (n_link_shapes,) link index of each robot shape
    link_T_shape: np.ndarray  # (n_link_shapes, 4, 4)
    flange_link: dict[str, int]
    flange_T_tcp: dict[str, np.ndarray]
    grippers: dict[str, Any]
    gripper_first: dict[str, int]  # arm -> index of its palm in shapes
    table: Any
    table_index: int  # -1: no table
    object_index: int
    pairs: np.ndarray  # (P, 2) shape indices
    category: np.ndarray  # (P,) str
    home_colliding: list[tuple[str, str]] = field(default_factory=list)
    obstacle_T: dict[int, np.ndarray] = field(default_factory=dict)  # shape index -> world_T
    _functors: list[Any] = field(default_factory=list)

    # ------------------------------------------------------------------ building
    @classmethod
    def for_robot(
        cls,
        robot: Robot,
        object_vertices: np.ndarray,
        urdf_xml: str | None = None,
        urdf_path: str | Path | None = None,
        object_faces: np.ndarray | None = None,
    ) -> CollisionModel:
        """Build from the robot's URDF (text, or the file ``urdf_path``, default the Robot's
        ``urdf_path`` attribute or ``data/raw/robots/<name>/<name>.urdf``) and the object's
        mesh vertices (k, 3) object frame, metres, and faces (f, 3) (the object is then that
        triangle mesh; without faces, the convex hull of the vertices). Raises ValueError when
        the URDF's kinematics do not reproduce the Robot's TCP at home (a different file)."""
        fields, path = model_fields(robot, object_vertices, urdf_xml, urdf_path, object_faces)
        out = cls(**fields)
        out._consistent_with(robot, path)
        out._drop_home_collisions(robot)
        shapes = out.shapes
        out._functors = [
            coal.ComputeDistance(shapes[i].geometry, shapes[j].geometry) for i, j in out.pairs
        ]
        return out

    def _consistent_with(self, robot: Robot, path: Path) -> None:
        q = robot.q_home[None]
        links = self.link_poses(q)
        for a in self.arm_names:
            mine = links[0, self.flange_link[a]] @ self.flange_T_tcp[a]
            theirs = robot.fk(a, q[:, robot.arm(a).q_idx]).reshape(4, 4)
            if not np.allclose(mine, theirs, atol=1e-6):
                raise ValueError(
                    f"{path}: its kinematics do not give robot '{robot.name}''s {a} TCP at home; "
                    "pass the URDF the robot was built from"
                )

    def _drop_home_collisions(self, robot: Robot) -> None:
        n_arms = len(self.arm_names)
        jaw = np.array([[self.grippers[a].stroke_max_m for a in self.arm_names]]).reshape(1, n_arms)
        T = self.shape_poses(robot.q_home[None], jaw, np.array([-1]), np.eye(4)[None])[0]
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        keep = np.ones(len(self.pairs), dtype=bool)
        for k, (i, j) in enumerate(self.pairs):
            if self.category[k] == OBJECT:
                continue
            res.clear()
            d = coal.distance(
                self.shapes[i].geometry,
                coal_tf(T[i]),
                self.shapes[j].geometry,
                coal_tf(T[j]),
                req,
                res,
            )
            if d <= 0.0:
                keep[k] = False
                self.home_colliding.append((self.shapes[i].name, self.shapes[j].name))
        if self.home_colliding:
            log.warning(
                "robot '%s': %d shape pairs collide at home and are not checked: %s",
                robot.name,
                len(self.home_colliding),
                ", ".join(f"{a} / {b}" for a, b in self.home_colliding),
            )
        self.pairs, self.category = self.pairs[keep], self.category[keep]

    # ------------------------------------------------------------------ kinematics
    def link_poses(self, q: np.ndarray) -> np.ndarray:
        """world_T_link (m, n_links, 4, 4) metres for robot configurations q (m, nq) rad."""
        q = np.asarray(q, dtype=np.float64).reshape(len(q), -1)
        m = len(q)
        vals = np.where(self.q_source >= 0, q[:, np.maximum(self.q_source, 0)], self.q_const)
        name_k = {j.name: k for k, j in enumerate(self.joints)}
        out = np.empty((m, len(self.link_index), 4, 4))
        out[:, 0] = np.eye(4)
        for k, j in enumerate(self.joints):
            v = vals[:, k]
            if j.mimic is not None and j.mimic[0] in name_k:
                v = vals[:, name_k[j.mimic[0]]] * j.mimic[1] + j.mimic[2]
            T = out[:, self.link_index[j.parent]] @ j.parent_T_joint
            if j.kind != "fixed":
                T = T @ axis_motion(j.kind, j.axis, v)
            out[:, self.link_index[j.child]] = T
        return out

    def tcp_poses(self, links: np.ndarray) -> dict[str, np.ndarray]:
        """world_T_tcp per arm, (m, 4, 4) metres, from link poses (m, n_links, 4, 4)."""
        return {a: links[:, self.flange_link[a]] @ self.flange_T_tcp[a] for a in self.arm_names}

    def shape_poses(
        self, q: np.ndarray, jaw_m: np.ndarray, holder: np.ndarray, obj_T: np.ndarray
    ) -> np.ndarray:
        """world_T_shape (m, n_shapes, 4, 4) metres: q (m, nq) rad, jaw_m (m, n_arms) m,
        holder (m,) int (an index of ``arm_names``, -1: none) and obj_T (m, 4, 4): the object's
        pose in the holder's TCP frame, or in the world where no arm holds it."""
        links = self.link_poses(q)
        m = len(q)
        out = np.empty((m, len(self.shapes), 4, 4))
        n_link = len(self.link_of)
        out[:, :n_link] = links[:, self.link_of] @ self.link_T_shape
        tcp = self.tcp_poses(links)
        out[:, self.object_index] = obj_T
        for k, a in enumerate(self.arm_names):
            _, tcp_T_box = gripper_boxes(self.grippers[a], jaw_m[:, k])
            f = self.gripper_first[a]
            out[:, f : f + 5] = tcp[a][:, None] @ tcp_T_box
            held = holder == k
            out[held, self.object_index] = tcp[a][held] @ obj_T[held]
        if self.table_index >= 0:
            t = self.table
            T = np.eye(4)
            T[:3, 3] = (*t.center_xy_m, t.height_m - t.thickness_m / 2.0)
            out[:, self.table_index] = T
        for i, T in self.obstacle_T.items():
            out[:, i] = T
        return out

    # ------------------------------------------------------------------ checks
    def centres(self, T: np.ndarray) -> np.ndarray:
        """(m, n_shapes, 3) world bounding-sphere centres at shape poses T, metres."""
        centre = np.array([s.centre for s in self.shapes])
        return _centres(np.ascontiguousarray(T), centre)

    def lower_bounds(self, c: np.ndarray) -> np.ndarray:
        """(m, P) lower bounds on each pair's distance from the bounding spheres at centres c
        (m, n_shapes, 3) (the table: the exact distance from the other centre to its box)."""
        radius = np.array([s.radius for s in self.shapes])
        i, j = self.pairs[:, 0], self.pairs[:, 1]
        box_c, half = np.zeros(3), np.zeros(3)
        on_table = np.zeros(len(j), dtype=bool)
        if self.table_index >= 0:
            t = self.table
            on_table = j == self.table_index
            box_c = np.array([*t.center_xy_m, t.height_m - t.thickness_m / 2.0])
            half = np.array([*t.size_xy_m, t.thickness_m]) / 2.0
        return _sphere_bounds(np.ascontiguousarray(c), radius, i, j, on_table, box_c, half)

    def motion_bounds(
        self, T: np.ndarray, c: np.ndarray, cols: np.ndarray | None = None
    ) -> np.ndarray:
        """(m, P) for each pair (or the pairs ``cols`` (k,): (m, k)), how far its two shapes
        may have moved towards each other since the first state, cumulated over consecutive
        states. A step's bound is the least of three that each hold alone: both shapes' own
        motion (bounding-sphere centre displacement + rotation angle x radius; no point of a
        shape moves farther), and either shape's motion in the other's frame (the same
        measure on their relative pose: a distance is the same in any frame), which is small
        for two links of one arm that a few joints hold together."""
        radius = np.array([s.radius for s in self.shapes])
        R = T[:, :, :3, :3]
        cos = (np.einsum("msij,msij->ms", R[1:], R[:-1]) - 1.0) / 2.0
        dc = np.diff(c, axis=0)
        step = np.sqrt(np.einsum("msk,msk->ms", dc, dc)) + np.arccos(np.clip(cos, -1, 1)) * radius
        cols = np.arange(len(self.pairs)) if cols is None else np.asarray(cols, dtype=np.int64)
        i, j = self.pairs[cols, 0], self.pairs[cols, 1]
        rel = _relative_steps(np.ascontiguousarray(T), np.ascontiguousarray(c), radius, i, j)
        own = step[:, i] + step[:, j]
        return np.concatenate([np.zeros((1, len(cols))), np.cumsum(np.minimum(own, rel), axis=0)])

    def check(
        self,
        T: np.ndarray,
        active: np.ndarray,
        counted: np.ndarray,
        exact_within_m: float,
        penetration_tol_m: float,
    ) -> StateCheck:
        """Distances of the ``active`` (m, P) pairs at consecutive states' shape poses T
        (m, n_shapes, 4, 4).

        Every (state, pair) whose lower bound is below ``exact_within_m`` is either computed
        exactly or certified above it: an exact distance d at state s bounds the later states
        s' by d - (motion of the pair from s to s'), so the walk along a pair jumps to the first
        state where that bound drops below ``exact_within_m``. A (state, pair) collides when its
        signed distance is below -penetration_tol_m. The minimum clearance is over ``counted``
        (m, P) pairs, made exact best first from the remaining bounds.
        """
        c = self.centres(T)
        lb = self.lower_bounds(c)
        lb[~active] = np.inf
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        cache: dict[tuple[int, int], coal.Transform3s] = {}

        def tf(s: int, k: int) -> coal.Transform3s:
            if (s, k) not in cache:
                cache[s, k] = coal_tf(T[s, k])
            return cache[s, k]

        pairs = self.pairs.tolist()

        def dist(s: int, p: int) -> float:
            i, j = pairs[p]
            res.clear()
            return float(self._functors[p](tf(s, i), tf(s, j), req, res))

        exact = np.full(lb.shape, np.nan)
        near = lb < exact_within_m
        cols = np.flatnonzero(near.any(axis=0))
        cum = self.motion_bounds(T, c, cols)
        for n, p in enumerate(int(v) for v in cols):
            cand = np.flatnonzero(near[:, p])
            reach = cum[cand, n]
            order, walk = cand.tolist(), reach.tolist()  # the walk in Python floats
            k, jumps = 0, []
            while k < len(order):
                e = exact[order[k], p] = dist(order[k], p)
                nxt = k + 1
                if e > exact_within_m:
                    nxt = max(nxt, bisect.bisect_left(walk, walk[k] + e - exact_within_m))
                    if nxt > k + 1:
                        jumps.append((k, nxt, e))
                k = nxt
            if jumps:  # the states jumped over get bounds from the exact distance before them
                at, end, e_at = (np.array(v) for v in zip(*jumps, strict=True))
                n_skip = end - at - 1
                from_k = np.repeat(at, n_skip)
                first = np.repeat(np.cumsum(n_skip) - n_skip, n_skip)  # each jump's first slot
                skip = from_k + 1 + np.arange(len(from_k)) - first  # k+1 .. nxt-1 per jump
                bound = np.repeat(e_at, n_skip) - (reach[skip] - reach[from_k])
                lb[cand[skip], p] = np.maximum(lb[cand[skip], p], bound)
        states, ps = np.nonzero(np.isfinite(exact))
        d = exact[states, ps]
        n_exact = len(d)
        colliding = [
            (int(states[k]), str(self.category[ps[k]]), *self.pair_names(int(ps[k])), -d[k])
            for k in np.flatnonzero(d < -penetration_tol_m)
        ]
        max_pen = float(max(0.0, -d.min())) if len(d) else 0.0
        best, where = np.inf, (-1, -1)
        cnt = counted[states, ps]
        if cnt.any():
            k = int(np.flatnonzero(cnt)[np.argmin(d[cnt])])
            best, where = float(d[k]), (int(states[k]), int(ps[k]))
        rest = np.where(counted & np.isnan(exact), lb, np.inf).ravel()
        flat = np.flatnonzero(rest < best)
        for f in flat[np.argsort(rest[flat])]:  # best first: stop at a larger bound
            if rest[f] >= best:
                break
            s, p = divmod(int(f), lb.shape[1])
            n_exact += 1
            if (v := dist(s, p)) < best:
                best, where = v, (s, p)
        pair = self.pair_names(where[1]) if where[1] >= 0 else None
        n_pairs = int(active.sum())
        return StateCheck(colliding, best, pair, where[0], max_pen, n_exact, n_pairs)

    def pair_names(self, p: int) -> tuple[str, str]:
        """Names of the two shapes of pair ``p``."""
        i, j = self.pairs[p]
        return self.shapes[i].name, self.shapes[j].name


# The bound kernels sum the three products of a dot product as (x + z) + y: the order numpy's
# einsum takes for these arrays (measured), so that the bounds keep the numpy version's bits.
# They are lower bounds either way, and what the validator reports (collisions, depths, the
# minimum clearance) are coal's exact distances, which the bounds only choose where to compute.
@nb.njit(cache=True, nogil=True)
def _centres(T: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """(m, S, 3): T[s, k, :3, :3] @ centre[k] + T[s, k, :3, 3] for shape poses T (m, S, 4, 4)."""
    m, n = T.shape[0], T.shape[1]
    out = np.empty((m, n, 3))
    for s in range(m):
        for k in range(n):
            for r in range(3):
                x, y = T[s, k, r, 0] * centre[k, 0], T[s, k, r, 1] * centre[k, 1]
                z = T[s, k, r, 2] * centre[k, 2]
                out[s, k, r] = ((x + z) + y) + T[s, k, r, 3]
    return out


@nb.njit(cache=True, nogil=True)
def _sphere_bounds(c, radius, i, j, on_table, box_c, half):  # noqa: ANN001, ANN202
    """(m, P) lower bounds of :meth:`CollisionModel.lower_bounds`: |c_i - c_j| - r_i - r_j, or
    for a pair with the table (``on_table``) the distance from c_i to the box (centre box_c,
    half extents half) minus r_i."""
    m, n = c.shape[0], i.shape[0]
    lb = np.empty((m, n))
    for s in range(m):
        for p in range(n):
            a, b = i[p], j[p]
            if on_table[p]:
                x = max(abs(c[s, a, 0] - box_c[0]) - half[0], 0.0)
                y = max(abs(c[s, a, 1] - box_c[1]) - half[1], 0.0)
                z = max(abs(c[s, a, 2] - box_c[2]) - half[2], 0.0)
                lb[s, p] = np.sqrt((x * x + z * z) + y * y) - radius[a]
            else:
                x, y, z = c[s, a, 0] - c[s, b, 0], c[s, a, 1] - c[s, b, 1], c[s, a, 2] - c[s, b, 2]
                lb[s, p] = np.sqrt((x * x + z * z) + y * y) - radius[a] - radius[b]
    return lb


_CACHE: weakref.WeakKeyDictionary[Any, dict[tuple[str, bytes], CollisionModel]] = (
    weakref.WeakKeyDictionary()
)


def collision_model(
    robot: Robot, obj: str, object_vertices: np.ndarray, object_faces: np.ndarray | None = None
) -> CollisionModel:
    """The robot's independent model with object ``obj``, built once per (robot, object)."""
    verts = np.ascontiguousarray(object_vertices, dtype=np.float64)
    faces = None if object_faces is None else np.ascontiguousarray(object_faces, dtype=np.int64)
    per_robot = _CACHE.setdefault(robot, {})
    key = (obj, verts.tobytes() + (b"" if faces is None else faces.tobytes()))
    if key not in per_robot:
        per_robot[key] = CollisionModel.for_robot(robot, verts, object_faces=faces)
    return per_robot[key]


@nb.njit(cache=True, nogil=True)
def _relative_steps(T, c, radius, i, j):  # noqa: ANN001, ANN202
    """(m - 1, k): per pair (i[p], j[p]) and consecutive states, the smaller of the two
    relative-motion bounds of :meth:`CollisionModel.motion_bounds` (shape j in i's frame, and
    i in j's): the displacement of the moving shape's centre in the other's frame + the
    rotation angle of their relative pose x the moving shape's radius."""
    m, k = T.shape[0], i.shape[0]
    out = np.empty((max(m - 1, 0), k))
    Rp, Rn = np.empty((3, 3)), np.empty((3, 3))
    cp, cn = np.empty(3), np.empty(3)
    for p in range(k):
        best = np.full(max(m - 1, 0), np.inf)
        for side in range(2):
            a, b = (i[p], j[p]) if side == 0 else (j[p], i[p])
            for s in range(m):
                for r in range(3):  # R_a^T R_b and R_a^T (c_b - t_a) at state s
                    cn[r] = 0.0
                    for q in range(3):
                        cn[r] += T[s, a, q, r] * (c[s, b, q] - T[s, a, q, 3])
                        acc = 0.0
                        for t in range(3):
                            acc += T[s, a, t, r] * T[s, b, t, q]
                        Rn[r, q] = acc
                if s > 0:
                    tr = 0.0
                    for r in range(3):
                        for q in range(3):
                            tr += Rn[r, q] * Rp[r, q]
                    cos = min(1.0, max(-1.0, (tr - 1.0) / 2.0))
                    d = np.sqrt((cn[0] - cp[0]) ** 2 + (cn[1] - cp[1]) ** 2 + (cn[2] - cp[2]) ** 2)
                    best[s - 1] = min(best[s - 1], d + np.arccos(cos) * radius[b])
                Rp[:, :] = Rn
                cp[:] = cn
        out[:, p] = best
    return out
