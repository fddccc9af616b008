"""The validator's coal shapes and their bounding spheres, made here from plain data.

================  ==============================================================================
shape             built from
================  ==============================================================================
robot links       the URDF's ``<collision>`` elements (:mod:`~pipeline.motion.validator.urdf`)
gripper           five boxes per arm (palm, fingers, pads) from the gripper's sizes, the pads and
                  fingers placed for each state's jaw opening (:func:`gripper_boxes`)
table             a box from the robot's table spec
object            the object's triangle mesh (BVH, :func:`mesh_model`), or the convex hull of its
                  vertices when no faces are given (conservative for a non-convex object)
obstacles         a scene's boxes, cylinders and meshes, from their plain description
================  ==============================================================================

Every shape has a bounding sphere (centre in its own frame, radius): the lower bounds on pair
distances of :meth:`~pipeline.motion.validator.model.CollisionModel.lower_bounds` start there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import coal
import numpy as np
from scipy.spatial import ConvexHull

GRIPPER_SHAPES = ("palm", "finger+y", "finger-y", "pad+y", "pad-y")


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


def obstacle_geometry(ob: Any) -> tuple[coal.CollisionGeometry, tuple[np.ndarray, float]]:
    """A scene obstacle (:class:`~pipeline.robot.obstacles.Obstacle`, plain data) as a coal
    shape in its own frame and its bounding sphere."""
    if ob.kind == "box":
        box = coal.Box(*ob.size_m)
        return box, bounding_sphere(box)
    if ob.kind == "cylinder":
        cyl = coal.Cylinder(ob.radius_m, ob.length_m)
        return cyl, bounding_sphere(cyl)
    return mesh_model(ob.vertices, ob.faces), points_sphere(ob.vertices)


def points_sphere(points: np.ndarray) -> tuple[np.ndarray, float]:
    """A bounding sphere (centre (3,), radius) of points (n, 3), metres, centred on their
    bounding box."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    c = (pts.min(axis=0) + pts.max(axis=0)) / 2.0
    return c, float(np.linalg.norm(pts - c, axis=1).max())


def bounding_sphere(geom: coal.CollisionGeometry) -> tuple[np.ndarray, float]:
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


def coal_tf(T: np.ndarray) -> coal.Transform3s:
    """A rigid transform (4, 4) as a coal ``Transform3s``."""
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


@dataclass
class Shape:
    """One collision shape: its owner and rigid body, coal geometry and bounding sphere
    (shape frame, metres)."""

    name: str
    owner: str  # "body", an arm name, "table" or "object"
    body: int  # rigid body (-1: the object)
    geometry: coal.CollisionGeometry
    centre: np.ndarray  # bounding sphere centre, shape frame
    radius: float
