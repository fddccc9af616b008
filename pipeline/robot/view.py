"""Triangle meshes of the robot's collision shapes at a configuration, for views (show stage).

``robot_meshes`` turns every coal primitive of the collision scene (links, grippers, table) into a
``trimesh.Trimesh`` in the world frame; ``draw`` adds them to a matplotlib 3-D axis.
"""

from __future__ import annotations

from typing import Any

import coal
import numpy as np
import trimesh

from pipeline.robot.collision import CollisionScene

COLOURS = {"body": "#9e9e9e", "right": "#e57373", "left": "#64b5f6", "table": "#c8a165"}


def shape_mesh(shape: coal.CollisionGeometry) -> trimesh.Trimesh:
    """A mesh of one coal primitive in its own frame (metres)."""
    if isinstance(shape, coal.Box):
        return trimesh.creation.box(extents=2.0 * np.asarray(shape.halfSide))
    if isinstance(shape, coal.Capsule):
        return trimesh.creation.capsule(height=2.0 * shape.halfLength, radius=shape.radius)
    if isinstance(shape, coal.Cylinder):
        return trimesh.creation.cylinder(radius=shape.radius, height=2.0 * shape.halfLength)
    if isinstance(shape, coal.Sphere):
        return trimesh.creation.icosphere(subdivisions=2, radius=shape.radius)
    if isinstance(shape, coal.Convex):
        pts = np.array([shape.points(i) for i in range(shape.num_points)])
        return trimesh.convex.convex_hull(pts)
    raise TypeError(f"no mesh for {type(shape).__name__}")


def robot_meshes(
    scene: CollisionScene, q: np.ndarray, jaw_m: dict[str, float | np.ndarray] | None = None
) -> list[tuple[str, str, trimesh.Trimesh]]:
    """[(name, owner, mesh in the world frame)] for configuration q (nq,) rad."""
    out = []
    for name, owner, shape, world_T_shape in scene.shapes_at(q, jaw_m):
        mesh = shape_mesh(shape)
        mesh.apply_transform(world_T_shape)
        out.append((name, owner, mesh))
    return out


def draw(ax: Any, meshes: list[tuple[str, str, trimesh.Trimesh]], alpha: float = 0.6) -> None:
    """Add the meshes to a matplotlib 3-D axis, coloured by owner (body, arm, table)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for _, owner, mesh in meshes:
        poly = Poly3DCollection(mesh.triangles, alpha=alpha, linewidths=0.0)
        poly.set_facecolor(COLOURS.get(owner, "#7e57c2"))
        ax.add_collection3d(poly)
        lo, hi = np.minimum(lo, mesh.bounds[0]), np.maximum(hi, mesh.bounds[1])
    centre, half = (lo + hi) / 2.0, float(np.max(hi - lo)) / 2.0
    for axis, c in zip("xyz", centre, strict=True):
        getattr(ax, f"set_{axis}lim")(c - half, c + half)
        getattr(ax, f"set_{axis}label")(f"{axis} (m)")
