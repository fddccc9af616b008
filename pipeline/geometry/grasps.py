"""Force-closure grasps of a parallel-jaw gripper on a mesh (pure: arrays in, arrays out).

Pipeline, for one object (object frame, metres):

1. seeded, area-weighted surface samples ``a`` with outward face normals ``n_a``;
2. opposite contacts: a ray from each sample along ``-n_a`` through the object (embree when
   available, every hit); each *exit* hit ``b`` (face normal along the ray) within the stroke
   is a candidate pinch, so a tube gives both wall pinches and pinches across its diameter.
   Where ``n_a``, ``n_b`` are not antipodal a second ray along ``-n_a + n_b`` adds the pinch
   that tilts the contact line equally from both normals (horizontal across a cone);
3. force closure of two frictional point contacts (Nguyen 1988): the line ``a → b`` lies inside
   both friction cones, ``angle(b - a, -n_a) < atan μ`` and ``angle(a - b, -n_b) < atan μ``;
   the cone margin is ``atan μ - max`` of the two angles;
4. the contact patch fits on the pad: within the pad's inscribed disc around each contact the
   surface does not rise more than ``pad_tol_m`` above its tangent plane (no concavity or
   protrusion under the pad; farther obstacles are left to the collision check);
5. ``n_rotations`` approaches about the contact axis; rotation 0 approaches towards the centre
   of mass (a choice that moves with the object, so the grasp set is equivariant); each one is
   checked for gripper–object collision with coal against the convex parts, fingers open to
   the jaw width plus the clearance and, with ``closing_step_m`` set, at every opening between
   that and the grasp's jaw width (the closing sweep, :func:`closing_clear`). Without it a grasp
   whose closed fingers touch the object is kept: ``ikcd`` rejects it at every table pose, but a
   hand-over grasp is checked holding the object (3-19 % of the paper objects' grasps,
   ``benchmarks/closing_sweep.py``);
6. quality ``(1 - w) · margin / atan μ + w · (1 - |centre - com| / r_obj)`` in [0, 1]
   (``w = com_weight``, ``r_obj`` the largest vertex distance from the COM);
7. greedy near-duplicate suppression in quality order (TCP positions closer than ``pos_tol_m``,
   approach axes within ``rot_tol_rad``, closing axes within ``rot_tol_rad`` up to sign, since
   the two fingers are alike).

Grasp frame = TCP frame of :mod:`pipeline.robot.gripper`: origin at the contact midpoint,
``y`` along ``b - a`` (closing axis), ``z`` the approach, ``x = y × z``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba as nb
import numpy as np
import trimesh
from scipy.spatial import cKDTree

from pipeline.robot.gripper import Gripper, GripperObjectChecker

_EPS = 1e-9


@dataclass(frozen=True)
class GraspParams:
    """Planner parameters; lengths in metres, angles in radians."""

    mu: float
    n_samples: int = 600
    n_rotations: int = 8
    pos_tol_m: float = 0.005
    rot_tol_rad: float = float(np.radians(15.0))
    com_weight: float = 0.5
    pad_tol_m: float = 0.001
    max_hits: int = 8  # ray hits followed through the object
    pad_point_spacing_m: float = 0.002  # density of the surface points of the pad check
    closing_step_m: float | None = None  # the closing sweep's jaw step (None: open width only)

    def __post_init__(self) -> None:
        if not self.mu > 0.0:
            raise ValueError(f"friction coefficient mu must be > 0, got {self.mu}")
        if self.n_samples < 1 or self.n_rotations < 1:
            raise ValueError("n_samples and n_rotations must be >= 1")
        if self.closing_step_m is not None and not self.closing_step_m > 0.0:
            raise ValueError(f"closing_step_m must be > 0 or None, got {self.closing_step_m}")


@dataclass
class GraspSet:
    """Planned grasps, best first. ``n`` rows; object frame, metres."""

    obj_T_grasp: np.ndarray  # (n, 4, 4) TCP frame in the object frame
    jaw_width_m: np.ndarray  # (n,)
    contact_a: np.ndarray  # (n, 3)
    contact_b: np.ndarray  # (n, 3)
    normal_a: np.ndarray  # (n, 3) outward unit normals
    normal_b: np.ndarray  # (n, 3)
    quality: np.ndarray  # (n,) in [0, 1]
    margin_rad: np.ndarray  # (n,) friction-cone margin
    stats: dict[str, float] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.quality)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), _EPS)


def sample_surface(
    mesh: trimesh.Trimesh, n: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Area-weighted uniform samples: points (n, 3) m and outward face normals (n, 3)."""
    areas = np.asarray(mesh.area_faces, dtype=np.float64)
    cdf = np.cumsum(areas)
    face = np.minimum(np.searchsorted(cdf, rng.random(n) * cdf[-1], side="right"), len(areas) - 1)
    r1, r2 = rng.random(n), rng.random(n)
    flip = r1 + r2 > 1.0
    r1, r2 = np.where(flip, 1.0 - r1, r1), np.where(flip, 1.0 - r2, r2)
    tri = np.asarray(mesh.triangles)[face]
    points = (
        tri[:, 0] + r1[:, None] * (tri[:, 1] - tri[:, 0]) + r2[:, None] * (tri[:, 2] - tri[:, 0])
    )
    return points, np.asarray(mesh.face_normals)[face]


def ray_exits(
    mesh: trimesh.Trimesh, origins: np.ndarray, directions: np.ndarray, max_hits: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every point where rays from surface ``origins`` along ``directions`` leave the object.

    origins, directions: (n, 3). Returns ``(ray index (m,), location (m, 3) m, outward face
    normal (m, 3), distance (m,) m)`` ordered by ray then distance; an exit is a hit whose face
    normal points along the ray (the ray goes from inside to outside there).
    """
    directions = _unit(directions)
    start = origins + directions * 1e-7
    tri, ray, loc = mesh.ray.intersects_id(
        start, directions, multiple_hits=True, max_hits=max_hits, return_locations=True
    )
    tri, ray = np.asarray(tri, dtype=np.int64), np.asarray(ray, dtype=np.int64)
    loc = np.asarray(loc, dtype=np.float64).reshape(-1, 3)
    face_normals = np.asarray(mesh.face_normals)
    dist = np.einsum("ij,ij->i", loc - origins[ray], directions[ray])
    keep = (np.einsum("ij,ij->i", face_normals[tri], directions[ray]) > 0.0) & (dist > 1e-6)
    ray, tri, loc, dist = ray[keep], tri[keep], loc[keep], dist[keep]
    order = np.lexsort((dist, ray))
    ray, tri, loc, dist = ray[order], tri[order], loc[order], dist[order]
    # drop duplicate hits on shared edges (same ray, same distance)
    dup = np.zeros(len(ray), dtype=bool)
    dup[1:] = (ray[1:] == ray[:-1]) & (np.abs(dist[1:] - dist[:-1]) < 1e-7)
    keep = ~dup
    return ray[keep], loc[keep], face_normals[tri[keep]], dist[keep]


def opposite_contacts(
    mesh: trimesh.Trimesh, points: np.ndarray, normals: np.ndarray, max_hits: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate pinches ``(index (m,) into points, contact_b (m, 3) m, normal_b (m, 3))``.

    First every exit of the ray along the inward normal ``-n_a``. Then, for each such pair whose
    normals are not antipodal, a second ray from ``a`` along ``-n_a + n_b`` (the direction
    that tilts the contact line equally from both normals, e.g. horizontal across a cone) and
    its exit nearest to the first ``b``; both pairs are kept.
    """
    idx, contact_b, normal_b, _ = ray_exits(mesh, points, -normals, max_hits)
    bisector = -_unit(normals[idx]) + normal_b
    tilted = np.einsum("ij,ij->i", _unit(bisector), -_unit(normals[idx])) < np.cos(1e-3)
    tilted &= np.linalg.norm(bisector, axis=1) > 1e-6
    src = np.flatnonzero(tilted)
    ray, loc2, nrm2, _ = ray_exits(mesh, points[idx[src]], bisector[src], max_hits)
    if len(ray):
        gap = np.linalg.norm(loc2 - contact_b[src[ray]], axis=1)
        order = np.lexsort((gap, ray))
        first = order[np.r_[True, ray[order][1:] != ray[order][:-1]]]
        idx = np.concatenate([idx, idx[src[ray[first]]]])
        contact_b = np.concatenate([contact_b, loc2[first]])
        normal_b = np.concatenate([normal_b, nrm2[first]])
    return idx, contact_b, normal_b


def cone_angles(
    contact_a: np.ndarray, contact_b: np.ndarray, normal_a: np.ndarray, normal_b: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Angles (rad) between the contact line and each inward normal: (n,), (n,)."""
    u = _unit(contact_b - contact_a)
    cos_a = np.einsum("ij,ij->i", u, -_unit(normal_a))
    cos_b = np.einsum("ij,ij->i", -u, -_unit(normal_b))
    return np.arccos(np.clip(cos_a, -1.0, 1.0)), np.arccos(np.clip(cos_b, -1.0, 1.0))


def force_closure(
    contact_a: np.ndarray,
    contact_b: np.ndarray,
    normal_a: np.ndarray,
    normal_b: np.ndarray,
    mu: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Two frictional point contacts: ``(ok (n,) bool, margin (n,) rad)``.

    Force closure iff the contact line is strictly inside both friction cones of half-angle
    ``atan μ``; ``margin = atan μ - max(angle_a, angle_b)``.
    """
    angle_a, angle_b = cone_angles(contact_a, contact_b, normal_a, normal_b)
    margin = np.arctan(mu) - np.maximum(angle_a, angle_b)
    return margin > 0.0, margin


def pad_points(mesh: trimesh.Trimesh, spacing_m: float, rng: np.random.Generator) -> np.ndarray:
    """Dense surface points for the pad check: vertices + area samples, (k, 3) m."""
    n = int(np.clip(mesh.area / spacing_m**2, 1000, 40000))
    samples, _ = sample_surface(mesh, n, rng)
    return np.vstack([np.asarray(mesh.vertices), samples])


def pad_fits(
    points: np.ndarray,
    contacts: np.ndarray,
    normals: np.ndarray,
    radius_m: float,
    tol_m: float,
) -> np.ndarray:
    """Whether the contact patch fits on the pad: the surface is locally flat or convex.

    contacts, normals: (n, 3), outward unit normals; points: (k, 3) the surface points
    (:func:`pad_points`). A contact fails when a surface point within ``radius_m`` (the pad's
    inscribed radius) of the contact, measured in the tangent plane, rises more than ``tol_m``
    above that plane: a concavity or a protrusion the pad would land on first. Only points
    within ``hypot(r, 4 r)`` of the contact count (obstacles further out are left to the
    gripper collision check). Every (contact, point) pair in one numba pass. Returns (n,) bool.
    """
    reach = float(np.hypot(radius_m, 4.0 * radius_m))
    return _pad_fits(
        np.ascontiguousarray(points, dtype=np.float64),
        np.ascontiguousarray(contacts, dtype=np.float64).reshape(-1, 3),
        np.ascontiguousarray(normals, dtype=np.float64).reshape(-1, 3),
        float(radius_m),
        float(tol_m),
        reach * reach,
    )


@nb.njit(cache=True, nogil=True)
def _pad_fits(points, contacts, normals, radius, tol, reach2):  # noqa: ANN001, ANN202
    """:func:`pad_fits`: a point counts when its squared distance is within ``reach2``; then
    its height above the tangent plane, ``h = rel · n``, and its distance from the normal
    line through the contact, ``|rel - h n|`` (the formulas of the per-contact loop this
    replaced, which gave the same answer on every contact of the dataset)."""
    ok = np.ones(len(contacts), dtype=np.bool_)
    for i in range(len(contacts)):
        c0, c1, c2 = contacts[i, 0], contacts[i, 1], contacts[i, 2]
        n0, n1, n2 = normals[i, 0], normals[i, 1], normals[i, 2]
        for k in range(len(points)):
            r0, r1, r2 = points[k, 0] - c0, points[k, 1] - c1, points[k, 2] - c2
            if r0 * r0 + r1 * r1 + r2 * r2 > reach2:
                continue
            h = r0 * n0 + r1 * n1 + r2 * n2
            if h <= tol:
                continue
            l0, l1, l2 = r0 - h * n0, r1 - h * n1, r2 - h * n2
            if np.sqrt(l0 * l0 + l1 * l1 + l2 * l2) < radius:
                ok[i] = False
                break
    return ok


def approach_axes(
    centre: np.ndarray, axis_y: np.ndarray, com: np.ndarray, n_rotations: int
) -> np.ndarray:
    """Approach directions about each contact axis: (n, n_rotations, 3), unit, ⟂ ``axis_y``.

    Rotation 0 points from the grasp centre towards the COM (projected ⟂ the axis); when that
    is degenerate (the centre on the axis through the COM), towards the least-aligned object
    axis.
    """
    to_com = com - centre
    ref = to_com - np.einsum("ij,ij->i", to_com, axis_y)[:, None] * axis_y
    degenerate = np.linalg.norm(ref, axis=1) < 1e-6
    if degenerate.any():
        basis = np.eye(3)[np.argmin(np.abs(axis_y[degenerate]), axis=1)]
        ref[degenerate] = (
            basis - np.einsum("ij,ij->i", basis, axis_y[degenerate])[:, None] * (axis_y[degenerate])
        )
    z0 = _unit(ref)
    x0 = np.cross(axis_y, z0)
    theta = 2.0 * np.pi * np.arange(n_rotations) / n_rotations
    return np.cos(theta)[None, :, None] * z0[:, None] + np.sin(theta)[None, :, None] * x0[:, None]


def grasp_frames(centre: np.ndarray, axis_y: np.ndarray, axis_z: np.ndarray) -> np.ndarray:
    """TCP frames from origin (n, 3), closing axis (n, 3), approach (n, 3): (n, 4, 4)."""
    frames = np.broadcast_to(np.eye(4), (len(centre), 4, 4)).copy()
    frames[:, :3, 0] = np.cross(axis_y, axis_z)
    frames[:, :3, 1] = axis_y
    frames[:, :3, 2] = axis_z
    frames[:, :3, 3] = centre
    return frames


def suppress_duplicates(
    obj_T_grasp: np.ndarray, order: np.ndarray, pos_tol_m: float, rot_tol_rad: float
) -> np.ndarray:
    """Greedy non-maximum suppression; ``order`` ranks candidates best first.

    Returns the kept indices (into ``obj_T_grasp``), best first.
    """
    if len(order) == 0:
        return order
    pos = obj_T_grasp[:, :3, 3]
    pairs = cKDTree(pos).query_pairs(pos_tol_m, output_type="ndarray")
    cos_tol = np.cos(rot_tol_rad)
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        same_z = np.einsum("ij,ij->i", obj_T_grasp[i, :3, 2], obj_T_grasp[j, :3, 2]) > cos_tol
        same_y = np.abs(np.einsum("ij,ij->i", obj_T_grasp[i, :3, 1], obj_T_grasp[j, :3, 1]))
        pairs = pairs[same_z & (same_y > cos_tol)]
    neighbours: list[list[int]] = [[] for _ in range(len(pos))]
    for i, j in pairs.tolist():
        neighbours[i].append(j)
        neighbours[j].append(i)
    suppressed = np.zeros(len(pos), dtype=bool)
    kept = []
    for k in order.tolist():
        if suppressed[k]:
            continue
        kept.append(k)
        suppressed[neighbours[k]] = True
    return np.asarray(kept, dtype=np.int64)


def closing_clear(
    checker: GripperObjectChecker,
    obj_T_tcp: np.ndarray,
    open_m: np.ndarray,
    jaw_m: np.ndarray,
    step_m: float,
) -> np.ndarray:
    """(n,) bool: the fingers clear the object at every opening from ``open_m`` down to
    ``jaw_m`` (n,) metres, at most ``step_m`` apart and the closed width included, as the grasp
    event of a motion closes them (the open width itself is not checked here)."""
    n = len(obj_T_tcp)
    k = np.maximum(1, np.ceil(np.round((open_m - jaw_m) / step_m, 9))).astype(np.int64)
    clear = np.ones(n, dtype=bool)
    for i in range(1, int(k.max(initial=0)) + 1):
        rows = np.flatnonzero(clear & (i <= k))
        if len(rows) == 0:
            break
        w = open_m[rows] + (i / k[rows]) * (jaw_m[rows] - open_m[rows])
        clear[rows] = ~checker.collides(obj_T_tcp[rows], w)
    return clear


def plan_grasps(
    mesh: trimesh.Trimesh,
    parts: list[tuple[np.ndarray, np.ndarray]],
    com_m: np.ndarray,
    gripper: Gripper,
    params: GraspParams,
    rng: np.random.Generator,
) -> GraspSet:
    """Force-closure, collision-free, de-duplicated grasps of ``gripper`` on ``mesh``.

    mesh: object mesh, metres; parts: convex parts [(vertices (k, 3) m, faces (f, 3))];
    com_m: (3,) centre of mass. ``stats`` counts the candidates that survive each step.
    """
    com = np.asarray(com_m, dtype=np.float64)
    c = gripper.clearance_m
    stats: dict[str, float] = {"n_samples": params.n_samples}
    points, normals = sample_surface(mesh, params.n_samples, rng)
    pad_cloud = pad_points(mesh, params.pad_point_spacing_m, rng)

    idx, contact_b, normal_b = opposite_contacts(mesh, points, normals, params.max_hits)
    contact_a, normal_a = points[idx], normals[idx]
    dist = np.linalg.norm(contact_b - contact_a, axis=1)
    stats["min_contact_distance_m"] = float(dist.min()) if len(dist) else float("nan")
    in_stroke = (dist >= gripper.stroke_min_m) & (dist + c <= gripper.stroke_max_m)
    contact_a, contact_b = contact_a[in_stroke], contact_b[in_stroke]
    normal_a, normal_b, dist = normal_a[in_stroke], normal_b[in_stroke], dist[in_stroke]
    stats["n_pairs_in_stroke"] = len(dist)

    ok, margin = force_closure(contact_a, contact_b, normal_a, normal_b, params.mu)
    stats["n_force_closure"] = int(ok.sum())
    axis_y = _unit(contact_b - contact_a)
    radius = min(gripper.pad_width_m, gripper.pad_length_m) / 2.0
    fc = np.flatnonzero(ok)
    fits = pad_fits(pad_cloud, contact_a[fc], normal_a[fc], radius, params.pad_tol_m)
    fits &= pad_fits(pad_cloud, contact_b[fc], normal_b[fc], radius, params.pad_tol_m)
    sel = fc[fits]
    stats["n_pad_fit"] = len(sel)

    contact_a, contact_b, normal_a, normal_b = (
        contact_a[sel],
        contact_b[sel],
        normal_a[sel],
        normal_b[sel],
    )
    margin, dist, axis_y = margin[sel], dist[sel], axis_y[sel]
    centre = (contact_a + contact_b) / 2.0
    n_rot = params.n_rotations
    axis_z = approach_axes(centre, axis_y, com, n_rot).reshape(-1, 3)
    rep = np.repeat(np.arange(len(sel)), n_rot)
    frames = grasp_frames(centre[rep], axis_y[rep], axis_z)
    jaw = dist[rep] + c
    stats["n_candidates"] = len(frames)

    checker = GripperObjectChecker(gripper, parts)
    open_m = gripper.open_jaw(jaw)
    free = ~checker.collides(frames, open_m)
    if params.closing_step_m is not None:
        rows = np.flatnonzero(free)
        sweep = closing_clear(checker, frames[rows], open_m[rows], jaw[rows], params.closing_step_m)
        stats["n_closing_collision"] = int((~sweep).sum())
        free[rows[~sweep]] = False
    stats["n_collision_free"] = int(free.sum())
    frames, jaw, rep = frames[free], jaw[free], rep[free]

    r_obj = max(float(np.max(np.linalg.norm(mesh.vertices - com, axis=1))), _EPS)
    com_term = 1.0 - np.minimum(np.linalg.norm(centre[rep] - com, axis=1) / r_obj, 1.0)
    w = params.com_weight
    quality = (1.0 - w) * margin[rep] / np.arctan(params.mu) + w * com_term
    order = np.lexsort((np.arange(len(quality)), -quality))
    kept = suppress_duplicates(frames, order, params.pos_tol_m, params.rot_tol_rad)
    stats["n_grasps"] = len(kept)
    r = rep[kept]
    return GraspSet(
        obj_T_grasp=frames[kept],
        jaw_width_m=jaw[kept],
        contact_a=contact_a[r],
        contact_b=contact_b[r],
        normal_a=normal_a[r],
        normal_b=normal_b[r],
        quality=quality[kept],
        margin_rad=margin[r],
        stats=stats,
    )
