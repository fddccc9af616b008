"""Collision meshes of a URDF: where their files are, and the coal shapes they become.

===========  ==================================================================================
mesh_mode    each ``<collision><geometry><mesh>`` of the URDF becomes
===========  ==================================================================================
``hull``     one ``coal.Convex`` that contains the convex hull of the mesh's (scaled) vertices
             and lies within :data:`HULL_TOLERANCE_M` (2 mm) of it: a subset of the hull's
             vertices (their hull), swept by a sphere of radius r <= 2 mm (coal's swept-sphere
             radius) such that every hull vertex lies within r of it (:func:`simplified_hull`);
             the default, fast (GJK on a small polytope) and never smaller than the mesh
``coacd``    the ``coal.Convex`` parts of an approximate convex decomposition (coacd), tighter
             around concave links; slow to build, so cached on disk (:data:`DISK_CACHE`)
``bvh``      the triangle mesh itself (``coal.BVHModelOBBRSS``): exact surface, slowest
===========  ==================================================================================

Hull mode's guarantee: the simplified polytope P is the hull of some of the exact hull H's
vertices, so P is inside H; each vertex of H is within r of P (r is the largest such distance,
computed exactly over H's vertices, plus :data:`HULL_RADIUS_PAD_M`), so P swept by r contains H
(the swept set is convex), and every point of it is within r <= 2 mm of H. A collision of H is
therefore always a collision of the swept P; the converse may fail by at most 2 mm. Measured on
TALOS (example-robot-data, 24 distinct collision meshes; ``benchmarks/collision.py``): 6741
hull vertices become 1966, r <= 1.99 mm, volume +17 % at most (small wrist and motor parts),
21.6-22.0 k checks per CPU second against 16.1-19.4 k with exact hulls in the same run, and
about 1 s more to build (once per process). Hulls of at most :data:`HULL_KEEP_VERTICES`
vertices are kept exact (r = 0), and so is every primitive.

The files are read by pinocchio's URDF loader (assimp: STL, DAE, OBJ, ...), which applies the
``scale`` attribute (a negative factor mirrors); shapes are cached per process by file, size,
modification time, scale, mode and hull tolerance. Primitives (box, cylinder, sphere) are
never touched.

Paths: ``package://<pkg>/<rest>`` is ``<d>/<pkg>/<rest>`` or ``<d>/<rest>`` for each search
folder ``d``, or ``<a>/<rest>`` for a folder ``a`` named ``<pkg>`` above the URDF; a relative
path is taken from the URDF's folder, then from each search folder; ``file://`` is dropped.
Search folders: the config's ``robot.package_dirs`` (relative to the project root), then the
share folders of installed packages that ship robot descriptions (:data:`DESCRIPTION_PACKAGES`,
located through ``importlib.metadata``; no environment variable is read).
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import logging
import xml.etree.ElementTree as ET
from pathlib import Path

import coal
import numpy as np
import trimesh

from pipeline.errors import ConfigError, RobotModelError
from pipeline.robot.gripper import convex_shape

log = logging.getLogger(__name__)

MESH_MODES = ("hull", "coacd", "bvh")
# installed distributions that ship robot descriptions -> their share folder inside the wheel
DESCRIPTION_PACKAGES = {"example-robot-data": "cmeel.prefix/share"}
DISK_CACHE = Path.home() / ".cache" / "pipeline" / "robot_meshes"
COACD_THRESHOLD = 0.05  # concavity: lower = more, finer parts
COACD_MAX_PARTS = 8  # per mesh
HULL_TOLERANCE_M = 2e-3  # hull mode: the simplified hull lies within this of the exact hull
HULL_RADIUS_PAD_M = 1e-9  # added to the sphere radius: rounding of the distances
HULL_KEEP_VERTICES = 64  # hulls with at most this many vertices are kept exact
# a simplified hull starts from the hull's extreme vertices in these 26 directions
_START_DIRECTIONS = (
    np.array([d for d in np.ndindex(3, 3, 3) if d != (1, 1, 1)], dtype=np.float64) - 1.0
)

_SHAPES: dict[tuple, list[coal.CollisionGeometry]] = {}


def installed_share_dirs() -> list[Path]:
    """Share folders of the installed :data:`DESCRIPTION_PACKAGES` (missing ones skipped)."""
    out = []
    for dist, sub in DESCRIPTION_PACKAGES.items():
        try:
            path = Path(str(importlib.metadata.distribution(dist).locate_file(sub)))
        except importlib.metadata.PackageNotFoundError:
            continue
        if path.is_dir():
            out.append(path)
    return out


def search_dirs(package_dirs: list[str] | tuple[str, ...]) -> tuple[Path, ...]:
    """The config's package folders (absolute, from the working directory), then the share
    folders of installed description packages."""
    return tuple(Path(d).resolve() for d in package_dirs) + tuple(installed_share_dirs())


def resolve(
    filename: str, urdf_dir: Path, dirs: tuple[Path, ...]
) -> tuple[Path | None, list[Path]]:
    """The file a URDF mesh ``filename`` names, or None; and every path tried, in order."""
    tried: list[Path] = []
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        pkg, _, sub = rest.partition("/")
        cands = [c for d in dirs for c in (d / rest, d / sub)]
        up = urdf_dir.resolve()
        cands += [a / sub for a in (up, *up.parents) if a.name == pkg]
    else:
        path = Path(filename.removeprefix("file://"))
        cands = [path] if path.is_absolute() else [urdf_dir / path, *(d / path for d in dirs)]
    for c in cands:
        tried.append(c)
        if c.is_file():
            return c.resolve(), tried
    return None, tried


def collision_meshes(root: ET.Element) -> list[tuple[str, ET.Element]]:
    """(link name, <mesh> element) of every collision mesh of a parsed URDF, in file order."""
    return [
        (link.get("name", ""), mesh)
        for link in root.findall("link")
        for col in link.findall("collision")
        for mesh in col.findall("geometry/mesh")
    ]


def with_resolved_meshes(
    urdf_xml: str, root: ET.Element, urdf_dir: Path, dirs: tuple[Path, ...], where: str
) -> str:
    """The URDF text with every collision mesh's filename made absolute.

    Unchanged (the same string) when the URDF has no collision mesh. ConfigError naming the
    link, the file and the paths tried when a mesh is not found.
    """
    meshes = collision_meshes(root)
    if not meshes:
        return urdf_xml
    root = ET.fromstring(urdf_xml)  # a copy to edit
    for link, mesh in collision_meshes(root):
        name = mesh.get("filename", "")
        found, tried = resolve(name, urdf_dir, dirs)
        if found is None:
            shown = ", ".join(str(t) for t in tried[:6]) + (" ..." if len(tried) > 6 else "")
            raise ConfigError(
                f"{where}: link '{link}': collision mesh '{name}' not found (tried: {shown}); "
                "add the folder that holds the package to robot.package_dirs"
            )
        mesh.set("filename", str(found))
    return ET.tostring(root, encoding="unicode")


def mesh_shapes(bvh: coal.BVHModelBase, path: str, scale: np.ndarray, mode: str) -> list:
    """The coal shapes one loaded collision mesh becomes in ``mode`` (cached per process).

    bvh: the mesh as pinocchio loaded it (vertices scaled, metres); path, scale: its file and
    the URDF's scale, the cache key with the file's size and modification time.
    """
    if mode not in MESH_MODES:
        raise ConfigError(
            f"unknown robot.collision.mesh_mode '{mode}'; valid modes are: {', '.join(MESH_MODES)}"
        )
    if mode == "bvh":
        return [bvh]
    st = Path(path).stat()
    tol = HULL_TOLERANCE_M if mode == "hull" else 0.0
    key = (str(path), st.st_size, st.st_mtime_ns, tuple(np.round(scale, 12)), mode, tol)
    if key not in _SHAPES:
        v = np.asarray(bvh.vertices(), dtype=np.float64)
        try:
            _SHAPES[key] = _hull_shapes(v) if mode == "hull" else _coacd_shapes(v, bvh, scale, key)
        except Exception as exc:  # qhull on a flat or empty mesh
            raise RobotModelError(f"{path}: no convex hull of this mesh ({exc})") from None
    return _SHAPES[key]


def _hull_shapes(v: np.ndarray) -> list[coal.CollisionGeometry]:
    sv, sf, radius = simplified_hull(v, HULL_TOLERANCE_M)
    shape = convex_shape(sv, sf)
    shape.setSweptSphereRadius(radius + HULL_RADIUS_PAD_M if radius > 0 else 0.0)
    return [shape]


def _coacd_shapes(
    v: np.ndarray, bvh: coal.BVHModelBase, scale: np.ndarray, key: tuple
) -> list[coal.CollisionGeometry]:
    f = np.asarray([[t[0], t[1], t[2]] for t in _triangles(bvh)], dtype=np.int64)
    if np.prod(np.sign(scale)) < 0:  # a mirroring scale turns the faces inside out
        f = f[:, ::-1]
    return [convex_shape(pv, pf) for pv, pf in _coacd_cached(v, f, key)]


def hull(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex hull of points (k, 3) metres: vertices (h, 3) and outward faces (f, 3)."""
    h = trimesh.convex.convex_hull(np.asarray(vertices, dtype=np.float64))
    return np.asarray(h.vertices), np.asarray(h.faces)


def simplified_hull(vertices: np.ndarray, tol_m: float) -> tuple[np.ndarray, np.ndarray, float]:
    """A few of the hull's vertices whose hull, swept by a sphere, contains the exact hull.

    vertices: (k, 3) metres. Returns vertices (h, 3), outward faces (f, 3) and the sphere radius
    r <= ``tol_m`` (metres): every input vertex lies within r of the returned polytope, so the
    polytope swept by a sphere of radius r contains the exact hull, and, the polytope being
    inside the exact hull, lies within r of it. The exact hull (r = 0) when ``tol_m <= 0`` or the
    hull has at most :data:`HULL_KEEP_VERTICES` vertices. Greedy: start from the extreme
    vertices in 26 directions, then add, beyond each face, the vertex farthest outside it while
    any vertex is more than ``tol_m`` away.
    """
    hv, hf = hull(vertices)
    if tol_m <= 0 or len(hv) <= HULL_KEEP_VERTICES:
        return hv, hf, 0.0
    chosen = set(np.argmax(hv @ _START_DIRECTIONS.T, axis=0).tolist())
    while True:
        sv, sf = hull(hv[sorted(chosen)])
        excess = _plane_excess(hv, sv, sf)  # (k, f): > 0 outside that face's plane
        beyond = excess.max(axis=0) > tol_m
        if beyond.any():
            chosen |= set(np.argmax(excess[:, beyond], axis=0).tolist())
            continue
        dist = distance_outside(hv, sv, sf)
        if dist.max() <= tol_m:
            return sv, sf, float(dist.max())
        chosen.add(int(np.argmax(dist)))  # near an edge the plane excess underestimates


def _plane_excess(points: np.ndarray, sv: np.ndarray, sf: np.ndarray) -> np.ndarray:
    """(p, f) metres: how far each point lies outside each face's plane of a convex polytope."""
    n = np.cross(sv[sf[:, 1]] - sv[sf[:, 0]], sv[sf[:, 2]] - sv[sf[:, 0]])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return points @ n.T - np.einsum("fi,fi->f", n, sv[sf[:, 0]])


def distance_outside(points: np.ndarray, sv: np.ndarray, sf: np.ndarray) -> np.ndarray:
    """Distance (p,) metres from points (p, 3) to a convex polytope (vertices sv, outward faces
    sf): 0 inside, else the distance to its nearest triangle."""
    out = np.zeros(len(points))
    outside = np.flatnonzero(_plane_excess(points, sv, sf).max(axis=1) > 0)
    if len(outside) == 0:
        return out
    tris = sv[sf]
    p = np.repeat(points[outside], len(tris), axis=0)
    closest = trimesh.triangles.closest_point(np.tile(tris, (len(outside), 1, 1)), p)
    out[outside] = np.linalg.norm(closest - p, axis=1).reshape(len(outside), -1).min(axis=1)
    return out


def _triangles(bvh: coal.BVHModelBase) -> list:
    return [bvh.tri_indices(i) for i in range(bvh.num_tris)]


def _coacd_cached(v: np.ndarray, f: np.ndarray, key: tuple) -> list[tuple[np.ndarray, np.ndarray]]:
    digest = hashlib.sha1(
        repr((COACD_THRESHOLD, COACD_MAX_PARTS)).encode() + v.tobytes() + f.tobytes()
    ).hexdigest()
    path = DISK_CACHE / f"{digest}.npz"
    if path.is_file():
        with np.load(path) as z:
            n = int(z["n"])
            return [(z[f"v{i}"], z[f"f{i}"]) for i in range(n)]
    import coacd

    log.info("coacd: decomposing %s (scale %s)", key[0], key[3])
    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(v, f), threshold=COACD_THRESHOLD, max_convex_hull=COACD_MAX_PARTS
    )
    out = [hull(np.asarray(pv)) for pv, _ in parts] or [hull(v)]
    DISK_CACHE.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    arrays = {f"v{i}": pv for i, (pv, _) in enumerate(out)}
    arrays |= {f"f{i}": pf for i, (_, pf) in enumerate(out)}
    np.savez(tmp, n=np.array(len(out)), **arrays)  # type: ignore[arg-type]
    tmp.replace(path)
    return out
