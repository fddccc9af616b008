"""Batched collision checks in C++: pinocchio geometry pools over coal primitives.

The collision scene extends the robot's reduced model with joints that carry per-row data, so a
whole batch is one ``pinocchio.computeCollisionsInParallel`` call per category:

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
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from pipeline.geometry.obstacles import Obstacle
from pipeline.robot.gripper import SHAPE_NAMES, Gripper, convex_shape, gripper_boxes, tcp_T_shapes
from pipeline.robot.model import BODY, RobotModel
from pipeline.vocab import COLLISIONS as CATEGORIES
from pipeline.vocab import OK

"""Collision statuses in priority order: a row gets the first one that applies."""
_ROBOT = {"self_collision": "self", "table_collision": "table", "arm_collision": "arm"}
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
        self._objects: dict[tuple[str, str, bool], object] = {}
        self._object_parts: dict[str, list[coal.Convex]] = {}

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
                else:
                    go = pin.GeometryObject(gname, joint, _se3(joint_T_tcp @ T0), box)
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
        for gd in pool.getGeometryDatas():
            for req in gd.collisionRequests:
                req.enable_contact = False
                req.security_margin = 0.0
        return pool

    # ------------------------------------------------------------------ objects
    def add_object(self, name: str, parts: list[tuple[np.ndarray, np.ndarray]]) -> None:
        """Register an object by its convex parts (object frame): vertices (k, 3) m, faces."""
        if name not in self._object_parts:
            self._object_parts[name] = [convex_shape(v, f) for v, f in parts]

    def _object_pool(self, name: str, mode: str, vs_table: bool):
        key = (name, mode, vs_table)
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
                pairs += [(i, first + k) for k in range(len(self._object_parts[name]))]
            self._objects[key] = self._pool(pairs, geom)
        return self._objects[key]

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
            T = np.broadcast_to(np.asarray(T, dtype=np.float64).reshape(-1, 4, 4), (n, 4, 4))
            i = self.object_q[mode]
            Q[:, i : i + 3] = T[:, :3, 3]
            Q[:, i + 3 : i + 7] = Rotation.from_matrix(T[:, :3, :3]).as_quat()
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
        if robot_cats:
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
            if len(todo):
                pool = self._object_pool(obj, pose[0], object_vs_table)
                sub = self._run(pool, Q[todo])
                code[todo[sub]] = CATEGORIES.index("object_collision") + 1
        names = np.array((OK, *CATEGORIES), dtype=STATUS_DTYPE)
        return names[code]

    def _combined_pool(self, cats: tuple[str, ...]):
        if cats not in self._combined:
            pairs = [p for c in cats for p in self._pair_sets[_ROBOT[c]]]
            self._combined[cats] = self._pool(pairs)
        return self._combined[cats]

    def _run(self, pool, Q: np.ndarray) -> np.ndarray:
        """(n,) bool: any active pair in collision, for extended configurations Q (n, nq_ext)."""
        if len(pool.getGeometryModels()[0].collisionPairs) == 0:
            return np.zeros(len(Q), dtype=bool)
        out = pin.computeCollisionsInParallel(self.n_threads, pool, np.asfortranarray(Q.T), True)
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
