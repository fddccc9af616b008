"""Mesh cleanup, mass properties and convex decomposition (pure: meshes in, meshes out).

The steps of the ``mesh`` stage, each a function a test can call: :func:`scale_to_metres`,
:func:`clean`, :func:`repair`, :func:`mass_properties`, :func:`convex_decomposition`, and
:func:`bounded_decomposition`, which refines the decomposition until :func:`hull_error` is
within a bound.
Problems with the input raise :class:`~pipeline.errors.InputError` with a one-line message; the
stage prefixes the file name.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import coacd
import numpy as np
import trimesh
from scipy.spatial import cKDTree

from pipeline.errors import ConfigError, InputError

log = logging.getLogger(__name__)

UNITS_TO_M = {"m": 1.0, "cm": 0.01, "mm": 0.001, "um": 1e-6, "in": 0.0254}
MIN_THICKNESS_M = 1e-5  # a mesh thinner than this along any axis is flat
MIN_EXTENT_M = 1e-3  # an object smaller than this across is a units mistake (m read as mm)


@dataclass
class CleanReport:
    """What :func:`clean` and :func:`repair` changed."""

    n_bodies_in: int
    n_bodies_dropped: int
    repaired: bool
    watertight: bool


def scale_to_metres(mesh: trimesh.Trimesh, units: str) -> tuple[trimesh.Trimesh, float]:
    """Return a copy of ``mesh`` in metres and the scale factor applied."""
    if units not in UNITS_TO_M:
        raise ConfigError(f"unknown units '{units}'; units are: {', '.join(UNITS_TO_M)}")
    scale = UNITS_TO_M[units]
    out = mesh.copy()
    out.apply_scale(scale)
    return out, scale


def check_size(mesh_m: trimesh.Trimesh, units: str, max_extent_m: float, warn_m: float) -> None:
    """Reject a mesh whose size in metres says its declared units are wrong."""
    extent = float(np.max(mesh_m.extents))
    if extent > max_extent_m:
        raise InputError(
            f"mesh is {extent:.3g} m across with units={units}, more than the {max_extent_m} m "
            f"allowed: are the units right?"
        )
    if extent > warn_m:
        log.warning("mesh is %.3g m across with units=%s: are the units right?", extent, units)


def clean(mesh: trimesh.Trimesh, sliver_fraction: float) -> tuple[trimesh.Trimesh, CleanReport]:
    """Merge duplicate vertices, drop degenerate and duplicate faces and small stray bodies.

    Bodies whose volume (area, for open bodies) is below ``sliver_fraction`` of the largest
    body's are dropped; winding and normals are made consistent and outward.
    """
    if not np.all(np.isfinite(mesh.vertices)):
        bad = int((~np.isfinite(mesh.vertices)).any(axis=1).sum())
        raise InputError(f"mesh has {bad} vertices with non-finite (NaN/inf) coordinates")
    m = trimesh.Trimesh(mesh.vertices.copy(), mesh.faces.copy(), process=False)
    m.merge_vertices()
    m.update_faces(m.nondegenerate_faces(height=1e-12))
    m.update_faces(m.unique_faces())
    m.remove_unreferenced_vertices()
    if len(m.faces) == 0:
        raise InputError("mesh has no non-degenerate faces")
    bodies = m.split(only_watertight=False, repair=False)
    sizes = np.array([abs(b.volume) if b.is_watertight else b.area for b in bodies])
    keep = sizes >= sliver_fraction * sizes.max()
    if keep.sum() < len(bodies):
        log.info(
            "dropped %d stray bodies below %.3g of the largest", (~keep).sum(), sliver_fraction
        )
    kept = [b for b, k in zip(bodies, keep, strict=True) if k]
    vertices = np.vstack([b.vertices for b in kept])
    offsets = np.cumsum([0] + [len(b.vertices) for b in kept[:-1]])
    faces = np.vstack([b.faces + o for b, o in zip(kept, offsets, strict=True)])
    m = trimesh.Trimesh(vertices, faces, process=True)
    trimesh.repair.fix_winding(m)
    trimesh.repair.fix_normals(m, multibody=True)
    report = CleanReport(len(bodies), int((~keep).sum()), False, bool(m.is_watertight))
    return m, report


def repair(mesh: trimesh.Trimesh, report: CleanReport) -> trimesh.Trimesh:
    """Fill holes of an open mesh; the report records whether it was needed and worked."""
    if mesh.is_watertight:
        return mesh
    m = mesh.copy()
    trimesh.repair.fill_holes(m)
    trimesh.repair.fix_normals(m, multibody=True)
    report.repaired = True
    report.watertight = bool(m.is_watertight)
    if not m.is_watertight:
        log.warning("mesh is not watertight after hole filling; mass from a voxel fill")
    return m


@dataclass
class MassProperties:
    """Volume (m³), mass (kg), centre of mass (m, object frame) and inertia of a solid
    of uniform density."""

    volume_m3: float
    mass_kg: float
    com_m: np.ndarray  # (3,)
    inertia: np.ndarray  # (3, 3) kg m^2 about the COM, object axes


def mass_properties(mesh: trimesh.Trimesh, density_kg_m3: float) -> MassProperties:
    """Volume, mass, centre of mass and inertia of a solid of uniform density.

    A watertight mesh uses trimesh's exact surface integrals; an open one a voxel fill (the
    robust fallback), since surface integrals of an open mesh are meaningless.
    """
    if density_kg_m3 <= 0:
        raise ConfigError(f"density must be positive, got {density_kg_m3}")
    if float(np.max(mesh.extents)) < MIN_EXTENT_M:  # before "flat": a tiny mesh is thin too
        raise InputError(
            f"mesh is {float(np.max(mesh.extents)):.2g} m across, volume "
            f"{abs(float(mesh.volume)):.2g} m³: is object.units right?"
        )
    if float(np.min(mesh.extents)) < MIN_THICKNESS_M:
        raise InputError(f"mesh is flat (extents {np.round(mesh.extents, 6).tolist()} m)")
    if mesh.is_watertight:
        props = mesh.mass_properties
        volume = float(props.volume)
        com = np.asarray(props.center_mass, dtype=np.float64)
        inertia = np.asarray(props.inertia, dtype=np.float64) * density_kg_m3
    else:
        pitch = float(np.max(mesh.extents)) / 100.0
        points = mesh.voxelized(pitch).fill().points
        volume = len(points) * pitch**3
        com = points.mean(axis=0)
        d = points - com
        cov = d.T @ d * pitch**3
        inertia = (np.trace(cov) * np.eye(3) - cov) * density_kg_m3
    if volume <= 1e-12:
        raise InputError(f"mesh encloses no volume ({volume:.3g} m^3): flat or inside-out")
    return MassProperties(volume, volume * density_kg_m3, com, inertia)


@dataclass
class CoacdParams:
    """Settings of coacd's approximate convex decomposition (:func:`convex_decomposition`)."""

    threshold: float = 0.08
    resolution: int = 1000
    max_convex_hull: int = 40
    mcts_iterations: int = 60
    mcts_nodes: int = 15
    mcts_max_depth: int = 3  # coacd's default; not a stage parameter (benchmarks vary it)
    preprocess_resolution: int = 40
    seed: int = 0


def convex_decomposition(
    mesh: trimesh.Trimesh, params: CoacdParams
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Approximate convex decomposition with coacd: parts as (vertices (k, 3) m, faces (f, 3)).

    Deterministic for a given seed; parts are ordered by descending volume, then centroid.
    """
    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)),
        threshold=params.threshold,
        max_convex_hull=params.max_convex_hull,
        preprocess_mode="auto",
        preprocess_resolution=params.preprocess_resolution,
        resolution=params.resolution,
        mcts_nodes=params.mcts_nodes,
        mcts_iterations=params.mcts_iterations,
        mcts_max_depth=params.mcts_max_depth,
        seed=params.seed,
    )
    out = []
    for v, f in parts:
        hull = trimesh.Trimesh(np.asarray(v, dtype=np.float64), np.asarray(f), process=True)
        hull = hull.convex_hull
        out.append((np.asarray(hull.vertices), np.asarray(hull.faces, dtype=np.int64)))
    out.sort(key=lambda p: (-_hull_volume(p), *np.round(p[0].mean(axis=0), 9)))
    return out


def _hull_volume(part: tuple[np.ndarray, np.ndarray]) -> float:
    return float(trimesh.Trimesh(part[0], part[1], process=False).volume)


def hull_error(
    mesh: trimesh.Trimesh,
    parts: list[tuple[np.ndarray, np.ndarray]],
    n_surface: int = 200_000,
    n_part: int = 2_000,
    seed: int = 0,
) -> float:
    """How far the convex parts overfill the object, m: the largest distance from a point of a
    part's surface that lies outside the object to the object's surface.

    Sampled (deterministic for ``seed``): ``n_part`` points on each part's surface, distances to
    ``n_surface`` points on the object's surface, so the figure is within about that sample
    spacing of the exact one (exact pieces of a 100 mm object measure < 1 mm). Inside means
    inside any of the object's closed bodies (an authored mesh of overlapping bodies counts its
    overlaps as inside, which a parity test on the whole mesh would not). This is the error
    that matters for grasps and contacts: a hull that bridges a gap 12 mm deep makes the
    gripper collide 12 mm before it touches the part.
    """
    if not parts:
        return 0.0
    q, _ = trimesh.sample.sample_surface(mesh, n_surface, seed=seed)
    tree = cKDTree(q)
    bodies = mesh.split(only_watertight=False)
    closed = [b for b in bodies if b.is_watertight]
    worst = 0.0
    for i, (v, f) in enumerate(parts):
        hull = trimesh.Trimesh(v, f, process=False)
        p, _ = trimesh.sample.sample_surface(hull, n_part, seed=seed + 1 + i)
        if len(closed) == len(bodies):
            inside = np.zeros(len(p), dtype=bool)
            for b in closed:
                inside |= b.contains(p)
        else:  # an open body has no inside of its own: the whole mesh's ray parity
            inside = mesh.contains(p)
        if (~inside).any():
            d, _ = tree.query(p[~inside])
            worst = max(worst, float(d.max()))
    return worst


@dataclass
class Decomposition:
    """Convex parts and how they were found (:func:`bounded_decomposition`)."""

    parts: list[tuple[np.ndarray, np.ndarray]]
    hull_error_m: float
    threshold: float  # coacd's concavity threshold that gave these parts
    tries: int  # coacd runs
    within_bound: bool


def bounded_decomposition(
    mesh: trimesh.Trimesh, params: CoacdParams, max_error_m: float, min_threshold: float
) -> Decomposition:
    """The parts of coacd with :func:`hull_error` at most ``max_error_m`` where coacd can give them.

    Starts at ``params.threshold``; while the error is above the bound, halves the threshold
    (finer parts) down to ``min_threshold``. Keeps the first decomposition within the bound, or
    else the one with the smallest error (fewest parts on a tie), with ``within_bound`` False.
    An object within the bound at the configured threshold costs one coacd run and one error
    check, and its parts are exactly :func:`convex_decomposition`'s.
    """
    if max_error_m <= 0 or not 0 < min_threshold <= params.threshold:
        raise ConfigError(
            f"mesh.coacd_max_hull_error_m={max_error_m} and mesh.coacd_min_threshold="
            f"{min_threshold} need a positive bound and 0 < min_threshold <= coacd_threshold "
            f"({params.threshold})"
        )
    best: Decomposition | None = None
    threshold, tries = params.threshold, 0
    while True:
        parts = convex_decomposition(mesh, replace(params, threshold=threshold))
        tries += 1
        error = hull_error(mesh, parts, seed=params.seed)
        found = Decomposition(parts, error, threshold, tries, error <= max_error_m)
        if found.within_bound:
            return found
        if best is None or (error, len(parts)) < (best.hull_error_m, len(best.parts)):
            best = found
        log.info(
            "coacd threshold %.4g: %d parts overfill by %.1f mm, more than %.1f mm",
            threshold,
            len(parts),
            error * 1e3,
            max_error_m * 1e3,
        )
        if threshold / 2 < min_threshold * (1 - 1e-9):
            best.tries = tries
            return best
        threshold /= 2
