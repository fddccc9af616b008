"""Stable placements of a rigid object on a horizontal table (pure: arrays in, arrays out).

A placement rests a facet of the object's convex hull (hull triangles whose normals agree within
``facet_angle_deg`` merged, :func:`hull_facets`) on the table plane ``z = 0``. With outward facet
normal ``n`` and plane ``n · x = d`` (object frame):

* ``com_height = d - n · com`` (distance of the COM from the facet plane, > 0);
* the COM projected along ``n`` onto the plane, ``p = com + com_height · n``, must lie inside
  the support polygon (the facet, convex) with
  ``stability = dist(p, polygon boundary) / com_height >= threshold`` (the paper's authors use
  0.1; it is the tangent of the tilt angle the object survives, roughly);
* ``table_T_obj`` rotates ``n`` onto ``-z`` (shortest rotation) and translates so that the facet
  lies on ``z = 0`` and the COM is straight above the table origin.

Symmetric placements (same support shape, height and stability) are kept unless asked to merge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import ConvexHull


@dataclass
class PlacementSet:
    """Stable placements, most stable first; ``n`` rows, metres."""

    table_T_obj: np.ndarray  # (n, 4, 4)
    support_polygon: list[np.ndarray]  # n arrays (k_i, 2): CCW xy in the table frame
    stability: np.ndarray  # (n,) dist-to-boundary / com height
    com_height_m: np.ndarray  # (n,)
    normal: np.ndarray  # (n, 3) outward facet normal, object frame

    def __len__(self) -> int:
        return len(self.stability)


def hull_facets(
    mesh: trimesh.Trimesh, angle_tol_deg: float = 0.5
) -> tuple[list[np.ndarray], np.ndarray]:
    """Supporting facets of the convex hull: hull triangles of (nearly) one normal merged.

    Real meshes are not planar at the micrometre level, so the hull of a flat face is many
    triangles whose normals differ slightly. A facet grows from its largest triangle over
    adjacent triangles whose normal is within ``angle_tol_deg`` of that *seed's* normal (not of
    the last one added, so a finely tessellated curve does not creep into one facet). On a convex
    hull one normal direction has one supporting face, so this joins exactly the pieces of a
    face (or faces meeting at less than the tolerance: a vertex of the facet then lies at most
    ``sin(angle_tol) x`` its distance to the supporting point above the table). A facet's normal
    is its triangles' area-weighted mean; its contact vertices are its triangles' vertices.
    Returns ``(contact vertices [(k_i, 3) m, object frame], outward unit normals (f, 3))``.
    """
    hull = mesh.convex_hull
    vertices = np.asarray(hull.vertices)
    normals = np.asarray(hull.face_normals)
    areas = np.asarray(hull.area_faces)
    faces = np.asarray(hull.faces)
    neighbours: list[list[int]] = [[] for _ in range(len(faces))]
    for i, j in np.asarray(hull.face_adjacency):
        neighbours[i].append(int(j))
        neighbours[j].append(int(i))
    cos_tol = np.cos(np.radians(angle_tol_deg))
    label = np.full(len(faces), -1)
    vertex_sets: list[np.ndarray] = []
    facet_normals: list[np.ndarray] = []
    for seed in np.argsort(-areas, kind="stable"):
        if label[seed] >= 0:
            continue
        members, todo = [], [int(seed)]
        label[seed] = len(vertex_sets)
        while todo:
            f = todo.pop()
            members.append(f)
            for g in neighbours[f]:
                if label[g] < 0 and normals[g] @ normals[seed] >= cos_tol:
                    label[g] = label[seed]
                    todo.append(g)
        n = (normals[members] * areas[members, None]).sum(axis=0)
        facet_normals.append(n / np.linalg.norm(n))
        vertex_sets.append(vertices[np.unique(faces[members])])
    return vertex_sets, np.asarray(facet_normals).reshape(-1, 3)


def rotation_to_down(n: np.ndarray) -> np.ndarray:
    """(3, 3) shortest rotation taking the unit vector ``n`` onto ``-z``."""
    down = np.array([0.0, 0.0, -1.0])
    axis = np.cross(n, down)
    s, c = np.linalg.norm(axis), float(np.dot(n, down))
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    angle = np.arctan2(s, c)
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def boundary_distance(polygon: np.ndarray, point: np.ndarray) -> float:
    """Signed distance of ``point`` (2,) to a convex CCW ``polygon`` (k, 2): > 0 inside."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    edge = b - a
    length = np.linalg.norm(edge, axis=1)
    valid = length > 1e-12
    a, edge, length = a[valid], edge[valid], length[valid]
    # inward normal of a CCW polygon is the edge rotated +90 degrees
    inward = np.stack([-edge[:, 1], edge[:, 0]], axis=1) / length[:, None]
    return float(np.min(np.einsum("ij,ij->i", point - a, inward)))


def convex_polygon(points_xy: np.ndarray) -> np.ndarray:
    """CCW convex hull of planar points (k, 2) -> (h, 2)."""
    if len(points_xy) < 3:
        return points_xy
    hull = ConvexHull(points_xy)
    return points_xy[hull.vertices]  # scipy returns 2-D hull vertices counter-clockwise


def plan_placements(
    mesh: trimesh.Trimesh,
    com_m: np.ndarray,
    threshold: float = 0.1,
    merge_symmetric: bool = False,
    symmetry_tol: float = 1e-4,
    facet_angle_deg: float = 0.5,
) -> PlacementSet:
    """Stable placements of ``mesh`` (metres) with centre of mass ``com_m`` (3,).

    ``merge_symmetric`` keeps one of each group of placements whose stability, COM height and
    sorted support-edge lengths agree within ``symmetry_tol`` (relative): an approximation of
    "related by a symmetry of the object".
    """
    com = np.asarray(com_m, dtype=np.float64)
    vertex_sets, normals = hull_facets(mesh, facet_angle_deg)
    hull_vertices = np.asarray(mesh.convex_hull.vertices)
    rows = []
    for verts, n in zip(vertex_sets, normals, strict=True):
        # rest on the outermost point (the merged facet is coplanar within a tolerance)
        height = float(np.max(hull_vertices @ n) - com @ n)
        if height <= 0.0:
            continue
        R = rotation_to_down(n)
        table_T_obj = np.eye(4)
        table_T_obj[:3, :3] = R
        rotated_com = R @ com
        table_T_obj[:3, 3] = [-rotated_com[0], -rotated_com[1], height - rotated_com[2]]
        table_verts = verts @ R.T + table_T_obj[:3, 3]
        polygon = convex_polygon(table_verts[:, :2])
        if len(polygon) < 3:
            continue
        margin = boundary_distance(polygon, np.zeros(2))  # the COM is above the origin
        stability = margin / height
        if stability >= threshold:
            rows.append((stability, height, table_T_obj, polygon, n))
    rows.sort(key=lambda r: (-r[0], r[1], tuple(np.round(r[4], 9))))
    if merge_symmetric:
        rows = _merge_symmetric(rows, symmetry_tol)
    return PlacementSet(
        table_T_obj=np.asarray([r[2] for r in rows]).reshape(-1, 4, 4),
        support_polygon=[r[3] for r in rows],
        stability=np.asarray([r[0] for r in rows], dtype=np.float64),
        com_height_m=np.asarray([r[1] for r in rows], dtype=np.float64),
        normal=np.asarray([r[4] for r in rows], dtype=np.float64).reshape(-1, 3),
    )


def _signature(row: tuple) -> np.ndarray:
    polygon = row[3]
    edges = np.sort(np.linalg.norm(np.roll(polygon, -1, axis=0) - polygon, axis=1))
    return np.concatenate([[row[0], row[1]], edges])


def _merge_symmetric(rows: list[tuple], tol: float) -> list[tuple]:
    kept: list[tuple] = []
    for row in rows:
        sig = _signature(row)
        same = False
        for other in kept:
            ref = _signature(other)
            if len(ref) == len(sig) and np.allclose(sig, ref, rtol=tol, atol=tol * 1e-2):
                same = True
                break
        if not same:
            kept.append(row)
    return kept
