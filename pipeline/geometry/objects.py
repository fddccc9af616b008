"""The paper's five test objects as parametric CSG solids built with manifold3d.

Every object is a boolean union/difference of manifold3d primitives (cubes, cylinders and
extruded polygons). All dimensions are in millimetres; the frame is z up with the object
resting on z = 0 and roughly centred on the origin in x and y.

The module is pure (no file I/O): :func:`build_object` returns vertices and faces,
:func:`to_trimesh` wraps them in a :class:`trimesh.Trimesh` for the stage that writes files.
Meshes are deterministic: the same name always yields identical arrays.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import trimesh
from manifold3d import CrossSection, Manifold, OpType

# Number of straight segments used to approximate a full circle. A multiple of 4, so that
# polygon vertices lie on the axis-aligned extremes and bounding boxes are exact.
CIRCLE_SEGMENTS = 64
# Segments per quarter circle for rounded rectangle corners.
CORNER_SEGMENTS = 8
# Overlap (mm) used so that unioned parts and cutting tools never share coplanar faces.
EPS = 0.5

# --- ttube: three-way tube (T-junction), all ends open --------------------------------------
TTUBE_OUTER_D = 30.0
TTUBE_INNER_D = 26.0
TTUBE_ARM_LENGTH = 45.0  # run arms along +-y, and branch along +z, measured from the junction

# --- drill: upright electric drill (battery base, grip, motor head, chuck on top) -----------
DRILL_BASE_SIZE = (117.0, 76.0, 25.0)
DRILL_BASE_CORNER_R = 10.0
DRILL_GRIP_SIZE = (59.0, 53.0)
DRILL_GRIP_CORNER_R = 20.0
DRILL_GRIP_X = -15.0  # grip centre (the grip sits behind the chuck axis)
DRILL_HEAD_SIZE = (76.0, 78.0)
DRILL_HEAD_CORNER_R = 15.0
DRILL_HEAD_X = -2.0
DRILL_HEAD_Z = (170.0, 245.0)
DRILL_CHUCK_D = 45.0
DRILL_CHUCK_X = 5.0
DRILL_HEIGHT = 272.0

# --- workpiece: bent sheet-metal L-bracket with gussets -------------------------------------
WP_THICKNESS = 3.2
WP_BASE_SIZE = (106.0, 50.0)  # x (long edge) by y
WP_UPRIGHT_WIDTH = 72.0  # along x, centred
WP_HEIGHT = 53.0
WP_HOLE_D = 12.0
WP_HOLE_X = 33.0  # holes at x = +-WP_HOLE_X
WP_HOLE_Y = -4.0
WP_GUSSET_LEG = 25.0

# --- connector: toy-plane front stay (block, hollow post, lateral pins) ---------------------
CON_BLOCK_SIZE = (30.0, 60.0, 20.0)
CON_POCKET_SIZE = (20.0, 48.0, 14.0)  # open pocket under the block
CON_POST_D = 24.0
CON_POST_BORE_D = 16.0
CON_POST_BORE_DEPTH = 72.0
CON_HEIGHT = 102.0
CON_PIN_D = 10.0
CON_SPAN = 122.0  # tip-to-tip length of the lateral pins along y

# --- planerear: toy-plane rear stay (plate, tapered fin, mounting boss) ---------------------
PR_PLATE_SIZE = (85.0, 115.0, 6.0)
PR_PLATE_CORNER_R = 8.0
PR_HOLE_D = 4.0
PR_HOLE_INSET = 8.0  # hole centres from the plate edges
PR_FIN_THICKNESS = 5.0
PR_FIN_BOTTOM = (-50.0, 50.0)  # y range of the fin root
PR_FIN_TOP = (-45.0, -5.0)  # y range of the fin tip (swept back towards -y)
PR_HEIGHT = 75.0
PR_BOSS_D = 24.0
PR_BOSS_HEIGHT = 12.0
PR_BOSS_Y = 35.0

TARGET_EXTENTS_MM: dict[str, tuple[float, float, float]] = {
    "ttube": (30.0, 90.0, 60.0),
    "drill": (117.0, 78.0, 272.0),
    "workpiece": (106.0, 50.0, 53.0),
    "connector": (30.0, 122.0, 102.0),
    "planerear": (85.0, 115.0, 75.0),
}
"""Target bounding-box extents (x, y, z) per object, mm, measured on the authors' meshes."""


@dataclass(frozen=True)
class GeneratedObject:
    """A triangulated CSG solid.

    Attributes:
        name: object name (a key of ``OBJECT_BUILDERS``).
        vertices: (n, 3) float64, mm.
        faces: (m, 3) int64 vertex indices, counter-clockwise seen from outside.
        volume_mm3: exact volume of the triangulated solid reported by manifold3d, mm^3.
        genus: topological genus of the boundary surface (number of through-holes).
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    volume_mm3: float
    genus: int


# --------------------------------------------------------------------------------------------
# primitive helpers
# --------------------------------------------------------------------------------------------


def _box(x: tuple[float, float], y: tuple[float, float], z: tuple[float, float]) -> Manifold:
    """Axis-aligned box spanning the given (min, max) ranges, mm."""
    size = (x[1] - x[0], y[1] - y[0], z[1] - z[0])
    return Manifold.cube(size).translate((x[0], y[0], z[0]))


def _cylinder(height: float, radius: float) -> Manifold:
    """Cylinder along +z from z = 0 with ``CIRCLE_SEGMENTS`` sides, mm.

    manifold3d 4 takes the segment count as ``quality`` (it was ``circular_segments`` in 2.x and
    3.x); the polygon is the same, so the generated STLs are unchanged.
    """
    return Manifold.cylinder(height, radius, quality=CIRCLE_SEGMENTS)


def _zcyl(diameter: float, z: tuple[float, float], x: float = 0.0, y: float = 0.0) -> Manifold:
    """Cylinder along z with the given diameter (mm) over the z range (min, max), mm."""
    return _cylinder(z[1] - z[0], diameter / 2.0).translate((x, y, z[0]))


def _ycyl(diameter: float, y: tuple[float, float], x: float = 0.0, z: float = 0.0) -> Manifold:
    """Cylinder along y with the given diameter (mm) over the y range (min, max), mm."""
    cyl = _cylinder(y[1] - y[0], diameter / 2.0)
    # rotating +90 deg about x maps +z onto -y, so the cylinder then spans y in [-h, 0]
    return cyl.rotate((90.0, 0.0, 0.0)).translate((x, y[1], z))


def _rounded_rect(width: float, depth: float, radius: float) -> np.ndarray:
    """Counter-clockwise outline of a centred rounded rectangle.

    Returns:
        (k, 2) float64 polygon, mm. Straight edges lie exactly on x = +-width/2, y = +-depth/2.
    """
    hx, hy = width / 2.0 - radius, depth / 2.0 - radius
    points = []
    for quarter, (cx, cy) in enumerate(((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))):
        angles = np.linspace(0.0, np.pi / 2.0, CORNER_SEGMENTS + 1) + quarter * np.pi / 2.0
        points.append(np.column_stack((cx + radius * np.cos(angles), cy + radius * np.sin(angles))))
    return np.concatenate(points)


def _prism_z(outline: np.ndarray, z: tuple[float, float], x: float = 0.0) -> Manifold:
    """Extrude a (k, 2) xy outline (mm) along z over the range (min, max), shifted by x, mm."""
    section = CrossSection([outline])
    return Manifold.extrude(section, z[1] - z[0]).translate((x, 0.0, z[0]))


def _prism_x(outline_yz: Sequence[tuple[float, float]], thickness: float, x0: float) -> Manifold:
    """Extrude a (k, 2) polygon given in (y, z), mm, along +x from x0 by thickness, mm."""
    polygon = np.asarray(outline_yz, dtype=np.float64)
    u, v = polygon[:, 0], polygon[:, 1]
    if np.dot(u, np.roll(v, -1)) - np.dot(v, np.roll(u, -1)) < 0.0:
        polygon = polygon[::-1]  # manifold3d's positive fill rule needs counter-clockwise
    section = CrossSection([polygon])
    # rotate (x, y, z) by 90 deg about x, then 90 deg about z: (u, v, w) -> (w, u, v)
    return Manifold.extrude(section, thickness).rotate((90.0, 0.0, 90.0)).translate((x0, 0, 0))


# --------------------------------------------------------------------------------------------
# object builders
# --------------------------------------------------------------------------------------------


def build_ttube(
    outer_d: float = TTUBE_OUTER_D, inner_d: float = TTUBE_INNER_D, arm: float = TTUBE_ARM_LENGTH
) -> Manifold:
    """Three-way tube: a run along y (-arm..arm) and a branch along +z, all ends open.

    The run axis lies at z = outer_d / 2 so the tube rests on z = 0; extents
    outer_d x 2*arm x (outer_d/2 + arm), mm.
    """
    axis_z = outer_d / 2.0
    outer = _ycyl(outer_d, (-arm, arm), z=axis_z) + _zcyl(outer_d, (axis_z, axis_z + arm))
    bore_run = _ycyl(inner_d, (-arm - EPS, arm + EPS), z=axis_z)
    bore_branch = _zcyl(inner_d, (axis_z, axis_z + arm + EPS))
    return outer - (bore_run + bore_branch)


def build_drill() -> Manifold:
    """Upright electric drill: battery base, rounded grip, motor head and a chuck on top, mm."""
    bx, by, bz = DRILL_BASE_SIZE
    base = _prism_z(_rounded_rect(bx, by, DRILL_BASE_CORNER_R), (0.0, bz))
    grip_outline = _rounded_rect(*DRILL_GRIP_SIZE, DRILL_GRIP_CORNER_R)
    grip = _prism_z(grip_outline, (bz - EPS, DRILL_HEAD_Z[0] + EPS), x=DRILL_GRIP_X)
    head_outline = _rounded_rect(*DRILL_HEAD_SIZE, DRILL_HEAD_CORNER_R)
    head = _prism_z(head_outline, DRILL_HEAD_Z, x=DRILL_HEAD_X)
    chuck = _zcyl(DRILL_CHUCK_D, (DRILL_HEAD_Z[1] - EPS, DRILL_HEIGHT), x=DRILL_CHUCK_X)
    return base + grip + head + chuck


def _workpiece_gusset(x0: float, t: float, leg: float) -> Manifold:
    """Right-triangle gusset (legs ``leg``, thickness ``t``) in the inner corner of the L, mm."""
    y_inner = WP_BASE_SIZE[1] / 2.0 - t
    # the triangle overlaps the plates by EPS so the union merges into one body
    tri = [(y_inner + EPS, t - EPS), (y_inner - leg, t - EPS), (y_inner + EPS, t + leg)]
    return _prism_x(tri, t, x0)


def build_workpiece() -> Manifold:
    """Sheet-metal L-bracket: base plate with two through-holes, upright plate, two gussets, mm."""
    t = WP_THICKNESS
    half_x, half_y = WP_BASE_SIZE[0] / 2.0, WP_BASE_SIZE[1] / 2.0
    half_up = WP_UPRIGHT_WIDTH / 2.0
    base = _box((-half_x, half_x), (-half_y, half_y), (0.0, t))
    upright = _box((-half_up, half_up), (half_y - t, half_y), (0.0, WP_HEIGHT))
    gussets = _workpiece_gusset(-half_up, t, WP_GUSSET_LEG) + _workpiece_gusset(
        half_up - t, t, WP_GUSSET_LEG
    )
    holes = Manifold.batch_boolean(
        [_zcyl(WP_HOLE_D, (-EPS, t + EPS), x=sx * WP_HOLE_X, y=WP_HOLE_Y) for sx in (-1, 1)],
        OpType.Add,
    )
    return base + upright + gussets - holes


def build_connector() -> Manifold:
    """Toy-plane front stay: block with an open pocket below, hollow post, two lateral pins, mm."""
    bx, by, bz = CON_BLOCK_SIZE
    px, py, pz = CON_POCKET_SIZE
    block = _box((-bx / 2, bx / 2), (-by / 2, by / 2), (0.0, bz))
    pocket = _box((-px / 2, px / 2), (-py / 2, py / 2), (-EPS, pz))
    post = _zcyl(CON_POST_D, (bz - EPS, CON_HEIGHT))
    bore = _zcyl(CON_POST_BORE_D, (CON_HEIGHT - CON_POST_BORE_DEPTH, CON_HEIGHT + EPS))
    half_span = CON_SPAN / 2.0
    pin_z = bz / 2.0  # pins leave the block's end faces at mid-height
    pins = _ycyl(CON_PIN_D, (-half_span, -by / 2 + EPS), z=pin_z) + _ycyl(
        CON_PIN_D, (by / 2 - EPS, half_span), z=pin_z
    )
    return (block - pocket) + post + pins - bore


def build_planerear() -> Manifold:
    """Toy-plane rear stay: rounded plate with four holes, swept trapezoidal fin and a boss, mm."""
    px, py, pz = PR_PLATE_SIZE
    plate = _prism_z(_rounded_rect(px, py, PR_PLATE_CORNER_R), (0.0, pz))
    hx, hy = px / 2.0 - PR_HOLE_INSET, py / 2.0 - PR_HOLE_INSET
    holes = Manifold.batch_boolean(
        [
            _zcyl(PR_HOLE_D, (-EPS, pz + EPS), x=sx * hx, y=sy * hy)
            for sx in (-1, 1)
            for sy in (-1, 1)
        ],
        OpType.Add,
    )
    fin_outline = [
        (PR_FIN_BOTTOM[0], pz - EPS),
        (PR_FIN_BOTTOM[1], pz - EPS),
        (PR_FIN_TOP[1], PR_HEIGHT),
        (PR_FIN_TOP[0], PR_HEIGHT),
    ]
    fin = _prism_x(fin_outline, PR_FIN_THICKNESS, -PR_FIN_THICKNESS / 2.0)
    boss = _zcyl(PR_BOSS_D, (pz - EPS, pz + PR_BOSS_HEIGHT), y=PR_BOSS_Y)
    return plate - holes + fin + boss


OBJECT_BUILDERS: dict[str, Callable[[], Manifold]] = {
    "ttube": build_ttube,
    "drill": build_drill,
    "workpiece": build_workpiece,
    "connector": build_connector,
    "planerear": build_planerear,
}
"""Object name -> zero-argument builder returning the CSG solid (mm)."""


# --------------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------------


def build_object(name: str) -> GeneratedObject:
    """Build the named object and triangulate it.

    Args:
        name: one of ``OBJECT_BUILDERS``.

    Returns:
        The triangulated solid (vertices (n, 3) float64 mm, faces (m, 3) int64).

    Raises:
        KeyError: for an unknown name; the message lists the valid names.
        RuntimeError: if manifold3d reports an error or an empty result.
    """
    try:
        builder = OBJECT_BUILDERS[name]
    except KeyError:
        valid = ", ".join(sorted(OBJECT_BUILDERS))
        raise KeyError(f"unknown object {name!r}; valid names: {valid}") from None
    solid = builder()
    if solid.is_empty():
        raise RuntimeError(f"CSG for {name!r} is empty (status {solid.status()})")
    mesh = solid.to_mesh64()
    vertices = np.ascontiguousarray(np.asarray(mesh.vert_properties)[:, :3], dtype=np.float64)
    faces = np.ascontiguousarray(np.asarray(mesh.tri_verts), dtype=np.int64)
    return GeneratedObject(
        name=name,
        vertices=vertices,
        faces=faces,
        volume_mm3=float(solid.volume()),
        genus=int(solid.genus()),
    )


def to_trimesh(obj: GeneratedObject) -> trimesh.Trimesh:
    """Wrap a generated object as an unprocessed :class:`trimesh.Trimesh` (mm)."""
    return trimesh.Trimesh(vertices=obj.vertices.copy(), faces=obj.faces.copy(), process=False)
