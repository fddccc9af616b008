"""A mesh version of the user's two-arm test robot (tests/data/robots/twoarm), written on demand.

Every box, sphere and plain cylinder of ``twoarm.urdf`` becomes a unit mesh with the primitive's
size as the URDF ``scale``: boxes a unit cube STL and spheres a unit icosphere STL through
``package://meshy_description/meshes/...``, cylinders a unit cylinder OBJ by a relative path
(``../meshes/cylinder.obj``), the base a COLLADA (DAE) box. Capsule-named cylinders stay
primitives. Layout::

    <root>/meshy_description/urdf/meshy.urdf
    <root>/meshy_description/meshes/{box.stl, sphere.stl, cylinder.obj, base.dae}
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import trimesh

from pipeline.config import RobotConfig

from .helpers import ROOT, user_config

TWOARM = ROOT / "tests" / "data" / "robots" / "twoarm" / "twoarm.urdf"
PKG = "package://meshy_description/meshes"


def _dae(mesh: trimesh.Trimesh) -> str:
    """A minimal COLLADA 1.4 document holding one triangle mesh (Z up, metres)."""
    pos = " ".join(f"{x:.9g}" for x in np.asarray(mesh.vertices).ravel())
    idx = " ".join(str(int(i)) for i in np.asarray(mesh.faces).ravel())
    nv, nf = len(mesh.vertices), len(mesh.faces)
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="m"><mesh>
    <source id="p"><float_array id="pa" count="{3 * nv}">{pos}</float_array>
      <technique_common><accessor source="#pa" count="{nv}" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="{nf}"><input semantic="VERTEX" source="#v" offset="0"/>
      <p>{idx}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n">
    <instance_geometry url="#m"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


def write_meshy(root: Path, missing: str | None = None) -> Path:
    """Write the mesh robot under ``root``; returns the URDF path. ``missing``: a mesh file
    name (e.g. 'sphere.stl') left out, to test the error."""
    pkg = root / "meshy_description"
    (pkg / "urdf").mkdir(parents=True, exist_ok=True)
    (pkg / "meshes").mkdir(parents=True, exist_ok=True)
    files = {
        "box.stl": trimesh.creation.box((1.0, 1.0, 1.0)),
        "sphere.stl": trimesh.creation.icosphere(subdivisions=3, radius=1.0),
        "cylinder.obj": trimesh.creation.cylinder(radius=1.0, height=1.0, sections=48),
    }
    for name, mesh in files.items():
        if name != missing:
            mesh.export(pkg / "meshes" / name)
    if missing != "base.dae":
        (pkg / "meshes" / "base.dae").write_text(_dae(trimesh.creation.box((1.0, 1.0, 1.0))))
    text = TWOARM.read_text()
    base, rest = text.split("</link>", 1)
    base = re.sub(r'<box size="([^"]+)"/>', rf'<mesh filename="{PKG}/base.dae" scale="\1"/>', base)
    rest = re.sub(r'<box size="([^"]+)"/>', rf'<mesh filename="{PKG}/box.stl" scale="\1"/>', rest)
    rest = re.sub(
        r'<sphere radius="([^"]+)"/>',
        lambda m: f'<mesh filename="{PKG}/sphere.stl" scale="{m[1]} {m[1]} {m[1]}"/>',
        rest,
    )
    rest = re.sub(
        r'<collision>(<origin[^>]*/>)<geometry><cylinder radius="([^"]+)" length="([^"]+)"/>',
        lambda m: (
            f'<collision>{m[1]}<geometry><mesh filename="../meshes/cylinder.obj" '
            f'scale="{m[2]} {m[2]} {m[3]}"/>'
        ),
        rest,
    )
    urdf = pkg / "urdf" / "meshy.urdf"
    urdf.write_text(f"{base}</link>{rest}".replace('name="twoarm"', 'name="meshy"'))
    return urdf


def meshy_config(urdf: Path, mesh_mode: str = "hull", **kw: object) -> RobotConfig:
    """twoarm's config (arms, table, box) on the mesh URDF."""
    cfg = user_config()
    cfg.name, cfg.urdf = "meshy", str(urdf)
    cfg.collision.mesh_mode = mesh_mode
    for k, v in kw.items():
        setattr(cfg, k, v)
    return cfg
