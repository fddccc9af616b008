"""Spheres that contain a collision shape: the conservative proxy of the motion planner.

:func:`shape_spheres` covers one coal shape (in its own frame) by a few spheres whose union
contains the whole solid, not only samples of it:

* a sphere is itself; a capsule or a cylinder gets spheres along its axis, each containing the
  slab of the solid it is centred on (radius ``sqrt(r² + (s/2)²)`` for slabs of length s);
* a box, a convex polytope or a mesh (its convex hull: a superset) is cut by a grid in its
  principal frame; each non-empty cell's piece of the hull is a convex polytope whose vertices
  are among the hull vertices inside the cell, the hull edges crossing the cell faces, the
  cell corners inside the hull and the cell edges crossing the hull facets. The sphere around
  those candidate points contains their convex hull, which is the piece; the pieces cover the
  hull. The grid is the one of a few sizes whose spheres have the least total volume, with at
  most ``max_spheres`` spheres.

Spheres: ``(centres (s, 3) m, radii (s,) m)``. Shapes are fitted once per process
(:func:`shape_spheres` caches by the shape's parameters).
"""

from __future__ import annotations

import coal
import numpy as np
from scipy.spatial import ConvexHull, QhullError

MAX_SPHERES = 12
PAD_M = 1e-6  # added to every radius (rounding)
_CACHE: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


def shape_spheres(
    shape: coal.CollisionGeometry, max_spheres: int = MAX_SPHERES
) -> tuple[np.ndarray, np.ndarray]:
    """(centres (s, 3), radii (s,)), metres, in the shape's frame, whose union contains it."""
    key = _key(shape, max_spheres)
    if key not in _CACHE:
        _CACHE[key] = _fit(shape, max_spheres)
    c, r = _CACHE[key]
    return c.copy(), r.copy()


def _key(shape: coal.CollisionGeometry, max_spheres: int) -> tuple:
    if isinstance(shape, coal.Box):
        return ("box", *np.round(shape.halfSide, 9), max_spheres)
    if isinstance(shape, coal.Sphere):
        return ("sphere", round(shape.radius, 9))
    if isinstance(shape, (coal.Capsule, coal.Cylinder)):
        return (
            type(shape).__name__,
            round(shape.radius, 9),
            round(shape.halfLength, 9),
            max_spheres,
        )
    return ("points", _points(shape).round(9).tobytes(), max_spheres)


def _fit(shape: coal.CollisionGeometry, max_spheres: int) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(shape, coal.Sphere):
        return np.zeros((1, 3)), np.array([shape.radius + PAD_M])
    if isinstance(shape, coal.Capsule):
        return _axis_spheres(shape.radius, shape.halfLength, max_spheres, capsule=True)
    if isinstance(shape, coal.Cylinder):
        return _axis_spheres(shape.radius, shape.halfLength, max_spheres, capsule=False)
    return hull_spheres(_points(shape), max_spheres)


def _points(shape: coal.CollisionGeometry) -> np.ndarray:
    """(k, 3) points whose convex hull contains the shape."""
    if isinstance(shape, coal.Box):
        h = np.asarray(shape.halfSide, dtype=np.float64)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return signs * h
    if isinstance(shape, coal.ConvexBase):
        return np.asarray(shape.points(), dtype=np.float64).reshape(-1, 3)
    if isinstance(shape, coal.BVHModelBase):
        return np.asarray(shape.vertices(), dtype=np.float64).reshape(-1, 3)
    shape.computeLocalAABB()  # anything else: its local box
    lo, hi = np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )


def _axis_spheres(
    radius: float, half: float, max_spheres: int, capsule: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Spheres along z covering a capsule (centres from -half to half) or a cylinder (one per
    slab of equal length)."""
    if capsule:  # centres z_j spaced s cover the cylinder part with R = sqrt(r² + (s/2)²)
        n = int(np.clip(np.ceil(2.0 * half / (0.9 * radius)) + 1, 1, max_spheres))
        z: np.ndarray = np.linspace(-half, half, n) if n > 1 else np.zeros(1)
        s = 2.0 * half / (n - 1) if n > 1 else 0.0
    else:
        n = int(np.clip(np.ceil(half / (0.45 * radius)), 1, max_spheres))
        s = 2.0 * half / n
        z = -half + s * (np.arange(n) + 0.5)
    R = np.sqrt(radius**2 + (s / 2.0) ** 2) + PAD_M
    c = np.zeros((n, 3))
    c[:, 2] = z
    return c, np.full(n, R)


def hull_spheres(
    points: np.ndarray, max_spheres: int = MAX_SPHERES
) -> tuple[np.ndarray, np.ndarray]:
    """Spheres containing the convex hull of points (k, 3) m (see the module docstring)."""
    P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    centre = P.mean(axis=0)
    _, _, Vt = np.linalg.svd(P - centre, full_matrices=False)
    R = Vt.T if np.linalg.det(Vt) > 0 else Vt.T * np.array([1.0, 1.0, -1.0])
    L = (P - centre) @ R  # principal frame
    lo, hi = L.min(axis=0), L.max(axis=0)
    ext = hi - lo
    try:
        hull = ConvexHull(L)
    except (QhullError, ValueError):  # flat or degenerate: one sphere around the points
        return _enclosing(P)
    V = L[hull.vertices]
    edges = _edges(hull)
    eqs = hull.equations  # (f, 4): n·x + d <= 0 inside
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    for k in range(1, 9):
        h = max(ext.max() / k, 1e-9)
        n = np.maximum(1, np.ceil(ext / h - 1e-9)).astype(int)
        if np.prod(n) > 4 * max_spheres:
            break
        cs, rs = [], []
        step = ext / n
        for idx in np.ndindex(*n):
            a = lo + step * np.array(idx)
            b = a + step
            pts = _piece(L, V, edges, eqs, a, b)
            if len(pts) == 0:
                continue
            c = (pts.min(axis=0) + pts.max(axis=0)) / 2.0
            cs.append(c)
            rs.append(np.linalg.norm(pts - c, axis=1).max())
        if len(cs) > max_spheres:
            break
        vol = float(np.sum(np.asarray(rs) ** 3))
        if best is None or vol < best[0]:
            best = (vol, np.asarray(cs), np.asarray(rs))
    assert best is not None
    _, cs_l, rs_l = best
    return cs_l @ R.T + centre, rs_l + PAD_M + 1e-9 * float(np.abs(P).max(initial=1.0))


def _enclosing(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c = (P.min(axis=0) + P.max(axis=0)) / 2.0
    return c[None], np.array([np.linalg.norm(P - c, axis=1).max() + PAD_M])


def _edges(hull: ConvexHull) -> np.ndarray:
    """(e, 2) vertex indices of the hull's triangle edges (each once)."""
    s = hull.simplices
    e = np.concatenate([s[:, [0, 1]], s[:, [1, 2]], s[:, [2, 0]]])
    return np.unique(np.sort(e, axis=1), axis=0)


def _piece(
    L: np.ndarray, V: np.ndarray, edges: np.ndarray, eqs: np.ndarray, a: np.ndarray, b: np.ndarray
) -> np.ndarray:
    """Candidate points (m, 3) containing the vertices of hull ∩ box [a, b] (empty: no piece)."""
    tol = 1e-9 * max(1.0, float(np.abs(L).max()))
    out = [V[np.all((V >= a - tol) & (V <= b + tol), axis=1)]]
    P0, P1 = L[edges[:, 0]], L[edges[:, 1]]
    for axis in range(3):  # hull edges through the box faces
        for plane in (a[axis], b[axis]):
            den = P1[:, axis] - P0[:, axis]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (plane - P0[:, axis]) / den
            ok = (np.abs(den) > 1e-15) & (t >= 0) & (t <= 1)
            x = P0[ok] + t[ok, None] * (P1[ok] - P0[ok])
            out.append(x[np.all((x >= a - tol) & (x <= b + tol), axis=1)])
    corners = np.array(
        [[x, y, z] for x in (a[0], b[0]) for y in (a[1], b[1]) for z in (a[2], b[2])]
    )
    inside = lambda X: np.all(X @ eqs[:, :3].T + eqs[:, 3] <= tol, axis=1)  # noqa: E731
    out.append(corners[inside(corners)])
    box_edges = [(i, j) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1]
    for i, j in box_edges:  # box edges through the hull facets
        u, v = corners[i], corners[j]
        den = eqs[:, :3] @ (v - u)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -(eqs[:, :3] @ u + eqs[:, 3]) / den
        ok = (np.abs(den) > 1e-15) & (t >= 0) & (t <= 1)
        x = u + t[ok, None] * (v - u)
        out.append(x[inside(x)] if len(x) else x)
    return np.concatenate(out)
