"""Obstacles of a cell (pure): boxes, cylinders and meshes at poses in the world frame.

The offline stages know only the robot and its table; a scene (``conf/scene/<name>.yaml``,
loaded by :mod:`pipeline.inputs.scene`) adds obstacles and may change the table at query time.
An :class:`Obstacle` is plain data (numpy, metres), so the planner's collision scene
(:mod:`pipeline.robot.collision`), the independent validator (:mod:`pipeline.motion.validator`)
and the pictures each build their own geometry from it.

The clutter experiments' random boxes on a table are drawn by
:func:`pipeline.online.tasks.random_boxes`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

KINDS = ("box", "cylinder", "mesh")


@dataclass(frozen=True)
class Obstacle:
    """One obstacle. kind: box (``size_m`` (3,) full extents), cylinder (``radius_m``,
    ``length_m`` along its z) or mesh (``vertices`` (k, 3) m, ``faces`` (f, 3), in its own frame);
    world_T: (4, 4) its frame in the world (the centre of a box or cylinder)."""

    name: str
    kind: str
    world_T: np.ndarray
    size_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius_m: float = 0.0
    length_m: float = 0.0
    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    faces: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"obstacle '{self.name}': kind '{self.kind}' is not one of {KINDS}")

    def mesh(self) -> trimesh.Trimesh:
        """Its surface in the world frame (for drawing, footprints and the validator)."""
        if self.kind == "box":
            m = trimesh.creation.box(self.size_m)
        elif self.kind == "cylinder":
            m = trimesh.creation.cylinder(self.radius_m, self.length_m, sections=32)
        else:
            m = trimesh.Trimesh(self.vertices, self.faces, process=False)
        m = m.copy()
        m.apply_transform(self.world_T)
        return m

    def bounds(self) -> np.ndarray:
        """(2, 3) world-frame axis-aligned bounds, metres."""
        return np.asarray(self.mesh().bounds)


def pose(xyz: list[float] | tuple[float, ...], rpy: list[float] | tuple[float, ...]) -> np.ndarray:
    """(4, 4) from a position (m) and roll-pitch-yaw (rad, fixed axes x, y, z)."""
    r, p, y = (float(v) for v in rpy)
    T = trimesh.transformations.euler_matrix(r, p, y, axes="sxyz")
    T[:3, 3] = xyz
    return np.asarray(T)


def disc_overlaps(ob: Obstacle, xy: np.ndarray, radius_m: float, below_z: float) -> bool:
    """Whether the obstacle's bounds reach into the vertical cylinder of radius ``radius_m``
    around ``xy`` (2,), below height ``below_z`` (a footprint on the table and above it)."""
    lo, hi = ob.bounds()
    if lo[2] > below_z:
        return False
    dx = max(lo[0] - xy[0], 0.0, xy[0] - hi[0])
    dy = max(lo[1] - xy[1], 0.0, xy[1] - hi[1])
    return bool(np.hypot(dx, dy) < radius_m)
