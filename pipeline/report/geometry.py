"""Coal collision shapes as triangle meshes, and the colours of every figure's scene.

:func:`shape_mesh` is the one converter from a coal primitive to a drawable mesh (low-poly: a
figure shows what the planner checks, not a render); :data:`COLOURS` is the one colour map,
keyed by a shape's owner (``body``, an arm name, ``table``, ``obstacle``) or a scene role
(``object``, ``start``, ``goal``), used by the keyframe strips, the GIFs, ``show_robot`` and the
viser view; :func:`legend_handles` names them (:data:`LABELS`) in every figure's legend. The
arms are blue (right) and purple (left), apart from the green goal pose and the gold object.
"""

from __future__ import annotations

import coal
import numpy as np
import trimesh
from matplotlib.patches import Patch

COLOURS: dict[str, tuple[float, float, float]] = {
    "body": (0.62, 0.64, 0.67),
    "right": (0.18, 0.42, 0.82),
    "left": (0.62, 0.30, 0.72),
    "table": (0.80, 0.68, 0.50),
    "obstacle": (0.36, 0.38, 0.42),
    "object": (1.00, 0.76, 0.05),
    "start": (0.86, 0.15, 0.15),
    "goal": (0.15, 0.68, 0.25),
}
OTHER = (0.9, 0.3, 0.6)  # an owner with no colour of its own
LABELS = {  # legend entries, in legend order
    "right": "right arm",
    "left": "left arm",
    "object": "object",
    "start": "start pose",
    "goal": "goal pose",
    "obstacle": "obstacles",
    "table": "table",
    "body": "robot body",
}


def colour(key: str) -> tuple[float, float, float]:
    """RGB in [0, 1] of an owner or scene role."""
    return COLOURS.get(key, OTHER)


def colour255(key: str) -> tuple[int, int, int]:
    """RGB in 0..255 of an owner or scene role (viser)."""
    r, g, b = colour(key)
    return int(r * 255), int(g * 255), int(b * 255)


def legend_keys(owners: set[str]) -> list[str]:
    """The owners / scene roles present, in :data:`LABELS` order (unknown ones last)."""
    return [k for k in LABELS if k in owners] + sorted(owners - set(LABELS))


def legend_handles(keys: list[str], alpha: dict[str, float] | None = None) -> list[Patch]:
    """Legend patches of owners / scene roles, coloured and named as in every figure."""
    return [
        Patch(
            facecolor=(*colour(k), (alpha or {}).get(k, 1.0)),
            edgecolor="0.3",
            label=LABELS.get(k, k),
        )
        for k in keys
    ]


def shape_mesh(shape: coal.CollisionGeometry) -> trimesh.Trimesh:
    """A coarse mesh of one coal primitive in its own frame (metres)."""
    if isinstance(shape, coal.Box):
        return trimesh.creation.box(extents=2.0 * np.asarray(shape.halfSide))
    if isinstance(shape, coal.Capsule):
        return trimesh.creation.capsule(2.0 * shape.halfLength, shape.radius, count=[10, 6])
    if isinstance(shape, coal.Cylinder):
        return trimesh.creation.cylinder(shape.radius, 2.0 * shape.halfLength, sections=12)
    if isinstance(shape, coal.Sphere):
        return trimesh.creation.icosphere(subdivisions=1, radius=shape.radius)
    if isinstance(shape, coal.Convex):
        return trimesh.convex.convex_hull(
            np.array([shape.points(i) for i in range(shape.num_points)])
        )
    if isinstance(shape, coal.BVHModelBase):  # a mesh obstacle or mesh collision geometry
        tris = [shape.tri_indices(i) for i in range(shape.num_tris)]
        faces = np.array([[t[0], t[1], t[2]] for t in tris], dtype=np.int64).reshape(-1, 3)
        return trimesh.Trimesh(np.asarray(shape.vertices()), faces, process=False)
    raise TypeError(f"no mesh for {type(shape).__name__}")
