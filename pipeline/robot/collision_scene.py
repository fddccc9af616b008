"""The collision scene's core: the robot, its grippers, the table, obstacles and object joints
as one pinocchio model with coal geometry, its collision pools and its broad-phase boxes.

The scene extends the robot's reduced model with joints that carry per-row data, so a whole
batch goes to coal in ``pinocchio.computeCollisionsInParallel`` calls (per category, or per
geometry pair after the broad phase), never one Python call per row:

* per gripper arm two prismatic finger joints (left finger along the TCP's +y, right along -y)
  whose value is half the jaw width: the pads and fingers follow each row's opening;
* three free-flyer joints for an object: in the world (on the table), held by the right TCP,
  held by the left TCP (their ``q`` is the object pose, ``world_T_obj`` or ``tcp_T_obj``).

Extended ``q`` = [robot q (nq) | finger q (2 per arm) | 3 x 7 object q (xyz, quaternion xyzw)]
(:meth:`SceneGeometry.extended_q`). Each robot category has its own set of collision pairs
(self: an arm with itself and with the body, minus adjacent and disabled pairs; table: arm and
gripper vs table and obstacles; arm: right arm + gripper vs left arm + gripper), made into
pools of ``n_threads`` (model, geometry) copies (:meth:`SceneGeometry._pool`); no contacts are
computed. :meth:`SceneGeometry.world_boxes` gives every geometry's broad-phase boxes
(:mod:`pipeline.robot.broadphase`). The object pools are in
:mod:`pipeline.robot.collision_objects`, the checks pair by pair in
:mod:`pipeline.robot.collision_pairs`, the checks themselves in :mod:`pipeline.robot.collision`.
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from pipeline.robot.broadphase import AABB_MARGIN_M, boxes, joint_kind, local_boxes, threads_for
from pipeline.robot.gjk import boolean_requests
from pipeline.robot.gripper import SHAPE_NAMES, Gripper, gripper_boxes, tcp_T_shapes
from pipeline.robot.model import BODY, RobotModel
from pipeline.robot.obstacles import Obstacle
from pipeline.robot.rotation import as_quat
from pipeline.robot.threads import MIN_ROWS_PER_THREAD

log = logging.getLogger(__name__)

# the robot categories' statuses -> their pair sets
ROBOT_PAIR_SETS = {"self_collision": "self", "table_collision": "table", "arm_collision": "arm"}
STATUS_DTYPE = "<U16"
OBJECT_MODES = ("world", "right", "left")
ENVIRONMENT = ("table", "obstacle")  # fixed world geometry: the table_collision category
_FINGER_SIDE = {"finger_left": 0, "pad_left": 0, "finger_right": 1, "pad_right": 1}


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
    link: str  # link name (gripper shapes: mounted_gripper_link, "<arm>_gripper")
    body: int  # joint id of the moving body in the robot model (0: fixed)
    exempt: frozenset[str] = frozenset()  # a robot hand's box: links it is never checked against


def mounted_gripper_link(arm: str, robot_links: set[str]) -> str:
    """The link name of the shapes of the gripper mounted on ``arm``: ``<arm>_gripper``, unless
    the robot's own description has a link (or frame) of that name, as published robots often
    do, geometry-less and with SRDF entries (``left_gripper``-``right_gripper`` disabled):
    those would then silently apply to the mounted gripper and skip its checks. Then
    ``<arm>_gripper_mounted`` (``_mounted2``, ... while taken), with a warning."""
    name = f"{arm}_gripper"
    if name not in robot_links:
        return name
    k, out = 1, f"{name}_mounted"
    while out in robot_links:
        k += 1
        out = f"{name}_mounted{k}"
    _warn_renamed(name, arm, out)
    return out


@functools.cache
def _warn_renamed(name: str, arm: str, out: str) -> None:
    """Once a process: the mounted gripper's shapes took another name than ``name``."""
    log.warning(
        "the robot's description has a link '%s', the planner's name for the gripper mounted "
        "on the %s arm: its shapes are named '%s', so the SRDF's and disabled_pairs' entries "
        "of '%s' (the description's link) do not apply to them",
        name,
        arm,
        out,
        name,
    )


def _se3(T: np.ndarray) -> pin.SE3:
    return pin.SE3(np.asarray(T, dtype=np.float64))


class SceneGeometry:
    """The robot with grippers, table, obstacles and object joints, as one pinocchio model with
    its geometry; the collision pools and broad-phase boxes over it (the base of
    :class:`~pipeline.robot.collision.CollisionScene`).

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
        self.gripper_link: dict[str, str] = {}  # arm -> the link name of its gripper's shapes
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
            links = {f.name for f in rm.model.frames if f.type == pin.FrameType.BODY}
            link = mounted_gripper_link(arm_name, links)
            self.gripper_link[arm_name] = link
            for name, box, T0 in zip(SHAPE_NAMES, gripper_boxes(grip), tcp_T_shape0, strict=True):
                gname = f"{arm_name}_gripper_{name}"
                if name in _FINGER_SIDE:
                    parent = side_joint[_FINGER_SIDE[name]]
                    go = pin.GeometryObject(gname, parent, _se3(T0), box)
                    self._finger_geoms.setdefault(arm_name, set()).add(len(self.info))
                else:
                    go = pin.GeometryObject(gname, joint, _se3(joint_T_tcp @ T0), box)
                self._gripper_geoms.add(len(self.info))
                exempt = rm.gripper_exempt.get(arm_name, {}).get(name, frozenset())
                self._add(go, _Geom(gname, arm_name, link, joint, exempt))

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
        if b.link in a.exempt or a.link in b.exempt:  # the maker's word on the hand's links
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

    def _combined_pool(self, cats: tuple[str, ...]):
        if cats not in self._combined:
            pairs = [p for c in cats for p in self._pair_sets[ROBOT_PAIR_SETS[c]]]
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
