"""The validator's own URDF and SRDF parser: a URDF's kinematic tree and collision shapes.

This is not pinocchio's URDF loader: the URDF text is parsed here (``xml.etree``), its joints
come out in depth-first order from the root (:func:`parse_urdf`), their motions are evaluated
in numpy (:func:`axis_motion`), and every collision element becomes a coal shape made here:
box, cylinder (a ``capsule...``-named one is a capsule, as the project's URDFs mean), sphere,
mesh (its convex hull). :func:`maker_disabled` reads the link pairs the robot maker's SRDF
disables.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import coal
import numpy as np

from pipeline.motion.validator.shapes import convex_hull

URDF_DIR = Path("data/raw/robots")  # <name>/<name>.urdf when the Robot does not say


@dataclass(frozen=True)
class Joint:
    """A URDF joint: kind, parent and child links, placement in the parent link (metres),
    axis and mimic."""

    name: str
    kind: str  # revolute | continuous | prismatic | fixed (others: fixed)
    parent: str
    child: str
    parent_T_joint: np.ndarray  # (4, 4) metres
    axis: np.ndarray  # (3,) unit, in the joint frame
    mimic: tuple[str, float, float] | None  # (joint, multiplier, offset)


@dataclass(frozen=True)
class LinkShape:
    """A link's collision element as a coal shape, placed in the link frame (metres)."""

    link: str
    name: str
    geometry: coal.CollisionGeometry
    link_T_shape: np.ndarray  # (4, 4) metres


def _origin(el: ET.Element | None) -> np.ndarray:
    T = np.eye(4)
    if el is None:
        return T
    xyz = [float(v) for v in el.get("xyz", "0 0 0").split()]
    r, p, y = (float(v) for v in el.get("rpy", "0 0 0").split())
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    T[:3, :3] = [  # Rz(yaw) Ry(pitch) Rx(roll)
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    T[:3, 3] = xyz
    return T


def _mesh_path(filename: str, urdf_dir: Path, package_dirs: tuple[Path, ...]) -> Path:
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        for d in package_dirs:
            for cand in (d / rest, d / rest.split("/", 1)[-1]):
                if cand.is_file():
                    return cand
        raise FileNotFoundError(f"{filename}: not found under {[str(d) for d in package_dirs]}")
    path = Path(filename.removeprefix("file://"))
    return path if path.is_absolute() else urdf_dir / path


def _geometry(
    col: ET.Element, urdf_dir: Path, package_dirs: tuple[Path, ...]
) -> coal.CollisionGeometry:
    g = col.find("geometry")
    shape = g[0] if g is not None and len(g) else None
    if shape is None:
        raise ValueError("a <collision> without geometry")
    if shape.tag == "box":
        return coal.Box(*(float(v) for v in shape.get("size", "").split()))
    if shape.tag == "sphere":
        return coal.Sphere(float(shape.get("radius", "0")))
    if shape.tag == "cylinder":
        r, length = float(shape.get("radius", "0")), float(shape.get("length", "0"))
        if col.get("name", "").startswith("capsule"):
            return coal.Capsule(r, length)
        return coal.Cylinder(r, length)
    if shape.tag == "mesh":
        import trimesh

        path = _mesh_path(shape.get("filename", ""), urdf_dir, package_dirs)
        scale = np.array([float(v) for v in shape.get("scale", "1 1 1").split()])
        mesh: Any = trimesh.load(path, force="mesh")
        return convex_hull(np.asarray(mesh.vertices) * scale)
    raise ValueError(f"unsupported collision geometry <{shape.tag}>")


def parse_urdf(
    urdf_xml: str, urdf_dir: Path = Path("."), package_dirs: tuple[Path, ...] = ()
) -> tuple[str, list[Joint], list[LinkShape]]:
    """(root link, joints in depth-first order from the root, collision shapes) of a URDF."""
    root = ET.fromstring(urdf_xml)
    joints = {}
    for j in root.findall("joint"):
        ax = j.find("axis")
        axis = np.array(
            [float(v) for v in ("1 0 0" if ax is None else ax.get("xyz", "1 0 0")).split()]
        )
        m = j.find("mimic")
        mimic = None
        if m is not None:
            mimic = (
                m.get("joint", ""),
                float(m.get("multiplier", "1")),
                float(m.get("offset", "0")),
            )
        kind = j.get("type", "fixed")
        joints[j.find("child").get("link")] = Joint(  # type: ignore[union-attr]
            j.get("name", ""),
            kind if kind in ("revolute", "continuous", "prismatic") else "fixed",
            j.find("parent").get("link", ""),  # type: ignore[union-attr]
            j.find("child").get("link", ""),  # type: ignore[union-attr]
            _origin(j.find("origin")),
            axis / (np.linalg.norm(axis) or 1.0),  # a fixed joint may say axis 0 0 0
            mimic,
        )
    links = [link.get("name", "") for link in root.findall("link")]
    roots = [name for name in links if name not in joints]
    if len(roots) != 1:
        raise ValueError(f"a URDF needs one root link, got: {', '.join(roots)}")
    children: dict[str, list[Joint]] = {}
    for jt in joints.values():
        children.setdefault(jt.parent, []).append(jt)
    order, stack = [], [roots[0]]
    while stack:
        link = stack.pop()
        for jt in reversed(children.get(link, [])):
            order.append(jt)
            stack.append(jt.child)
    shapes = []
    for el in root.findall("link"):
        for k, col in enumerate(el.findall("collision")):
            name = f"{el.get('name')}/{col.get('name') or k}"
            shapes.append(
                LinkShape(
                    el.get("name", ""),
                    name,
                    _geometry(col, urdf_dir, package_dirs),
                    _origin(col.find("origin")),
                )
            )
    return roots[0], order, shapes


def axis_motion(kind: str, axis: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(n, 4, 4) joint motions for joint values v (n,) rad or metres."""
    n = len(v)
    M = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    if kind == "prismatic":
        M[:, :3, 3] = v[:, None] * axis
    elif kind in ("revolute", "continuous"):
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        s, c = np.sin(v)[:, None, None], np.cos(v)[:, None, None]
        M[:, :3, :3] = np.eye(3) + s * K + (1.0 - c) * (K @ K)
    return M


def maker_disabled(sources: tuple[tuple[str, str], ...]) -> set[frozenset[str]]:
    """Link pairs the robot maker's SRDFs disable (``<disable_collisions>``), parsed here;
    sources: (SRDF path, prefix of its links in the robot).

    The vendor's statement about its own links (computed on its real meshes), not the
    planner's sampled filter (``disabled_pairs.txt``), which is never read here."""
    out = set()
    for path, prefix in sources:
        root = ET.fromstring(Path(path).read_text())
        out |= {
            frozenset((prefix + e.get("link1", ""), prefix + e.get("link2", "")))
            for e in root.iter("disable_collisions")
            if e.get("link1") and e.get("link2")
        }
    return out


def default_urdf(name: str) -> Path:
    """The default URDF path of robot ``name``: ``data/raw/robots/<name>/<name>.urdf``."""
    return URDF_DIR / name / f"{name}.urdf"
