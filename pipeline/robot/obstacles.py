"""Obstacles of a cell (pure): boxes, cylinders and meshes at poses in the world frame.

The offline stages know only the robot and its table; a scene (``conf/scene/<name>.yaml``,
loaded by :mod:`pipeline.inputs.scene`) adds obstacles and may change the table at query time.
An :class:`Obstacle` is plain data (numpy, metres), so the planner's collision scene
(:mod:`pipeline.robot.collision`), the independent validator (:mod:`pipeline.motion.validator`)
and the pictures each build their own geometry from it.

:func:`random_boxes` draws seeded boxes on a table for the clutter experiments: each box stands
on the table top and keeps clear of given discs (the task's initial and goal footprints).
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


def random_boxes(
    rng: np.random.Generator,
    table_center_xy: tuple[float, float],
    table_size_xy: tuple[float, float],
    table_height_m: float,
    k: int,
    keep_clear: list[tuple[np.ndarray, float]],
    size_range_m: tuple[float, float] = (0.03, 0.08),
    height_range_m: tuple[float, float] = (0.04, 0.15),
    max_tries: int = 200,
) -> list[Obstacle]:
    """``k`` boxes standing on the table top (random size, position and yaw), each clear of the
    discs ``keep_clear`` [(xy (2,), radius m)] and of the other boxes' bounds. Fewer than ``k``
    when the table is too full (after ``max_tries`` draws per box)."""
    out: list[Obstacle] = []
    cx, cy = table_center_xy
    sx, sy = table_size_xy
    for i in range(k):
        for _ in range(max_tries):
            size = (*rng.uniform(*size_range_m, 2), rng.uniform(*height_range_m))
            xy = rng.uniform([cx - sx / 2, cy - sy / 2], [cx + sx / 2, cy + sy / 2])
            yaw = rng.uniform(-np.pi, np.pi)
            T = pose((xy[0], xy[1], table_height_m + size[2] / 2.0), (0.0, 0.0, yaw))
            box = Obstacle(f"box{i}", "box", T, (float(size[0]), float(size[1]), float(size[2])))
            lo, hi = box.bounds()
            inside = lo[0] >= cx - sx / 2 and hi[0] <= cx + sx / 2
            inside &= lo[1] >= cy - sy / 2 and hi[1] <= cy + sy / 2
            if not inside:
                continue
            if any(disc_overlaps(box, c, r, np.inf) for c, r in keep_clear):
                continue
            if any(_bounds_overlap(box.bounds(), o.bounds()) for o in out):
                continue
            out.append(box)
            break
    return out


def _bounds_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all(a[0] <= b[1]) and np.all(b[0] <= a[1]))
