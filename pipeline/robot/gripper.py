"""Parallel-jaw grippers described by data, and their coal collision geometry.

TCP frame convention (every gripper, every stage):

* origin: the tool centre point, midway between the two finger pads (jaw centre) and at the
  middle of the pads' length;
* ``z`` = approach axis, pointing from the palm towards the object;
* ``y`` = closing axis: the two pads move along ``±y`` and their contact faces lie in the planes
  ``y = ±jaw_width / 2``;
* ``x = y × z`` (right-handed), along the pads' width.

Geometry, in the TCP frame, for an opening ``jaw_width_m = w``:

* pads: boxes ``pad_width × pad_thickness × pad_length`` (x, y, z) centred at
  ``(0, ±(w/2 + pad_thickness/2), 0)``;
* fingers: boxes ``finger_width × finger_thickness × finger_length`` behind the pads along ``y``,
  centred at ``y = ±(w/2 + pad_thickness + finger_thickness/2)``, their tips flush with the pads'
  tips at ``z = +pad_length/2``;
* palm: a box ``palm_size`` whose front face (towards the object) is at the fingers' base
  ``z = pad_length/2 - finger_length``.

``flange_T_tcp`` places the TCP frame in the arm's flange frame (xyz + rpy from the config).
The module is pure: build a :class:`Gripper` from a ``GripperConfig`` with
:meth:`Gripper.from_config` (or directly) and pass it around.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from pipeline.errors import ConfigError
from pipeline.robot.gjk import boolean_requests
from pipeline.robot.rotation import as_quat

SHAPE_NAMES = ("palm", "finger_left", "finger_right", "pad_left", "pad_right")
"""Order of the shapes returned by :func:`gripper_geometry` (left = ``+y``, right = ``-y``)."""


@dataclass(frozen=True)
class Gripper:
    """A parallel-jaw gripper; lengths in metres, angles in radians (see the module docstring)."""

    name: str
    stroke_min_m: float
    stroke_max_m: float
    pad_width_m: float
    pad_length_m: float
    pad_thickness_m: float
    finger_length_m: float
    finger_thickness_m: float
    finger_width_m: float
    palm_size_m: tuple[float, float, float]
    flange_T_tcp_xyz: tuple[float, float, float]
    flange_T_tcp_rpy: tuple[float, float, float]
    clearance_m: float
    mass_kg: float

    @classmethod
    def from_config(cls, cfg: Any) -> Gripper:
        """Build from a ``pipeline.config.GripperConfig`` (or anything with the same fields)."""
        kw = {f.name: getattr(cfg, f.name) for f in fields(cls)}
        for key in ("palm_size_m", "flange_T_tcp_xyz", "flange_T_tcp_rpy"):
            kw[key] = tuple(float(v) for v in kw[key])
        g = cls(**kw)
        g.validate()
        return g

    def open_jaw(self, jaw_m: np.ndarray) -> np.ndarray:
        """The opening of the approach for grasps of jaw width ``jaw_m`` (n,) metres: one more
        clearance, within the stroke."""
        return np.minimum(np.asarray(jaw_m) + self.clearance_m, self.stroke_max_m)

    def validate(self) -> None:
        """Raise :class:`ConfigError` for an inconsistent description."""
        where = f"gripper '{self.name}'"
        if not 0.0 <= self.stroke_min_m < self.stroke_max_m:
            raise ConfigError(
                f"{where}: need 0 <= stroke_min_m < stroke_max_m, "
                f"got {self.stroke_min_m} and {self.stroke_max_m}"
            )
        sizes = {
            "pad_width_m": self.pad_width_m,
            "pad_length_m": self.pad_length_m,
            "pad_thickness_m": self.pad_thickness_m,
            "finger_length_m": self.finger_length_m,
            "finger_thickness_m": self.finger_thickness_m,
            "finger_width_m": self.finger_width_m,
        }
        for key, value in sizes.items():
            if not value > 0.0:
                raise ConfigError(f"{where}: {key} must be > 0, got {value}")
        if len(self.palm_size_m) != 3 or min(self.palm_size_m) <= 0.0:
            raise ConfigError(f"{where}: palm_size_m must be 3 positive lengths")
        if len(self.flange_T_tcp_xyz) != 3 or len(self.flange_T_tcp_rpy) != 3:
            raise ConfigError(f"{where}: flange_T_tcp_xyz and flange_T_tcp_rpy need 3 values")
        if self.finger_length_m < self.pad_length_m:
            raise ConfigError(f"{where}: finger_length_m must be >= pad_length_m")
        if self.clearance_m < 0.0:
            raise ConfigError(f"{where}: clearance_m must be >= 0, got {self.clearance_m}")


def rpy_to_matrix(rpy: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw (rad) -> (3, 3) rotation ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def flange_T_tcp(g: Gripper) -> np.ndarray:
    """The TCP frame in the flange frame: (4, 4) float64, metres."""
    flange_T_tcp_ = np.eye(4)
    flange_T_tcp_[:3, :3] = rpy_to_matrix(g.flange_T_tcp_rpy)
    flange_T_tcp_[:3, 3] = g.flange_T_tcp_xyz
    return flange_T_tcp_


def shape_sizes(g: Gripper) -> np.ndarray:
    """Full side lengths (x, y, z) of the boxes in :data:`SHAPE_NAMES` order: (5, 3), metres."""
    finger = (g.finger_width_m, g.finger_thickness_m, g.finger_length_m)
    pad = (g.pad_width_m, g.pad_thickness_m, g.pad_length_m)
    return np.array([g.palm_size_m, finger, finger, pad, pad], dtype=np.float64)


def tcp_T_shapes(g: Gripper, jaw_width_m: float | np.ndarray) -> np.ndarray:
    """Box centres for openings ``jaw_width_m``: (..., 5, 4, 4) float64, metres.

    ``jaw_width_m`` is a scalar or an array of shape (...,); the rotations are identities.
    """
    w = np.asarray(jaw_width_m, dtype=np.float64)
    half = w[..., None] / 2.0
    y_pad = half + g.pad_thickness_m / 2.0
    y_finger = half + g.pad_thickness_m + g.finger_thickness_m / 2.0
    z_tip = g.pad_length_m / 2.0
    z_finger = z_tip - g.finger_length_m / 2.0
    z_palm = z_tip - g.finger_length_m - g.palm_size_m[2] / 2.0
    xyz = np.zeros(w.shape + (5, 3))
    xyz[..., 0, 2] = z_palm
    xyz[..., 1, 1:] = np.concatenate([y_finger, np.full_like(half, z_finger)], axis=-1)
    xyz[..., 2, 1:] = np.concatenate([-y_finger, np.full_like(half, z_finger)], axis=-1)
    xyz[..., 3, 1] = y_pad[..., 0]
    xyz[..., 4, 1] = -y_pad[..., 0]
    out = np.broadcast_to(np.eye(4), w.shape + (5, 4, 4)).copy()
    out[..., :3, 3] = xyz
    return out


@lru_cache(maxsize=32)
def _boxes(sizes: tuple[tuple[float, float, float], ...]) -> tuple[coal.Box, ...]:
    return tuple(coal.Box(*s) for s in sizes)


def gripper_boxes(g: Gripper) -> tuple[coal.Box, ...]:
    """The five coal boxes (cached per size; shared, never mutate them), :data:`SHAPE_NAMES`."""
    return _boxes(tuple(tuple(float(v) for v in s) for s in shape_sizes(g)))


def gripper_geometry(
    g: Gripper, jaw_width_m: float
) -> list[tuple[coal.CollisionGeometry, np.ndarray]]:
    """Coal geometry of the gripper opened to ``jaw_width_m`` (m).

    Returns ``[(shape, tcp_T_shape (4, 4) float64 metres), ...]`` in :data:`SHAPE_NAMES` order.
    Pads and fingers follow the jaw width; the palm does not move.
    """
    if not np.isfinite(jaw_width_m) or jaw_width_m < 0.0:
        raise ValueError(f"jaw width must be a finite length >= 0, got {jaw_width_m}")
    poses = tcp_T_shapes(g, float(jaw_width_m))
    return list(zip(gripper_boxes(g), list(poses), strict=True))


def to_transform(a_T_b: np.ndarray) -> coal.Transform3s:
    """(4, 4) homogeneous transform -> ``coal.Transform3s``."""
    return coal.Transform3s(np.ascontiguousarray(a_T_b[:3, :3]), np.ascontiguousarray(a_T_b[:3, 3]))


def convex_shape(vertices: np.ndarray, faces: np.ndarray) -> coal.Convex:
    """A coal convex polytope from a convex part: vertices (k, 3) m, faces (f, 3) int."""
    points = coal.StdVec_Vec3s()
    for v in np.asarray(vertices, dtype=np.float64):
        points.append(v)
    triangles = coal.StdVec_Triangle()
    for f in np.asarray(faces, dtype=np.int64):
        triangles.append(coal.Triangle(int(f[0]), int(f[1]), int(f[2])))
    return coal.Convex(points, triangles)


class GripperObjectChecker:
    """Collision queries between the gripper and an object given by its convex parts.

    One pinocchio model holds the five gripper boxes, each on its own free-flyer joint, and the
    object's parts fixed in the world (the object frame); a query moves the boxes row by row
    and checks every box-part pair in C++ (pinocchio's ``computeCollisionsInParallel`` over a
    dynamic AABB tree, so only pairs whose bounds meet reach coal's narrow phase). Build once
    per object and process; coal objects are not picklable.
    """

    def __init__(self, g: Gripper, parts: list[tuple[np.ndarray, np.ndarray]]) -> None:
        self.gripper = g
        self._n_parts = len(parts)
        model, geom = pin.Model(), pin.GeometryModel()
        boxes = gripper_boxes(g)
        for name, box in zip(SHAPE_NAMES, boxes, strict=True):
            joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), name)
            geom.addGeometryObject(pin.GeometryObject(name, joint, pin.SE3.Identity(), box))
        for k, (v, f) in enumerate(parts):
            shape = convex_shape(v, f)
            geom.addGeometryObject(pin.GeometryObject(f"part_{k}", 0, pin.SE3.Identity(), shape))
        for i in range(len(boxes)):
            for k in range(len(parts)):
                geom.addCollisionPair(pin.CollisionPair(i, len(boxes) + k))
        self._pool = boolean_requests(
            pin.BroadPhaseManagerPool_DynamicAABBTreeCollisionManager(model, geom, 1)
        )

    def collides(self, obj_T_tcp: np.ndarray, jaw_width_m: np.ndarray) -> np.ndarray:
        """Whether the gripper opened to ``jaw_width_m`` at ``obj_T_tcp`` touches the object.

        obj_T_tcp: (n, 4, 4) float64, metres; jaw_width_m: (n,) metres. Returns (n,) bool.
        """
        obj_T_tcp = np.asarray(obj_T_tcp, dtype=np.float64).reshape(-1, 4, 4)
        widths = np.broadcast_to(np.asarray(jaw_width_m, dtype=np.float64), len(obj_T_tcp))
        n = len(obj_T_tcp)
        if not self._n_parts or n == 0:
            return np.zeros(n, dtype=bool)
        obj_T_shapes = obj_T_tcp[:, None] @ tcp_T_shapes(self.gripper, widths)  # (n, 5, 4, 4)
        # each box's free flyer: its position, and the TCP's orientation (the boxes are axis
        # aligned in the TCP frame)
        quat = as_quat(obj_T_tcp[:, :3, :3])
        q = np.empty((n, len(SHAPE_NAMES), 7))
        q[:, :, :3] = obj_T_shapes[:, :, :3, 3]
        q[:, :, 3:] = quat[:, None]
        out = pin.computeCollisionsInParallel(
            1, self._pool, np.asfortranarray(q.reshape(n, -1).T), True
        )
        return np.asarray(out, dtype=bool).reshape(n)
