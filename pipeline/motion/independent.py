"""The validator's own collision model of robot, grippers, table and object (not the planner's).

Nothing here comes from :mod:`pipeline.robot.collision` (its pools, pair filter or disabled-pairs
file) nor from pinocchio's URDF loader: the URDF text is parsed here, its kinematic tree is
evaluated by a batched numpy forward kinematics, and every shape is a coal object made here.
What is read from the :class:`~pipeline.robot.robot.Robot` is only its layout (the arm joint
names and their indices into ``q``, the locked joint values, the flange link of each arm and its
``flange_T_tcp``), the gripper description and the table spec.

================  ==============================================================================
shape             built from
================  ==============================================================================
robot links       the URDF's ``<collision>`` elements: box, cylinder (a ``capsule...``-named one
                  is a capsule, as the project's URDFs mean), sphere, mesh (its convex hull)
gripper           five boxes per arm (palm, fingers, pads) from the gripper's sizes, the pads and
                  fingers placed for each state's jaw opening (``Trajectory.jaw_m``)
table             a box from the robot's table spec
object            the object's triangle mesh (BVH), or the convex hull of its vertices when no
                  faces are given (conservative for a non-convex object)
================  ==============================================================================

Pairs (its own adjacency rule): links joined by a joint that never moves in a trajectory (fixed
or locked: every non-arm joint) form one rigid body; the table belongs to the root body. Checked
are all pairs of shapes on different bodies, except bodies joined directly by an arm joint
(parent / child), except link pairs the robot maker's SRDF disables (``robot.srdf``, parsed
here: the vendor's statement about its real meshes, which the convex hulls here overestimate; the
planner's sampled ``disabled_pairs.txt`` is never read), and except pairs that collide at the
home configuration with open jaws -- those are listed in :attr:`CollisionModel.home_colliding`
and reported as a warning, never dropped silently. The object is checked against every robot
and gripper shape but the holding gripper(s), and (held) against the table unless its lowest
point is within ``rest_tol_m`` of the table top (lifted from / put down on it); a resting object
is not checked against the table.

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
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import coal
import numba as nb
import numpy as np
from scipy.spatial import ConvexHull

if TYPE_CHECKING:
    from pipeline.robot.robot import Robot

log = logging.getLogger(__name__)

SELF, TABLE, ARM, OBJECT = "self_collision", "table_collision", "arm_collision", "object_collision"
BODY_OWNER = "body"
URDF_DIR = Path("data/raw/robots")  # <name>/<name>.urdf when the Robot does not say


# ---------------------------------------------------------------------------- URDF
@dataclass(frozen=True)
class Joint:
    name: str
    kind: str  # revolute | continuous | prismatic | fixed (others: fixed)
    parent: str
    child: str
    parent_T_joint: np.ndarray  # (4, 4) metres
    axis: np.ndarray  # (3,) unit, in the joint frame
    mimic: tuple[str, float, float] | None  # (joint, multiplier, offset)


@dataclass(frozen=True)
class LinkShape:
    link: str
    name: str
    geometry: coal.CollisionGeometry
    link_T_shape: np.ndarray  # (4, 4) metres


def _origin(el: ET.Element | None) -> np.ndarray:
    T = np.eye(4)
    if el is None:
        return T
    xyz = [float(v) for v in el.get("xyz", "0 0 0").split()]
    r, p, y = (float(v) for v in el.get("rpy", "0 0 0").split())
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    T[:3, :3] = [  # Rz(yaw) Ry(pitch) Rx(roll)
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    T[:3, 3] = xyz
    return T


def convex_hull(points: np.ndarray) -> coal.Convex:
    """A coal convex polytope: the hull of points (k, 3) metres."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    hull = ConvexHull(pts)
    used = np.unique(hull.simplices)
    remap = np.full(len(pts), -1)
    remap[used] = np.arange(len(used))
    vs = coal.StdVec_Vec3s()
    for v in pts[used]:
        vs.append(v)
    tris = coal.StdVec_Triangle()
    for f in remap[hull.simplices]:
        tris.append(coal.Triangle(int(f[0]), int(f[1]), int(f[2])))
    return coal.Convex(vs, tris)


def _mesh_path(filename: str, urdf_dir: Path, package_dirs: tuple[Path, ...]) -> Path:
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        for d in package_dirs:
            for cand in (d / rest, d / rest.split("/", 1)[-1]):
                if cand.is_file():
                    return cand
        raise FileNotFoundError(f"{filename}: not found under {[str(d) for d in package_dirs]}")
    path = Path(filename.removeprefix("file://"))
    return path if path.is_absolute() else urdf_dir / path


def _geometry(
    col: ET.Element, urdf_dir: Path, package_dirs: tuple[Path, ...]
) -> coal.CollisionGeometry:
    g = col.find("geometry")
    shape = g[0] if g is not None and len(g) else None
    if shape is None:
        raise ValueError("a <collision> without geometry")
    if shape.tag == "box":
        return coal.Box(*(float(v) for v in shape.get("size", "").split()))
    if shape.tag == "sphere":
        return coal.Sphere(float(shape.get("radius", "0")))
    if shape.tag == "cylinder":
        r, length = float(shape.get("radius", "0")), float(shape.get("length", "0"))
        if col.get("name", "").startswith("capsule"):
            return coal.Capsule(r, length)
        return coal.Cylinder(r, length)
    if shape.tag == "mesh":
        import trimesh

        path = _mesh_path(shape.get("filename", ""), urdf_dir, package_dirs)
        scale = np.array([float(v) for v in shape.get("scale", "1 1 1").split()])
        mesh: Any = trimesh.load(path, force="mesh")
        return convex_hull(np.asarray(mesh.vertices) * scale)
    raise ValueError(f"unsupported collision geometry <{shape.tag}>")


def parse_urdf(
    urdf_xml: str, urdf_dir: Path = Path("."), package_dirs: tuple[Path, ...] = ()
) -> tuple[str, list[Joint], list[LinkShape]]:
    """(root link, joints in depth-first order from the root, collision shapes) of a URDF."""
    root = ET.fromstring(urdf_xml)
    joints = {}
    for j in root.findall("joint"):
        ax = j.find("axis")
        axis = np.array(
            [float(v) for v in ("1 0 0" if ax is None else ax.get("xyz", "1 0 0")).split()]
        )
        m = j.find("mimic")
        mimic = None
        if m is not None:
            mimic = (
                m.get("joint", ""),
                float(m.get("multiplier", "1")),
                float(m.get("offset", "0")),
            )
        kind = j.get("type", "fixed")
        joints[j.find("child").get("link")] = Joint(  # type: ignore[union-attr]
            j.get("name", ""),
            kind if kind in ("revolute", "continuous", "prismatic") else "fixed",
            j.find("parent").get("link", ""),  # type: ignore[union-attr]
            j.find("child").get("link", ""),  # type: ignore[union-attr]
            _origin(j.find("origin")),
            axis / (np.linalg.norm(axis) or 1.0),  # a fixed joint may say axis 0 0 0
            mimic,
        )
    links = [link.get("name", "") for link in root.findall("link")]
    roots = [name for name in links if name not in joints]
    if len(roots) != 1:
        raise ValueError(f"a URDF needs one root link, got: {', '.join(roots)}")
    children: dict[str, list[Joint]] = {}
    for jt in joints.values():
        children.setdefault(jt.parent, []).append(jt)
    order, stack = [], [roots[0]]
    while stack:
        link = stack.pop()
        for jt in reversed(children.get(link, [])):
            order.append(jt)
            stack.append(jt.child)
    shapes = []
    for el in root.findall("link"):
        for k, col in enumerate(el.findall("collision")):
            name = f"{el.get('name')}/{col.get('name') or k}"
            shapes.append(
                LinkShape(
                    el.get("name", ""),
                    name,
                    _geometry(col, urdf_dir, package_dirs),
                    _origin(col.find("origin")),
                )
            )
    return roots[0], order, shapes


def _axis_motion(kind: str, axis: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(n, 4, 4) joint motions for joint values v (n,) rad or metres."""
    n = len(v)
    M = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    if kind == "prismatic":
        M[:, :3, 3] = v[:, None] * axis
    elif kind in ("revolute", "continuous"):
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        s, c = np.sin(v)[:, None, None], np.cos(v)[:, None, None]
        M[:, :3, :3] = np.eye(3) + s * K + (1.0 - c) * (K @ K)
    return M


# ---------------------------------------------------------------------------- gripper
def gripper_boxes(g: Any, jaw_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The five boxes of a parallel gripper in its TCP frame (the convention of
    :mod:`pipeline.robot.gripper`'s docstring, re-derived from the sizes): sizes (5, 3) m, and
    tcp_T_box (n, 5, 4, 4) m for jaw openings jaw_m (n,) m. Order: palm, finger +y, finger -y,
    pad +y, pad -y."""
    w = np.asarray(jaw_m, dtype=np.float64).reshape(-1)
    fing = (g.finger_width_m, g.finger_thickness_m, g.finger_length_m)
    pad = (g.pad_width_m, g.pad_thickness_m, g.pad_length_m)
    sizes = np.array([tuple(g.palm_size_m), fing, fing, pad, pad], dtype=np.float64)
    tip = g.pad_length_m / 2.0
    T = np.broadcast_to(np.eye(4), (len(w), 5, 4, 4)).copy()
    T[:, 0, 2, 3] = tip - g.finger_length_m - g.palm_size_m[2] / 2.0
    for k, sign in ((1, 1.0), (2, -1.0)):
        T[:, k, 1, 3] = sign * (w / 2 + g.pad_thickness_m + g.finger_thickness_m / 2)
        T[:, k, 2, 3] = tip - g.finger_length_m / 2.0
    for k, sign in ((3, 1.0), (4, -1.0)):
        T[:, k, 1, 3] = sign * (w / 2 + g.pad_thickness_m / 2)
    return sizes, T


# ---------------------------------------------------------------------------- the model
def mesh_model(vertices: np.ndarray, faces: np.ndarray) -> coal.BVHModelOBBRSS:
    """A coal triangle mesh (BVH) of vertices (k, 3) metres and faces (f, 3): the object's own
    surface, not a convex stand-in. Its distances are to the surface; a part can only get
    inside by crossing it, which the dense interpolation sees as a negative distance."""
    bvh = coal.BVHModelOBBRSS()
    v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    bvh.beginModel(len(f), len(v))
    bvh.addVertices(v)
    bvh.addTriangles(f)
    bvh.endModel()
    return bvh


def _obstacle_geometry(ob: Any) -> tuple[coal.CollisionGeometry, tuple[np.ndarray, float]]:
    """A scene obstacle (:class:`~pipeline.robot.obstacles.Obstacle`, plain data) as a coal
    shape in its own frame and its bounding sphere."""
    if ob.kind == "box":
        box = coal.Box(*ob.size_m)
        return box, _sphere(box)
    if ob.kind == "cylinder":
        cyl = coal.Cylinder(ob.radius_m, ob.length_m)
        return cyl, _sphere(cyl)
    return mesh_model(ob.vertices, ob.faces), _points_sphere(ob.vertices)


def _points_sphere(points: np.ndarray) -> tuple[np.ndarray, float]:
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    c = (pts.min(axis=0) + pts.max(axis=0)) / 2.0
    return c, float(np.linalg.norm(pts - c, axis=1).max())


def _sphere(geom: coal.CollisionGeometry) -> tuple[np.ndarray, float]:
    """A bounding sphere (centre in the shape frame (3,), radius) of a coal shape, metres."""
    if isinstance(geom, coal.Box):
        return np.zeros(3), float(np.linalg.norm(geom.halfSide))
    if isinstance(geom, coal.Sphere):
        return np.zeros(3), float(geom.radius)
    if isinstance(geom, coal.Capsule):
        return np.zeros(3), float(geom.halfLength + geom.radius)
    if isinstance(geom, coal.Cylinder):
        return np.zeros(3), float(np.hypot(geom.halfLength, geom.radius))
    pts = np.asarray(geom.points())
    c = (pts.min(axis=0) + pts.max(axis=0)) / 2.0
    return c, float(np.linalg.norm(pts - c, axis=1).max())


def _tf(T: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


@dataclass
class Shape:
    name: str
    owner: str  # "body", an arm name, "table" or "object"
    body: int  # rigid body (-1: the object)
    geometry: coal.CollisionGeometry
    centre: np.ndarray  # bounding sphere centre, shape frame
    radius: float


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
        path = Path(urdf_path or getattr(robot, "urdf_path", None) or _default_urdf(robot.name))
        if urdf_xml is None:
            urdf_xml = path.read_text()
        dirs = tuple(Path(d) for d in getattr(robot, "package_dirs", ())) + (
            path.parent,
            path.parent.parent,
        )
        root, joints, link_shapes = parse_urdf(urdf_xml, path.parent, dirs)
        links = [root] + [j.child for j in joints]
        link_index = {name: i for i, name in enumerate(links)}
        jidx = {j.name: k for k, j in enumerate(joints)}
        q_source = np.full(len(joints), -1)
        q_const = np.zeros(len(joints))
        arm_joint: dict[int, str] = {}
        for a in robot.arm_names:
            arm = robot.arm(a)
            for name, i in zip(arm.joints, arm.q_idx, strict=True):
                q_source[jidx[name]] = int(i)
                arm_joint[jidx[name]] = a
        for name, v in robot.model.locked.items():
            if name in jidx:
                q_const[jidx[name]] = float(v)
        # rigid bodies: links joined by a joint that does not move (every non-arm joint)
        body = list(range(len(links)))
        for k, j in enumerate(joints):
            if k not in arm_joint:
                body[link_index[j.child]] = body[link_index[j.parent]]
        owner = [BODY_OWNER] * len(links)
        for k, j in enumerate(joints):  # depth-first: a parent's owner is known first
            c, p = link_index[j.child], link_index[j.parent]
            owner[c] = arm_joint.get(k, owner[p])
        adjacent = {
            frozenset((body[link_index[j.parent]], body[link_index[j.child]]))
            for k, j in enumerate(joints)
            if k in arm_joint
        }
        shapes: list[Shape] = []
        for ls in link_shapes:
            li = link_index[ls.link]
            shapes.append(Shape(ls.name, owner[li], body[li], ls.geometry, *_sphere(ls.geometry)))
        flange_link, tcp, first = {}, {}, {}
        model = robot.model.model
        for a in robot.arm_names:
            flange = model.frames[robot.arm(a).flange_frame].name
            flange_link[a] = link_index[flange]
            tcp[a] = np.asarray(robot.flange_T_tcp(a), dtype=np.float64)
            sizes, _ = gripper_boxes(robot.grippers[a], np.zeros(1))
            first[a] = len(shapes)
            for name, size in zip(
                ("palm", "finger+y", "finger-y", "pad+y", "pad-y"), sizes, strict=True
            ):
                box = coal.Box(*size)
                shapes.append(
                    Shape(f"{a}_gripper/{name}", a, body[flange_link[a]], box, *_sphere(box))
                )
        table_index = -1
        if robot.table is not None:
            t = robot.table
            table_index = len(shapes)
            box = coal.Box(*t.size_xy_m, t.thickness_m)
            shapes.append(Shape("table", "table", body[0], box, *_sphere(box)))
        if object_faces is None:
            obj = convex_hull(object_vertices)
            sphere = _sphere(obj)
        else:
            obj = mesh_model(object_vertices, object_faces)
            sphere = _points_sphere(object_vertices)
        object_index = len(shapes)
        shapes.append(Shape("object", "object", -1, obj, *sphere))
        obstacle_T: dict[int, np.ndarray] = {}
        for ob in robot.obstacles:  # the scene's, from their plain description
            geom, o_sphere = _obstacle_geometry(ob)
            obstacle_T[len(shapes)] = np.asarray(ob.world_T, dtype=np.float64)
            shapes.append(Shape(f"obstacle/{ob.name}", "obstacle", -2, geom, *o_sphere))
        pairs: list[tuple[int, int]] = []
        cats: list[str] = []
        robot_shapes = [
            i for i, sh in enumerate(shapes) if sh.owner not in ("table", "object", "obstacle")
        ]
        maker = _maker_disabled(getattr(robot, "srdf_sources", ()))
        shape_link = [ls.link for ls in link_shapes]
        for ii, i in enumerate(robot_shapes):
            for i2 in robot_shapes[ii + 1 :]:
                sa, sb = shapes[i], shapes[i2]
                if sa.body == sb.body or frozenset((sa.body, sb.body)) in adjacent:
                    continue
                if i2 < len(shape_link) and frozenset((shape_link[i], shape_link[i2])) in maker:
                    continue  # the robot maker's SRDF: these links never touch
                arms = {sa.owner, sb.owner} - {BODY_OWNER}
                pairs.append((i, i2))
                cats.append(ARM if len(arms) == 2 else SELF)
            if table_index >= 0 and shapes[i].body != shapes[table_index].body:
                pairs.append((i, table_index))
                cats.append(TABLE)
            for o in obstacle_T:
                pairs.append((i, o))
                cats.append(TABLE)
        for i in robot_shapes + ([table_index] if table_index >= 0 else []) + list(obstacle_T):
            pairs.append((i, object_index))
            cats.append(OBJECT)
        out = cls(
            tuple(robot.arm_names),
            joints,
            link_index,
            q_source,
            q_const,
            shapes,
            np.array([link_index[s.link] for s in link_shapes], dtype=np.int64),
            np.array([s.link_T_shape for s in link_shapes]).reshape(-1, 4, 4),
            flange_link,
            tcp,
            {a: robot.grippers[a] for a in robot.arm_names},
            first,
            robot.table,
            table_index,
            object_index,
            np.array(pairs, dtype=np.int64).reshape(-1, 2),
            np.array(cats, dtype="<U16"),
            obstacle_T=obstacle_T,
        )
        out._consistent_with(robot, path)
        out._drop_home_collisions(robot)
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
                self.shapes[i].geometry, _tf(T[i]), self.shapes[j].geometry, _tf(T[j]), req, res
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
                T = T @ _axis_motion(j.kind, j.axis, v)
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

    def motion_bounds(self, T: np.ndarray, c: np.ndarray) -> np.ndarray:
        """(m, P) for each pair, how far its two shapes may have moved towards each other
        since the first state, cumulated over consecutive states: each shape's bounding-sphere
        centre displacement + rotation angle x radius (no point of it moves farther)."""
        radius = np.array([s.radius for s in self.shapes])
        R = T[:, :, :3, :3]
        cos = (np.einsum("msij,msij->ms", R[1:], R[:-1]) - 1.0) / 2.0
        dc = np.diff(c, axis=0)
        step = np.sqrt(np.einsum("msk,msk->ms", dc, dc)) + np.arccos(np.clip(cos, -1, 1)) * radius
        cum = np.concatenate([np.zeros((1, len(self.shapes))), np.cumsum(step, axis=0)])
        return cum[:, self.pairs[:, 0]] + cum[:, self.pairs[:, 1]]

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
        cum = self.motion_bounds(T, c)
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        cache: dict[tuple[int, int], coal.Transform3s] = {}

        def tf(s: int, k: int) -> coal.Transform3s:
            if (s, k) not in cache:
                cache[s, k] = _tf(T[s, k])
            return cache[s, k]

        pairs = self.pairs.tolist()

        def dist(s: int, p: int) -> float:
            i, j = pairs[p]
            res.clear()
            return float(self._functors[p](tf(s, i), tf(s, j), req, res))

        exact = np.full(lb.shape, np.nan)
        near = lb < exact_within_m
        for p in (int(v) for v in np.flatnonzero(near.any(axis=0))):
            cand = np.flatnonzero(near[:, p])
            reach = cum[cand, p]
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


def _maker_disabled(sources: tuple[tuple[str, str], ...]) -> set[frozenset[str]]:
    """Link pairs the robot maker's SRDFs disable (``<disable_collisions>``), parsed here;
    sources: (SRDF path, prefix of its links in the robot).

    The vendor's statement about its own links (computed on its real meshes), not the
    planner's sampled filter (``disabled_pairs.txt``), which is never read here."""
    out = set()
    for path, prefix in sources:
        root = ET.fromstring(Path(path).read_text())
        out |= {
            frozenset((prefix + e.get("link1", ""), prefix + e.get("link2", "")))
            for e in root.iter("disable_collisions")
            if e.get("link1") and e.get("link2")
        }
    return out


def _default_urdf(name: str) -> Path:
    return URDF_DIR / name / f"{name}.urdf"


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
