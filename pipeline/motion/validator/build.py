"""How the validator's collision model is made from the URDF: its rigid bodies, shapes and pairs.

What is read from the :class:`~pipeline.robot.robot.Robot` is only its layout (the arm joint
names and their indices into ``q``, the locked joint values, the flange link of each arm and its
``flange_T_tcp``), the gripper description, the table spec, the scene's obstacles and its SRDF
sources; the kinematic tree and every shape come from the URDF by
:mod:`~pipeline.motion.validator.urdf` and :mod:`~pipeline.motion.validator.shapes`.

Pairs (its own adjacency rule): links joined by a joint that never moves in a trajectory (fixed
or locked: every non-arm joint) form one rigid body; the table belongs to the root body. Checked
are all pairs of shapes on different bodies, except bodies joined directly by an arm joint
(parent / child), and except link pairs the robot maker's SRDF disables (``robot.srdf``, parsed
here: the vendor's statement about its real meshes, which the convex hulls here overestimate; the
planner's sampled ``disabled_pairs.txt`` is never read). Where the gripper is the robot's own
hand (its finger joints named in the config), each of its boxes stands for the hand's links
(palm: the flange's; fingers and pads: the fingers'), and a link the SRDF disables against all
of them is not checked against that box. The object is checked against every
robot and gripper shape, the table and the obstacles (which of these count at a state is the
walk's choice: :mod:`~pipeline.motion.validator.walk`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import coal
import numpy as np

from pipeline.motion.validator.shapes import (
    GRIPPER_SHAPES,
    Shape,
    bounding_sphere,
    convex_hull,
    gripper_boxes,
    mesh_model,
    obstacle_geometry,
    points_sphere,
)
from pipeline.motion.validator.urdf import (
    Joint,
    LinkShape,
    default_urdf,
    maker_disabled,
    parse_urdf,
)

if TYPE_CHECKING:
    from pipeline.robot.robot import Robot

SELF, TABLE, ARM, OBJECT = "self_collision", "table_collision", "arm_collision", "object_collision"
BODY_OWNER = "body"


def model_fields(
    robot: Robot,
    object_vertices: np.ndarray,
    urdf_xml: str | None,
    urdf_path: str | Path | None,
    object_faces: np.ndarray | None,
) -> tuple[dict[str, Any], Path]:
    """The fields of a :class:`~pipeline.motion.validator.model.CollisionModel` (by name) and
    the URDF's path; the arguments of its ``for_robot``."""
    path = Path(urdf_path or getattr(robot, "urdf_path", None) or default_urdf(robot.name))
    if urdf_xml is None:
        urdf_xml = path.read_text()
    dirs = tuple(Path(d) for d in getattr(robot, "package_dirs", ())) + (
        path.parent,
        path.parent.parent,
    )
    root, joints, link_shapes = parse_urdf(urdf_xml, path.parent, dirs)
    links = [root] + [j.child for j in joints]
    link_index = {name: i for i, name in enumerate(links)}
    q_source, q_const, arm_joint = _joint_sources(robot, joints)
    body, owner, adjacent = _bodies(joints, link_index, arm_joint)
    shapes: list[Shape] = []
    for ls in link_shapes:
        li = link_index[ls.link]
        shapes.append(
            Shape(ls.name, owner[li], body[li], ls.geometry, *bounding_sphere(ls.geometry))
        )
    flange_link, tcp, first = _add_grippers(robot, shapes, body, link_index)
    table_index = _add_table(robot, shapes, body)
    object_index, obstacle_T = _add_object_and_obstacles(
        robot, shapes, object_vertices, object_faces
    )
    maker = maker_disabled(getattr(robot, "srdf_sources", ()))
    exempt = _hand_exempt(robot, joints, link_shapes, flange_link, links, first, maker)
    pairs, cats = _pairs(
        shapes, link_shapes, adjacent, maker, exempt, table_index, object_index, obstacle_T
    )
    fields = dict(
        arm_names=tuple(robot.arm_names),
        joints=joints,
        link_index=link_index,
        q_source=q_source,
        q_const=q_const,
        shapes=shapes,
        link_of=np.array([link_index[s.link] for s in link_shapes], dtype=np.int64),
        link_T_shape=np.array([s.link_T_shape for s in link_shapes]).reshape(-1, 4, 4),
        flange_link=flange_link,
        flange_T_tcp=tcp,
        grippers={a: robot.grippers[a] for a in robot.arm_names},
        gripper_first=first,
        table=robot.table,
        table_index=table_index,
        object_index=object_index,
        pairs=np.array(pairs, dtype=np.int64).reshape(-1, 2),
        category=np.array(cats, dtype="<U16"),
        obstacle_T=obstacle_T,
    )
    return fields, path


def _joint_sources(
    robot: Robot, joints: list[Joint]
) -> tuple[np.ndarray, np.ndarray, dict[int, str]]:
    """Per URDF joint, its index into the robot's ``q`` (-1: constant), its constant value
    (locked joints; 0 else), and the arm of each arm joint (by joint index)."""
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
    return q_source, q_const, arm_joint


def _bodies(
    joints: list[Joint], link_index: dict[str, int], arm_joint: dict[int, str]
) -> tuple[list[int], list[str], set[frozenset[int]]]:
    """Per link its rigid body and owner (an arm, or the body), and the pairs of bodies joined
    directly by an arm joint."""
    # rigid bodies: links joined by a joint that does not move (every non-arm joint)
    body = list(range(len(link_index)))
    for k, j in enumerate(joints):
        if k not in arm_joint:
            body[link_index[j.child]] = body[link_index[j.parent]]
    owner = [BODY_OWNER] * len(link_index)
    for k, j in enumerate(joints):  # depth-first: a parent's owner is known first
        c, p = link_index[j.child], link_index[j.parent]
        owner[c] = arm_joint.get(k, owner[p])
    adjacent = {
        frozenset((body[link_index[j.parent]], body[link_index[j.child]]))
        for k, j in enumerate(joints)
        if k in arm_joint
    }
    return body, owner, adjacent


def _add_grippers(
    robot: Robot, shapes: list[Shape], body: list[int], link_index: dict[str, int]
) -> tuple[dict[str, int], dict[str, np.ndarray], dict[str, int]]:
    """Appends each arm's five gripper boxes to ``shapes``; returns per arm its flange link,
    flange_T_tcp (4, 4) and the index of its palm in ``shapes``."""
    flange_link, tcp, first = {}, {}, {}
    model = robot.model.model
    for a in robot.arm_names:
        flange = model.frames[robot.arm(a).flange_frame].name
        flange_link[a] = link_index[flange]
        tcp[a] = np.asarray(robot.flange_T_tcp(a), dtype=np.float64)
        sizes, _ = gripper_boxes(robot.grippers[a], np.zeros(1))
        first[a] = len(shapes)
        for name, size in zip(GRIPPER_SHAPES, sizes, strict=True):
            box = coal.Box(*size)
            shapes.append(
                Shape(f"{a}_gripper/{name}", a, body[flange_link[a]], box, *bounding_sphere(box))
            )
    return flange_link, tcp, first


def _hand_exempt(
    robot: Robot,
    joints: list[Joint],
    link_shapes: list[LinkShape],
    flange_link: dict[str, int],
    links: list[str],
    first: dict[str, int],
    maker: set[frozenset[str]],
) -> dict[int, set[str]]:
    """Per gripper box of an arm whose gripper is the robot's own hand (``robot.hand_fingers``:
    its finger joints), the links it is not checked against: those the maker's SRDF disables
    against every link the box stands for (the palm: the flange link and the links fixed below
    it, those with a shape; fingers and pads: the finger joints' subtrees, whose shapes the
    description leaves out)."""
    shaped = {ls.link for ls in link_shapes}
    children: dict[str, list[Joint]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)

    def below(link: str, fixed_only: bool) -> set[str]:
        out, todo = {link}, [link]
        while todo:
            for j in children.get(todo.pop(), []):
                if (j.kind == "fixed" or not fixed_only) and j.child not in out:
                    out.add(j.child)
                    todo.append(j.child)
        return out

    exempt: dict[int, set[str]] = {}
    by_name = {j.name: j for j in joints}
    for a, fingers in getattr(robot, "hand_fingers", {}).items():
        finger = set().union(*(below(by_name[f].child, False) for f in fingers if f in by_name))
        palm = below(links[flange_link[a]], True) - finger
        named = {n for p in maker for n in p}
        for k, name in enumerate(GRIPPER_SHAPES):
            stands = palm & shaped if name == "palm" else finger
            if stands:
                exempt[first[a] + k] = {
                    n for n in named - stands if all(frozenset((s, n)) in maker for s in stands)
                }
    return exempt


def _add_table(robot: Robot, shapes: list[Shape], body: list[int]) -> int:
    """Appends the table box to ``shapes`` (on the root body); its index, -1 without a table."""
    if robot.table is None:
        return -1
    t = robot.table
    box = coal.Box(*t.size_xy_m, t.thickness_m)
    shapes.append(Shape("table", "table", body[0], box, *bounding_sphere(box)))
    return len(shapes) - 1


def _add_object_and_obstacles(
    robot: Robot,
    shapes: list[Shape],
    object_vertices: np.ndarray,
    object_faces: np.ndarray | None,
) -> tuple[int, dict[int, np.ndarray]]:
    """Appends the object and the scene's obstacles to ``shapes``; returns the object's index
    and per obstacle its index -> world_T (4, 4)."""
    if object_faces is None:
        obj = convex_hull(object_vertices)
        sphere = bounding_sphere(obj)
    else:
        obj = mesh_model(object_vertices, object_faces)
        sphere = points_sphere(object_vertices)
    object_index = len(shapes)
    shapes.append(Shape("object", "object", -1, obj, *sphere))
    obstacle_T: dict[int, np.ndarray] = {}
    for ob in robot.obstacles:  # the scene's, from their plain description
        geom, o_sphere = obstacle_geometry(ob)
        obstacle_T[len(shapes)] = np.asarray(ob.world_T, dtype=np.float64)
        shapes.append(Shape(f"obstacle/{ob.name}", "obstacle", -2, geom, *o_sphere))
    return object_index, obstacle_T


def _pairs(
    shapes: list[Shape],
    link_shapes: list[LinkShape],
    adjacent: set[frozenset[int]],
    maker: set[frozenset[str]],
    exempt: dict[int, set[str]],
    table_index: int,
    object_index: int,
    obstacle_T: dict[int, np.ndarray],
) -> tuple[list[tuple[int, int]], list[str]]:
    """The checked shape pairs (the module docstring's rule) and their categories."""
    pairs: list[tuple[int, int]] = []
    cats: list[str] = []
    robot_shapes = [
        i for i, sh in enumerate(shapes) if sh.owner not in ("table", "object", "obstacle")
    ]
    shape_link = [ls.link for ls in link_shapes]
    for ii, i in enumerate(robot_shapes):
        for i2 in robot_shapes[ii + 1 :]:
            sa, sb = shapes[i], shapes[i2]
            if sa.body == sb.body or frozenset((sa.body, sb.body)) in adjacent:
                continue
            if i2 < len(shape_link) and frozenset((shape_link[i], shape_link[i2])) in maker:
                continue  # the robot maker's SRDF: these links never touch
            if i < len(shape_link) and shape_link[i] in exempt.get(i2, ()):
                continue  # ... nor the hand's links that this gripper box models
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
    return pairs, cats
