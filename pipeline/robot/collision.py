"""Batched collision checks in C++: pinocchio geometry pools over coal primitives.

The collision scene extends the robot's reduced model with joints that carry per-row data, so a
whole batch goes to coal in ``pinocchio.computeCollisionsInParallel`` calls (per category, or
per geometry pair after the broad phase), never one Python call per row:

* per gripper arm two prismatic finger joints (left finger along the TCP's +y, right along -y)
  whose value is half the jaw width: the pads and fingers follow each row's opening;
* three free-flyer joints for an object: in the world (on the table), held by the right TCP,
  held by the left TCP (their ``q`` is the object pose, ``world_T_obj`` or ``tcp_T_obj``).

Extended ``q`` = [robot q (nq) | finger q (2 per arm) | 3 × 7 object q (xyz, quaternion xyzw)].
Each category has its own geometry model holding only its collision pairs (self: an arm with
itself and with the body, minus adjacent and disabled pairs; table: arm and gripper vs table;
arm: right arm + gripper vs left arm + gripper; object: the object's convex parts vs the robot,
without the holding gripper). Categories run in the order of :data:`CATEGORIES`, each only on
the rows still ``ok``, and stop at the first colliding pair; no contacts are computed.

The broad phase (object rows and large batches of robot rows in :meth:`CollisionScene.check`,
every row of :meth:`CollisionScene.check_pairs`; :mod:`pipeline.robot.broadphase`) proves,
before coal, that a row cannot collide. For the robot's own pairs it also lists, on the other
rows, the pairs whose boxes may touch; coal then checks only those, one pool of that single
pair per call over its rows (:meth:`CollisionScene._near_collides`): a hand-over row has 1-2
such pairs of the ~100 of its category, and a pool of two geometries skips the placements and
the AABB tree of all the others (about 13 -> 2 us a row). :meth:`CollisionScene.check` does so
only for batches of at least :data:`PAIR_ROWS` rows with few near pairs (the Python around it
costs ~0.4 ms a call, and on random whole-robot configurations, 4-7 near pairs a near row, the
pools are faster); else one pool per category. The statuses are the ones coal gives on every
pair of every row either way (``tests/robot/test_pair_broadphase.py``).

:meth:`CollisionScene.check_pairs` checks combinations of per-arm configurations (a hand-over
pair: left grasp i with right grasp j): self collision is a property of one arm's
configuration (its pairs are the arm with itself and with the fixed body), so it runs once per
distinct configuration; the boxes are computed once per distinct configuration too, and only
the combinations in which an arm–arm pair may touch go to coal. A held object is checked
against the giver's side (body, table, the giver's arm) once per giver configuration and
against the receiver's arm and gripper after the broad phase.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from pipeline.robot.broadphase import (
    AABB_MARGIN_M,
    any_overlap,
    boxes,
    joint_kind,
    local_boxes,
    near_pairs,
    threads_for,
)
from pipeline.robot.gjk import boolean_requests
from pipeline.robot.gripper import SHAPE_NAMES, Gripper, convex_shape, gripper_boxes, tcp_T_shapes
from pipeline.robot.model import BODY, RobotModel
from pipeline.robot.obstacles import Obstacle
from pipeline.robot.rotation import as_quat
from pipeline.robot.threads import MIN_ROWS_PER_THREAD
from pipeline.vocab import COLLISIONS as CATEGORIES
from pipeline.vocab import OK

"""Collision statuses in priority order: a row gets the first one that applies."""
_ROBOT = {"self_collision": "self", "table_collision": "table", "arm_collision": "arm"}
STATUS_DTYPE = "<U16"
OBJECT_MODES = ("world", "right", "left")
ENVIRONMENT = ("table", "obstacle")  # fixed world geometry: the table_collision category
_FINGER_SIDE = {"finger_left": 0, "pad_left": 0, "finger_right": 1, "pad_right": 1}
# check's robot categories go to coal pair by pair (after the broad phase) in batches of at least
# PAIR_ROWS rows with at most MAX_NEAR_PAIRS near pairs a row, else one pool per category: per
# row, measured on the paper-scale hand-over and queries stages of nextage x ttube, 2^8-2^12
# rows 5-8 us pair by pair vs 7-15 us pooled; below 2^5 rows the pool is 1.3-4x faster, and on
# random whole-robot configurations (4.7-6.7 near pairs a near row) 1.5x faster
PAIR_ROWS = 256
PAIR_PROBE_ROWS = 64
MAX_NEAR_PAIRS = 3.0
BOX_ROWS = 8192  # robot rows get their broad-phase boxes this many at a time (~4 kB a row)
PROBE_ROWS = 256  # object rows: the broad phase is skipped for the rest of a batch whose
MAX_NEAR_FRACTION = 0.5  # first PROBE_ROWS rows are near more often than this


@dataclass(frozen=True)
class TableSpec:
    """A table top in the world frame: top at ``height_m``; metres."""

    height_m: float
    center_xy_m: tuple[float, float]
    size_xy_m: tuple[float, float]
    thickness_m: float = 0.05

    def world_T_box(self) -> np.ndarray:
        """(4, 4) pose of the table box centre."""
        T = np.eye(4)
        T[:3, 3] = (*self.center_xy_m, self.height_m - self.thickness_m / 2.0)
        return T


_Tree = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@dataclass
class _Geom:
    name: str
    owner: str  # "body", an arm name, "table" or "object"
    link: str  # link name (gripper shapes: "<arm>_gripper")
    body: int  # joint id of the moving body in the robot model (0: fixed)


def _se3(T: np.ndarray) -> pin.SE3:
    return pin.SE3(np.asarray(T, dtype=np.float64))


class CollisionScene:
    """The robot with grippers, table and (optionally) objects, as pinocchio geometry pools.

    Build once per process (not picklable). ``n_threads`` threads per batch call.
    """

    def __init__(
        self,
        robot: RobotModel,
        grippers: dict[str, Gripper],
        table: TableSpec | None,
        n_threads: int = 1,
        obstacles: tuple[Obstacle, ...] = (),
    ) -> None:
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self.grippers = dict(grippers)
        self.table = table
        self.n_threads = int(n_threads)
        self.model = pin.Model(robot.model)
        self.geom = pin.GeometryModel()
        self.info: list[_Geom] = []
        self._gripper_geoms: set[int] = set()  # the grippers' boxes (indices into info)
        self._finger_geoms: dict[str, set[int]] = {}  # arm -> its fingers and pads (info)
        self.finger_q: dict[str, int] = {}  # arm -> first of its 2 finger q indices
        self.object_q: dict[str, int] = {}  # mode -> first of its 7 q indices
        self._object_joint: dict[str, int] = {}
        self._add_robot_geometry()
        self._add_grippers()
        self._add_object_joints()
        if table is not None:
            box = coal.Box(*table.size_xy_m, table.thickness_m)
            self._add(
                pin.GeometryObject("table", 0, _se3(table.world_T_box()), box),
                _Geom("table", "table", "table", 0),
            )
        for ob in self.obstacles:
            self._add(
                pin.GeometryObject(f"obstacle/{ob.name}", 0, _se3(ob.world_T), obstacle_shape(ob)),
                _Geom(f"obstacle/{ob.name}", "obstacle", "obstacle", 0),
            )
        self.nq = int(self.model.nq)
        self.q_default = pin.neutral(self.model)
        self.q_default[: robot.nq] = robot.q_home
        for arm, i in self.finger_q.items():
            self.q_default[i : i + 2] = grippers[arm].stroke_max_m / 2.0
        self._pair_sets = {c: self._pairs(c) for c in ("self", "table", "arm")}
        self._pools = {
            c: self._pool(p, broadphase=c != "table") for c, p in self._pair_sets.items()
        }
        self._combined: dict[tuple[str, ...], object] = {}
        self._objects: dict[tuple[str, str, bool, frozenset[str] | None], object] = {}
        self._object_local: dict[str, np.ndarray] = {}  # name -> (parts, 2, 3) local AABBs
        self._object_pairs: dict[tuple[str, str, bool, frozenset[str] | None], np.ndarray] = {}
        self._object_parts: dict[str, list[coal.Convex]] = {}
        # per object pool: the broad phase's (joints, placements, local boxes, half extents,
        # pairs), which do not change between calls
        self._object_broad: dict[tuple[str, str, bool, frozenset[str] | None], tuple] = {}
        self._local: np.ndarray | None = None  # (g, 2, 3) local AABBs, on first use
        self._tree_arrays: _Tree | bool | None = None  # False: not supported
        self._arm_self: dict[str, object] = {}  # arm -> pool of its own self pairs
        self._pair_pools: dict[tuple[int, int], object] = {}  # (i, j) -> pool of that pair only

    # ------------------------------------------------------------------ building
    def _add(self, go: pin.GeometryObject, info: _Geom) -> int:
        self.info.append(info)
        return int(self.geom.addGeometryObject(go))

    def _add_robot_geometry(self) -> None:
        rm = self.robot
        owner_of = {int(j): a.name for a in rm.arms.values() for j in a.joint_ids}
        for k, go in enumerate(rm.geom.geometryObjects):
            body = int(go.parentJoint)
            owner = BODY
            j = body
            while j != 0:  # the arm whose joint carries this body (directly or further up)
                if j in owner_of:
                    owner = owner_of[j]
                    break
                j = int(rm.model.parents[j])
            g = pin.GeometryObject(go.name, body, go.placement, go.geometry)
            self._add(g, _Geom(go.name, owner, rm.geom_link[k], body))

    def _add_grippers(self) -> None:
        rm = self.robot
        for arm_name, grip in self.grippers.items():
            arm = rm.arms[arm_name]
            flange = rm.model.frames[arm.flange_frame]
            joint = int(flange.parentJoint)
            joint_T_tcp = rm.model.frames[arm.tcp_frame].placement.homogeneous
            tcp_T_shape0 = tcp_T_shapes(grip, 0.0)
            first_q = int(self.model.nq)
            side_joint = []
            for side, sign in (("left", 1.0), ("right", -1.0)):
                jm = pin.JointModelPrismaticUnaligned(np.array([0.0, sign, 0.0]))
                jid = self.model.addJoint(joint, jm, _se3(joint_T_tcp), f"{arm_name}_finger_{side}")
                side_joint.append(int(jid))
            self.finger_q[arm_name] = first_q
            link = f"{arm_name}_gripper"
            for name, box, T0 in zip(SHAPE_NAMES, gripper_boxes(grip), tcp_T_shape0, strict=True):
                gname = f"{arm_name}_gripper_{name}"
                if name in _FINGER_SIDE:
                    parent = side_joint[_FINGER_SIDE[name]]
                    go = pin.GeometryObject(gname, parent, _se3(T0), box)
                    self._finger_geoms.setdefault(arm_name, set()).add(len(self.info))
                else:
                    go = pin.GeometryObject(gname, joint, _se3(joint_T_tcp @ T0), box)
                self._gripper_geoms.add(len(self.info))
                self._add(go, _Geom(gname, arm_name, link, joint))

    def _add_object_joints(self) -> None:
        rm = self.robot
        for mode in OBJECT_MODES:
            parent, placement = 0, pin.SE3.Identity()
            if mode in rm.arms:
                fr = rm.model.frames[rm.arms[mode].tcp_frame]
                parent, placement = int(fr.parentJoint), fr.placement
            elif mode != "world":
                continue
            self.object_q[mode] = int(self.model.nq)
            jid = self.model.addJoint(
                parent, pin.JointModelFreeFlyer(), placement, f"object_{mode}"
            )
            self._object_joint[mode] = int(jid)

    def _allowed(self, a: _Geom, b: _Geom) -> bool:
        if a.body == b.body:
            return False
        if frozenset((a.link, b.link)) in self.robot.disabled:
            return False
        return not self._adjacent(a.body, b.body)

    def _adjacent(self, ja: int, jb: int) -> bool:
        """Bodies adjacent in the reduced tree, skipping bodies without geometry."""
        with_geom = {g.body for g in self.info if g.owner not in (*ENVIRONMENT, "object")} | {0}
        parents = self.robot.model.parents

        def up(j: int) -> int:
            p = int(parents[j])
            while p != 0 and p not in with_geom:
                p = int(parents[p])
            return p

        return (ja != 0 and up(ja) == jb) or (jb != 0 and up(jb) == ja)

    def _pairs(self, category: str) -> list[tuple[int, int]]:
        arms = list(self.robot.arms)
        out = []
        for i, a in enumerate(self.info):
            for j in range(i + 1, len(self.info)):
                b = self.info[j]
                owners = {a.owner, b.owner}
                if category == "self":
                    ok = (
                        len(owners & set(arms)) >= 1
                        and (a.owner == b.owner or BODY in owners)
                        and not owners & set(ENVIRONMENT)
                    )
                elif category == "table":  # arms and grippers vs the table and obstacles
                    ok = bool(owners & set(ENVIRONMENT)) and len(owners & set(arms)) == 1
                else:  # arm
                    ok = len(owners & set(arms)) == 2 and a.owner != b.owner
                if ok and (category == "table" or self._allowed(a, b)):
                    out.append((i, j))
        return out

    def _pool(
        self,
        pairs: list[tuple[int, int]],
        geom: pin.GeometryModel | None = None,
        broadphase: bool = True,
    ):
        """A pool of ``n_threads`` (model, geometry) copies with only ``pairs`` active.

        With ``broadphase`` a dynamic AABB tree culls the pairs before the narrow phase.
        """
        g = (geom or self.geom).clone()
        for i, j in pairs:
            g.addCollisionPair(pin.CollisionPair(i, j))
        size = max(1, self.n_threads)
        if broadphase:
            pool = pin.BroadPhaseManagerPool_DynamicAABBTreeCollisionManager(self.model, g, size)
        else:
            pool = pin.GeometryPool(self.model, g, size)
        return boolean_requests(pool)

    # ------------------------------------------------------------------ objects
    def add_object(self, name: str, parts: list[tuple[np.ndarray, np.ndarray]]) -> None:
        """Register an object by its convex parts (object frame): vertices (k, 3) m, faces."""
        if name not in self._object_parts:
            self._object_parts[name] = [convex_shape(v, f) for v, f in parts]

    def _object_pool(
        self, name: str, mode: str, vs_table: bool, owners: frozenset[str] | None = None
    ):
        """The object's parts (on the joint of ``mode``) against the robot, without the holding
        gripper; only the geometries of ``owners`` when given."""
        key = (name, mode, vs_table, owners)
        if key not in self._objects:
            if name not in self._object_parts:
                raise KeyError(f"object '{name}' not registered; call add_object first")
            geom = self.geom.clone()
            first = len(self.info)
            joint = self._object_joint[mode]
            for k, shape in enumerate(self._object_parts[name]):
                geom.addGeometryObject(
                    pin.GeometryObject(f"object_{k}", joint, pin.SE3.Identity(), shape)
                )
            pairs = []
            for i, g in enumerate(self.info):
                if g.owner == "table" and not (vs_table and mode != "world"):
                    continue
                if g.link == f"{mode}_gripper":
                    continue  # the holding gripper touches what it holds
                if owners is not None and g.owner not in owners:
                    continue
                pairs += [(i, first + k) for k in range(len(self._object_parts[name]))]
            self._objects[key] = self._pool(pairs, geom)
            self._object_pairs[key] = np.array(  # (part, geometry), by geometry
                [(j - first, i) for i, j in pairs], dtype=np.int64
            ).reshape(-1, 2)
        return self._objects[key]

    def _maybe_near(
        self, name: str, mode: str, vs_table: bool, Q: np.ndarray, todo: np.ndarray
    ) -> np.ndarray:
        """The rows of ``todo`` (indices into Q) that may touch the object. The broad phase
        costs about half a coal query per row, so when the first PROBE_ROWS rows are mostly
        near (fingers closed around a resting object, say), the rest go to coal unfiltered:
        either way no row that may collide is left out."""
        head = self._object_near(name, mode, vs_table, Q[todo[:PROBE_ROWS]])
        if len(todo) <= PROBE_ROWS or head.mean() > MAX_NEAR_FRACTION:
            return np.concatenate([todo[:PROBE_ROWS][head], todo[PROBE_ROWS:]])
        rest = self._object_near(name, mode, vs_table, Q[todo[PROBE_ROWS:]])
        return todo[np.concatenate([head, rest])]

    def _object_near(
        self,
        name: str,
        mode: str,
        vs_table: bool,
        Q: np.ndarray,
        owners: frozenset[str] | None = None,
    ) -> np.ndarray:
        """(n,) bool: rows of Q (n, nq_ext) where some pair of the object pool may collide
        (the broad phase of the module docstring: the others provably do not)."""
        key = (name, mode, vs_table, owners)
        if key not in self._object_broad:
            self._object_pool(name, mode, vs_table, owners)
            g, parts = len(self.info), self._object_local_box(name)
            gos = self.geom.geometryObjects
            joints = np.array(
                [int(go.parentJoint) for go in gos] + [self._object_joint[mode]] * len(parts),
                dtype=np.int64,
            )
            placements = np.concatenate(
                [
                    np.array([go.placement.homogeneous for go in gos]),
                    np.tile(np.eye(4), (len(parts), 1, 1)),
                ]
            )
            local = np.concatenate([self._local_box, parts])
            half = (local[:, 1] - local[:, 0]) / 2.0 + AABB_MARGIN_M
            pairs = self._object_pairs[key] + np.array([g, 0])
            self._object_broad[key] = (joints, placements, local, half, pairs)
        joints, placements, local, half, pairs = self._object_broad[key]
        box = self._boxes(Q, joints, placements, local)  # (n, g + parts, 6, 3)
        idx = np.arange(len(Q))
        return any_overlap(box, box, idx, idx, pairs, half, half, self._threads(len(Q)))

    # ------------------------------------------------------------------ queries
    def extended_q(
        self,
        q: np.ndarray,
        jaw_m: dict[str, float | np.ndarray] | None = None,
        object_pose: tuple[str, np.ndarray] | None = None,
    ) -> np.ndarray:
        """(n, nq_ext) configurations: robot ``q`` (n, nq) rad, jaw widths (m, scalar or (n,))
        per arm (default: fully open), ``object_pose = (mode, (n, 4, 4) or (4, 4))``."""
        q = np.asarray(q, dtype=np.float64).reshape(-1, self.robot.nq)
        n = len(q)
        Q = np.empty((n, self.nq))
        Q[:] = self.q_default
        Q[:, : self.robot.nq] = q
        for arm, w in (jaw_m or {}).items():
            i = self.finger_q[arm]
            half = np.broadcast_to(np.asarray(w, dtype=np.float64), (n,)) / 2.0
            Q[:, i : i + 2] = half[:, None]
        if object_pose is not None:
            mode, T = object_pose
            T = np.asarray(T, dtype=np.float64).reshape(-1, 4, 4)
            if len(T) != 1:  # one pose for all rows (a held object): its quaternion once
                T = np.broadcast_to(T, (n, 4, 4))
            i = self.object_q[mode]
            Q[:, i : i + 3] = T[:, :3, 3]
            Q[:, i + 3 : i + 7] = as_quat(T[:, :3, :3])
        return Q

    def check(
        self,
        q: np.ndarray,
        jaw_m: dict[str, float | np.ndarray] | None = None,
        obj: str | None = None,
        world_T_obj: np.ndarray | None = None,
        held_by: str | None = None,
        tcp_T_obj: np.ndarray | None = None,
        object_vs_table: bool = True,
        categories: tuple[str, ...] = CATEGORIES,
    ) -> np.ndarray:
        """Per-row collision status for robot configurations.

        q: (n, nq) rad. jaw_m: per arm, jaw width (m), scalar or (n,). obj: a registered object
        placed at world_T_obj (n, 4, 4) / (4, 4), or held by arm ``held_by`` at tcp_T_obj
        (object pose in that TCP frame; the holding gripper is not checked against it; a held
        object is checked against the table when ``object_vs_table``).
        Returns (n,) '<U16': 'ok' or the first failing of ``categories`` (in CATEGORIES order).
        """
        pose = None
        if obj is not None:
            if held_by is not None:
                if tcp_T_obj is None:
                    raise ValueError("held_by needs tcp_T_obj")
                pose = (held_by, tcp_T_obj)
            else:
                if world_T_obj is None:
                    raise ValueError("an object needs world_T_obj or held_by + tcp_T_obj")
                pose = ("world", world_T_obj)
        Q = self.extended_q(q, jaw_m, pose)
        code = np.zeros(len(Q), dtype=np.int8)
        robot_cats = tuple(c for c in CATEGORIES if c in _ROBOT and c in categories)
        if robot_cats and self._pairwise(Q, robot_cats):
            # per block of rows: the boxes, then per category coal on the pairs that may touch
            for lo in range(0, len(Q), BOX_ROWS):
                block = np.arange(lo, min(lo + BOX_ROWS, len(Q)))
                box = self.world_boxes(Q[block])
                for cat in robot_cats:
                    todo = np.flatnonzero(code[block] == 0)
                    if len(todo) == 0:
                        break
                    at = block[todo]
                    rows_q = lambda r, at=at: Q[at[r]]  # noqa: E731
                    hit = self._near_collides(rows_q, box, box, todo, todo, self._cat_pairs(cat))
                    code[at[hit]] = CATEGORIES.index(cat) + 1
        elif robot_cats:
            # one pass with every robot pair; only the colliding rows are then classified
            hit = np.flatnonzero(self._run(self._combined_pool(robot_cats), Q))
            for cat in robot_cats:
                todo = hit[code[hit] == 0]
                if len(todo) == 0:
                    break
                sub = self._run(self._pools[_ROBOT[cat]], Q[todo])
                code[todo[sub]] = CATEGORIES.index(cat) + 1
        if pose is not None and "object_collision" in categories:
            assert obj is not None
            todo = np.flatnonzero(code == 0)
            if len(todo) and self._tree() is not None:  # the broad phase, then coal
                todo = self._maybe_near(obj, pose[0], object_vs_table, Q, todo)
            if len(todo):
                pool = self._object_pool(obj, pose[0], object_vs_table)
                sub = self._run(pool, Q[todo])
                code[todo[sub]] = CATEGORIES.index("object_collision") + 1
        names = np.array((OK, *CATEGORIES), dtype=STATUS_DTYPE)
        return names[code]

    def check_pairs(
        self,
        arm_q: dict[str, np.ndarray],
        jaw_m: dict[str, np.ndarray],
        rows: dict[str, np.ndarray],
        categories: tuple[str, ...] = ("self_collision", "arm_collision"),
        held: tuple[str, str, np.ndarray] | None = None,
        grippers_apart: np.ndarray | None = None,
        only_fingers_of: str | None = None,
    ) -> np.ndarray:
        """Per-row status of combinations of two arms' configurations, the other joints at home.

        arm_q: per arm (both arms), (m_arm, dof) rad, its distinct configurations; jaw_m: per
        arm (m_arm,) metres; rows: per arm (n,) int, row r combines ``arm_q[a][rows[a][r]]``.
        categories: a subset of ``self_collision``, ``arm_collision``, ``object_collision``;
        the last needs ``held = (arm, object, tcp_T_obj)``: the object held by ``arm`` at
        tcp_T_obj (m_arm, 4, 4), one per configuration of that arm. Returns (n,) '<U16', the
        same as :meth:`check` of the combined configurations (with ``held_by``, the object
        checked against the table too; see the module docstring). grippers_apart: (n,) bool,
        rows whose two grippers are known to be apart (the caller's proof, e.g.
        :func:`pipeline.feasibility.handover.ik_gripper_margin_m`): the broad phase of their
        arm-arm check leaves the gripper-gripper pairs out; on a row it cannot clear, coal
        still checks every pair whose boxes may touch, gripper-gripper ones included, so the
        statuses are those of the check without it. only_fingers_of: an arm; only the pairs
        with one of its fingers or pads are checked, on the caller's proof that every other
        pair is free at these configurations (the same arm configurations, passed at another
        jaw width of that arm: :func:`pipeline.feasibility.handover.pair_release_status`).
        """
        if (
            set(categories) - {"self_collision", "arm_collision", "object_collision"}
            or len(arm_q) != 2
            or (("object_collision" in categories) != (held is not None))
            or (only_fingers_of is not None and (held is not None or only_fingers_of not in arm_q))
        ):
            raise ValueError(
                "check_pairs: two arms; categories self_collision, arm_collision and, with a "
                "held object, object_collision; only_fingers_of one of the arms, no held object"
            )
        arms = list(arm_q)
        n = len(rows[arms[0]])
        pose = {a: None if held is None or held[0] != a else (a, held[2]) for a in arms}
        Qa = {a: self.extended_q(self._with_arm(a, arm_q[a]), {a: jaw_m[a]}, pose[a]) for a in arms}
        broad = self._tree() is not None  # else every combination goes to coal
        box = {a: self.world_boxes(Qa[a]) for a in arms} if broad else {}  # (m_a, g, 6, 3)
        code = np.zeros(n, dtype=np.int8)
        fingers = None if only_fingers_of is None else list(self._finger_geoms[only_fingers_of])

        def keep(pairs: np.ndarray) -> np.ndarray:
            """The pairs to check: all, or those with a finger of ``only_fingers_of``."""
            return pairs if fingers is None else pairs[np.isin(pairs, fingers).any(axis=1)]

        def combined(todo: np.ndarray) -> np.ndarray:
            """Extended configurations of the combinations ``todo``."""
            q = np.array(np.broadcast_to(self.robot.q_home, (len(todo), self.robot.nq)))
            for a in arms:
                q[:, self.robot.arms[a].q_idx] = arm_q[a][rows[a][todo]]
            jaw = {a: jaw_m[a][rows[a][todo]] for a in arms}
            at = None if held is None else (held[0], held[2][rows[held[0]][todo]])
            return self.extended_q(q, jaw, at)  # type: ignore[arg-type]

        if "self_collision" in categories:
            hit = np.zeros(n, dtype=bool)
            for a in arms:
                if broad:  # the boxes, then coal per pair where they may touch
                    use = keep(self._arm_self_pairs(a))
                    hit |= self._near_collides(Qa[a], box[a], box[a], None, None, use)[rows[a]]
                else:
                    hit |= self._run(self._arm_self_pool(a), Qa[a])[rows[a]]
            code[hit] = CATEGORIES.index("self_collision") + 1
        todo = np.flatnonzero(code == 0)
        if "arm_collision" in categories and len(todo):
            pairs = np.array(  # (k, 2): [geometry of arms[0], geometry of arms[1]]
                [
                    (i, j) if self.info[i].owner == arms[0] else (j, i)
                    for i, j in self._pair_sets["arm"]
                ],
                dtype=np.int64,
            ).reshape(-1, 2)
            pairs = pairs[np.argsort(pairs[:, 1], kind="stable")]  # by b: see any_overlap
            if broad:  # (the path without a broad phase checks every pair)
                pairs = keep(pairs)
            ia, ib = rows[arms[0]][todo], rows[arms[1]][todo]
            arm_code = CATEGORIES.index("arm_collision") + 1
            if broad:
                apart = np.zeros(len(todo), dtype=bool)
                if grippers_apart is not None:
                    apart = np.asarray(grippers_apart, dtype=bool)[todo]
                grip = np.isin(pairs, list(self._gripper_geoms)).all(axis=1)  # gripper-gripper
                for sel, use in ((~apart, pairs), (apart, pairs[~grip])):
                    if sel.any():
                        b0, b1 = box[arms[0]], box[arms[1]]
                        at = todo[sel]
                        hit = self._near_collides(
                            lambda r, at=at: combined(at[r]), b0, b1, ia[sel], ib[sel], use, pairs
                        )
                        code[at[hit]] = arm_code
            else:
                sub = self._run(self._combined_pool(("arm_collision",)), combined(todo))
                code[todo[sub]] = arm_code
            todo = np.flatnonzero(code == 0)
        if held is not None and len(todo):
            giver, name, _ = held
            receiver = next(a for a in arms if a != giver)
            obj_code = CATEGORIES.index("object_collision") + 1
            # against the body, the table, obstacles and the giver's arm: once per configuration
            others = frozenset(g.owner for g in self.info) - {receiver}
            hit = self._run(self._object_pool(name, giver, True, others), Qa[giver])
            code[todo[hit[rows[giver][todo]]]] = obj_code
            todo = np.flatnonzero(code == 0)
            # against the receiver: the broad phase, then coal where the boxes may touch
            pool = self._object_pool(name, giver, True, frozenset({receiver}))
            parts = self._object_local_box(name)
            near = np.ones(len(todo), dtype=bool)
            if broad:
                near = any_overlap(
                    self._object_boxes(name, giver, Qa[giver]),
                    box[receiver],
                    rows[giver][todo],
                    rows[receiver][todo],
                    self._object_pairs[(name, giver, True, frozenset({receiver}))],
                    (parts[:, 1] - parts[:, 0]) / 2.0 + AABB_MARGIN_M,
                    self._half,
                    self._threads(len(todo)),
                )
            if near.any():
                sub = self._run(pool, combined(todo[near]))
                code[todo[near][sub]] = obj_code
        names = np.array((OK, *CATEGORIES), dtype=STATUS_DTYPE)
        return names[code]

    def _cat_pairs(self, cat: str) -> np.ndarray:
        """(k, 2) the geometry pairs of a robot category."""
        return np.array(self._pair_sets[_ROBOT[cat]], dtype=np.int64).reshape(-1, 2)

    def _pairwise(self, Q: np.ndarray, cats: tuple[str, ...]) -> bool:
        """Whether :meth:`check` sends the robot categories of these rows to coal pair by pair
        (:meth:`_near_collides`) rather than one pool per category: both give the same
        statuses; the pairs are faster on a batch of at least PAIR_ROWS rows whose first
        PAIR_PROBE_ROWS rows have at most MAX_NEAR_PAIRS pairs per row whose boxes may touch."""
        if len(Q) < PAIR_ROWS or self._tree() is None:
            return False
        head = Q[:PAIR_PROBE_ROWS]
        box, idx = self.world_boxes(head), np.arange(len(head))
        pairs = np.ascontiguousarray(np.concatenate([self._cat_pairs(c) for c in cats]))
        rows, _ = near_pairs(
            box, box, idx, idx, pairs, self._half, self._half, self._threads(len(head))
        )
        return len(rows) <= MAX_NEAR_PAIRS * len(head)

    def _near_collides(
        self,
        Q,  # noqa: ANN001
        box_a: np.ndarray,
        box_b: np.ndarray,
        ia: np.ndarray | None,
        ib: np.ndarray | None,
        pairs: np.ndarray,
        coal_pairs: np.ndarray | None = None,
    ) -> np.ndarray:
        """(n,) bool: row r collides in some geometry pair of ``coal_pairs`` (k, 2) [geometry
        of a, geometry of b] (default ``pairs``), row r's boxes being ``box_a[ia[r]]`` and
        ``box_b[ib[r]]`` (ia, ib None: row r of both).

        The broad phase on ``pairs`` clears most rows at once (:func:`any_overlap`); on the
        others, coal checks the pairs of ``coal_pairs`` whose boxes may touch
        (:func:`near_pairs`; a pair whose boxes are apart cannot collide), each pair in one
        call over its rows (:meth:`_pair_pool`), instead of every pair of each such row: the
        same statuses as one pool of all ``coal_pairs`` on those rows. Q: the rows' extended
        configurations (n, nq_ext), or a function that makes those of given rows (indices in
        0..n-1), so that only the rows that reach coal are built.
        """
        n = len(box_a) if ia is None else len(ia)
        if len(pairs) == 0:
            return np.zeros(n, dtype=bool)
        idx = np.arange(n)
        ia = idx if ia is None else ia
        ib = idx if ib is None else ib
        pairs = np.ascontiguousarray(pairs[np.argsort(pairs[:, 1], kind="stable")])
        h = self._half
        near = np.flatnonzero(any_overlap(box_a, box_b, ia, ib, pairs, h, h, self._threads(n)))
        hit = np.zeros(n, dtype=bool)
        if len(near) == 0:
            return hit
        pairs = pairs if coal_pairs is None else np.ascontiguousarray(coal_pairs)
        r, which = near_pairs(
            box_a, box_b, ia[near], ib[near], pairs, h, h, self._threads(len(near))
        )
        Qn = Q(near) if callable(Q) else Q[near]
        found = np.zeros(len(near), dtype=bool)
        order = np.argsort(which, kind="stable")
        r, which = r[order], which[order]
        starts = np.flatnonzero(np.r_[True, which[1:] != which[:-1]])
        for lo, hi in zip(starts, np.r_[starts[1:], len(which)], strict=True):
            rr = r[lo:hi][~found[r[lo:hi]]]
            if len(rr):
                i, j = (int(v) for v in pairs[which[lo]])
                found[rr[self._run(self._pair_pool(i, j), Qn[rr])]] = True
        hit[near[found]] = True
        return hit

    def _pair_pool(self, i: int, j: int):
        """A pool that checks geometries i and j of the scene against each other, holding
        only those two (its placements update costs two geometries, not all)."""
        key = (min(i, j), max(i, j))
        if key not in self._pair_pools:
            g = pin.GeometryModel()
            for k in key:
                g.addGeometryObject(self.geom.geometryObjects[k])
            self._pair_pools[key] = self._pool([(0, 1)], g, broadphase=False)
        return self._pair_pools[key]

    def _arm_self_pairs(self, arm: str) -> np.ndarray:
        """(k, 2) the self pairs that involve ``arm`` (as in :meth:`_arm_self_pool`)."""
        pairs = [p for p in self._pair_sets["self"] if arm in {self.info[i].owner for i in p}]
        return np.array(pairs, dtype=np.int64).reshape(-1, 2)

    def _with_arm(self, arm: str, q_arm: np.ndarray) -> np.ndarray:
        """(m, nq) robot configurations: the arm at q_arm (m, dof) rad, the rest at home."""
        q = np.array(np.broadcast_to(self.robot.q_home, (len(q_arm), self.robot.nq)))
        q[:, self.robot.arms[arm].q_idx] = q_arm
        return q

    def _object_local_box(self, name: str) -> np.ndarray:
        """(parts, 2, 3) metres: the AABBs of a registered object's parts, object frame."""
        if name not in self._object_local:
            geom = pin.GeometryModel()
            for k, shape in enumerate(self._object_parts[name]):
                geom.addGeometryObject(pin.GeometryObject(f"p{k}", 0, pin.SE3.Identity(), shape))
            self._object_local[name] = local_boxes(geom)
        return self._object_local[name]

    def _object_boxes(self, name: str, mode: str, Q: np.ndarray) -> np.ndarray:
        """(n, parts, 6, 3): :meth:`world_boxes` of the object's parts on the joint of mode."""
        local = self._object_local_box(name)
        joints = np.full(len(local), self._object_joint[mode], dtype=np.int64)
        return self._boxes(Q, joints, np.tile(np.eye(4), (len(local), 1, 1)), local)

    def _arm_self_pool(self, arm: str):
        """The pool of the self pairs that involve ``arm`` (the arm with itself, with the body)."""
        if arm not in self._arm_self:
            pairs = [(int(i), int(j)) for i, j in self._arm_self_pairs(arm)]
            self._arm_self[arm] = self._pool(pairs)
        return self._arm_self[arm]

    def world_boxes(self, Q: np.ndarray) -> np.ndarray:
        """Conservative bounds of every scene geometry (objects excluded) at extended
        configurations Q (n, nq_ext): (n, g, 6, 3) metres, per geometry its world AABB (rows 0,
        1: min, max), then the oriented box that holds it (row 2: centre; rows 3-5: the
        rotation's transpose, i.e. its axes as rows; half extents: ``self._half``): the local
        AABB carried by forward kinematics in numba, inflated by AABB_MARGIN_M."""
        gos = self.geom.geometryObjects
        joints = np.array([int(go.parentJoint) for go in gos], dtype=np.int64)
        placements = np.array([go.placement.homogeneous for go in gos])
        return self._boxes(Q, joints, placements, self._local_box)

    def _boxes(self, Q, joints, placements, local) -> np.ndarray:  # noqa: ANN001
        tree = self._tree()
        if tree is None:
            raise NotImplementedError("broad phase: the scene has joints of unsupported types")
        Q = np.ascontiguousarray(np.asarray(Q, dtype=np.float64).reshape(-1, self.nq))
        return boxes(Q, tree, (joints, placements, local), AABB_MARGIN_M, self._threads(len(Q)))

    def _threads(self, n_rows: int) -> int:
        """Numba threads for a broad-phase kernel over ``n_rows`` rows (the same answers)."""
        return threads_for(n_rows, self.n_threads)

    def _tree(self) -> _Tree | None:
        """The scene model's joints as arrays for
        :func:`~pipeline.robot.broadphase.geometry_boxes`; None if a joint type is not supported
        (then every row goes to coal)."""
        if self._tree_arrays is None:
            m = self.model
            kinds, axes = np.zeros(m.njoints, dtype=np.int64), np.zeros((m.njoints, 3))
            for j in range(1, m.njoints):
                kind = joint_kind(m.joints[j])
                if kind is None:
                    self._tree_arrays = False
                    return None
                kinds[j], axes[j] = kind
            self._tree_arrays = (
                np.array(m.parents, dtype=np.int64),
                kinds,
                axes,
                np.array([M.homogeneous for M in m.jointPlacements]),
                np.array(m.idx_qs, dtype=np.int64),
            )
        return self._tree_arrays if isinstance(self._tree_arrays, tuple) else None

    @property
    def _local_box(self) -> np.ndarray:
        """(g, 2, 3) metres: each geometry's AABB in its own frame, [min, max]."""
        if self._local is None:
            self._local = local_boxes(self.geom)
        return self._local

    @property
    def _half(self) -> np.ndarray:
        """(g, 3) metres: half extents of the broad phase's oriented boxes (margin included)."""
        return (self._local_box[:, 1] - self._local_box[:, 0]) / 2.0 + AABB_MARGIN_M

    def _combined_pool(self, cats: tuple[str, ...]):
        if cats not in self._combined:
            pairs = [p for c in cats for p in self._pair_sets[_ROBOT[c]]]
            self._combined[cats] = self._pool(pairs)
        return self._combined[cats]

    def _run(self, pool, Q: np.ndarray) -> np.ndarray:
        """(n,) bool: any active pair in collision, for extended configurations Q (n, nq_ext)."""
        if len(pool.getGeometryModels()[0].collisionPairs) == 0:
            return np.zeros(len(Q), dtype=bool)
        # a few rows run in one thread: a parallel region costs more than it shares
        threads = max(1, min(self.n_threads, len(Q) // MIN_ROWS_PER_THREAD))
        out = pin.computeCollisionsInParallel(threads, pool, np.asfortranarray(Q.T), True)
        return np.asarray(out, dtype=bool).reshape(len(Q))

    def shapes_at(
        self, q: np.ndarray, jaw_m: dict[str, float | np.ndarray] | None = None
    ) -> list[tuple[str, str, coal.CollisionGeometry, np.ndarray]]:
        """Every robot, gripper and table shape at one configuration q (nq,) rad, for views.

        Returns [(name, owner, coal shape, world_T_shape (4, 4) metres)]; owner is 'body', an
        arm name or 'table'.
        """
        Q = self.extended_q(np.asarray(q, dtype=np.float64)[None], jaw_m)[0]
        data, gdata = self.model.createData(), self.geom.createData()
        pin.framesForwardKinematics(self.model, data, Q)
        pin.updateGeometryPlacements(self.model, data, self.geom, gdata)
        return [
            (g.name, g.owner, self.geom.geometryObjects[k].geometry, gdata.oMg[k].homogeneous)
            for k, g in enumerate(self.info)
        ]

    def table_body_overlap(self) -> list[str]:
        """Names of the body's (non-arm) geometries that intersect the table box."""
        body = {g.name for g in self.info if g.owner == BODY}
        return [b for b, _ in self.environment_overlaps(self.q_default, ("table",)) if b in body]

    def environment_overlaps(
        self, Q: np.ndarray, owners: tuple[str, ...] = ENVIRONMENT
    ) -> list[tuple[str, str]]:
        """(robot geometry, table or obstacle) name pairs in collision at one extended
        configuration Q (nq_ext,), the body included (which moving checks leave out)."""
        gm = self.geom.clone()
        env = [i for i, g in enumerate(self.info) if g.owner in owners]
        rob = [i for i, g in enumerate(self.info) if g.owner not in (*ENVIRONMENT, "object")]
        pairs = [(i, e) for e in env for i in rob]
        if not pairs:
            return []
        for i, e in pairs:
            gm.addCollisionPair(pin.CollisionPair(i, e))
        gd, data = gm.createData(), self.model.createData()
        pin.computeCollisions(self.model, data, gm, gd, Q, False)
        return [
            (self.info[i].name, self.info[e].name)
            for k, (i, e) in enumerate(pairs)
            if gd.collisionResults[k].isCollision()
        ]

    def colliding_pairs(self, q: np.ndarray, category: str) -> list[tuple[str, str]]:
        """Names of the colliding geometry pairs of one configuration (for debugging / tests)."""
        gm = self.geom.clone()
        for i, j in self._pair_sets[category.split("_")[0]]:
            gm.addCollisionPair(pin.CollisionPair(i, j))
        gd = gm.createData()
        data = self.model.createData()
        Q = self.extended_q(q)[0]
        pin.computeCollisions(self.model, data, gm, gd, Q, False)
        out = []
        for k, cp in enumerate(gm.collisionPairs):
            if gd.collisionResults[k].isCollision():
                out.append((self.info[cp.first].name, self.info[cp.second].name))
        return out


def obstacle_shape(ob: Obstacle) -> coal.CollisionGeometry:
    """The coal shape of an obstacle in its own frame: a box, a cylinder (z axis) or a mesh
    (BVH: its triangles, so a shelf or a bin keeps its hollows)."""
    if ob.kind == "box":
        return coal.Box(*ob.size_m)
    if ob.kind == "cylinder":
        return coal.Cylinder(ob.radius_m, ob.length_m)
    bvh = coal.BVHModelOBBRSS()
    v = np.ascontiguousarray(ob.vertices, dtype=np.float64)
    f = np.ascontiguousarray(ob.faces, dtype=np.int64)
    bvh.beginModel(len(f), len(v))
    bvh.addVertices(v)
    bvh.addTriangles(f)
    bvh.endModel()
    return bvh
