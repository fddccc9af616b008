"""The robot description the planner uses: one URDF as published, edited only by the config.

Two edits, both on the URDF text (pure; no file access):

* :func:`compose` joins several URDFs into one **cell**: a root link ``cell`` (the world frame)
  and, for each part, a fixed joint ``<prefix>cell_mount`` from ``cell`` to the part's root link
  at the part's base pose. Every link, joint and material name of a part gets its ``prefix``
  (and so do the references to them: joint parent/child, mimic, transmission joints), so two
  copies of one robot can share a cell. Mesh file names must already be absolute
  (:func:`pipeline.robot.meshes.with_resolved_meshes`): the parts come from different folders.
* :func:`drop_collisions` removes the ``<collision>`` elements of links that match a pattern
  (``fnmatch``: ``gripper_left_*``), e.g. the robot's own hand when another gripper is mounted
  on its flange. The links stay in the kinematic tree; only their collision geometry goes, so the
  planner, the collision-filter tool and the independent validator all see the same robot.
"""

from __future__ import annotations

import fnmatch
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass

from pipeline.errors import ConfigError

ROOT = "cell"


@dataclass(frozen=True)
class CellPart:
    """One URDF of a cell: its text (mesh paths absolute), name prefix and base pose."""

    urdf_xml: str
    prefix: str
    xyz: tuple[float, float, float]  # metres, the part's root link in the cell frame
    rpy: tuple[float, float, float]  # rad, fixed x, y, z
    where: str  # names the part in messages (its path)


def _root_link(root: ET.Element, where: str) -> str:
    links = [link.get("name", "") for link in root.findall("link")]
    children = {c.get("link", "") for j in root.findall("joint") for c in j.findall("child")}
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        raise ConfigError(f"{where}: a cell part needs one root link, found {roots or 'none'}")
    return roots[0]


def _prefixed(root: ET.Element, prefix: str) -> None:
    """Prefix every link, joint and material name of a parsed URDF, and the references."""
    if not prefix:
        return
    for el in (*root.findall("link"), *root.findall("joint"), *root.iter("material")):
        if el.get("name") is not None:  # materials: the definitions and the references
            el.set("name", prefix + el.get("name", ""))
    for joint in root.findall("joint"):
        for tag in ("parent", "child"):
            for ref in joint.findall(tag):
                ref.set("link", prefix + ref.get("link", ""))
        for mimic in joint.findall("mimic"):
            mimic.set("joint", prefix + mimic.get("joint", ""))
    for tr in root.iter("transmission"):
        tr.set("name", prefix + tr.get("name", ""))
        for j in (*tr.findall("joint"), *tr.findall("actuator")):
            j.set("name", prefix + j.get("name", ""))
    for gz in root.findall("gazebo"):
        if gz.get("reference"):
            gz.set("reference", prefix + gz.get("reference", ""))


def compose(name: str, parts: Sequence[CellPart]) -> str:
    """One URDF text of robot ``name`` from the parts, rooted at link ``cell``.

    ConfigError when a part has no single root link or two parts share a link or joint name
    (the message says to give the parts prefixes).
    """
    if not parts:
        raise ConfigError(f"robot '{name}': robot.cell lists no parts")
    out = ET.Element("robot", {"name": name})
    ET.SubElement(out, "link", {"name": ROOT})
    seen: dict[str, str] = {ROOT: "the cell"}
    for k, part in enumerate(parts):
        try:
            root = ET.fromstring(part.urdf_xml)
        except ET.ParseError as exc:
            raise ConfigError(f"{part.where}: not valid XML ({exc})") from None
        base = _root_link(root, part.where)
        _prefixed(root, part.prefix)
        names = [el.get("name", "") for el in (*root.findall("link"), *root.findall("joint"))]
        mount = f"{part.prefix}cell_mount" if part.prefix else f"cell_mount_{k}"
        for n in (*names, mount):
            if n in seen:
                raise ConfigError(
                    f"robot '{name}': cell parts {seen[n]} and {part.where} both have a link or "
                    f"joint '{n}'; give the parts different robot.cell[].prefix values"
                )
            seen[n] = part.where
        joint = ET.SubElement(out, "joint", {"name": mount, "type": "fixed"})
        ET.SubElement(joint, "parent", {"link": ROOT})
        ET.SubElement(joint, "child", {"link": part.prefix + base})
        ET.SubElement(
            joint,
            "origin",
            {
                "xyz": " ".join(repr(float(v)) for v in part.xyz),
                "rpy": " ".join(repr(float(v)) for v in part.rpy),
            },
        )
        for el in root:
            if el.tag in ("link", "joint", "material", "transmission"):
                out.append(el)
    return ET.tostring(out, encoding="unicode")


def drop_collisions(urdf_xml: str, patterns: Sequence[str], where: str) -> tuple[str, list[str]]:
    """The URDF text without the ``<collision>`` elements of links matching ``patterns``, and
    the names of the links that lost geometry. ConfigError for a pattern that matches no link."""
    if not patterns:
        return urdf_xml, []
    root = ET.fromstring(urdf_xml)
    links = root.findall("link")
    names = [link.get("name", "") for link in links]
    for pat in patterns:
        if not fnmatch.filter(names, pat):
            close = [n for n in names if pat.strip("*").lower() in n.lower()][:6]
            raise ConfigError(
                f"{where}: robot.drop_links pattern '{pat}' matches no link"
                + (f" (similar: {', '.join(close)})" if close else "")
            )
    dropped = []
    for link, n in zip(links, names, strict=True):
        if any(fnmatch.fnmatchcase(n, pat) for pat in patterns):
            cols = link.findall("collision")
            for c in cols:
                link.remove(c)
            if cols:
                dropped.append(n)
    return ET.tostring(root, encoding="unicode"), dropped


def continuous_as_revolute(urdf_xml: str, limit_rad: float) -> tuple[str, list[str]]:
    """The URDF text with every ``continuous`` joint made ``revolute`` within
    [-``limit_rad``, ``limit_rad``], and the names of the joints changed. Why: the planner
    gives each arm joint one angle (IK, seeds, straight joint-space lines, the validator's
    FK), where pinocchio gives a continuous joint two coordinates (cos, sin). A joint keeps its
    ``effort`` and ``velocity`` limits; one with no ``<limit>`` gets 0 for both (URDF's "not
    given"). Paths between angles then never wrap through ±limit_rad: longer, never wrong."""
    root = ET.fromstring(urdf_xml)
    changed = []
    for joint in root.findall("joint"):
        if joint.get("type") != "continuous":
            continue
        joint.set("type", "revolute")
        limit = joint.find("limit")
        if limit is None:
            limit = ET.SubElement(joint, "limit", {"effort": "0", "velocity": "0"})
        limit.set("lower", repr(-float(limit_rad)))
        limit.set("upper", repr(float(limit_rad)))
        changed.append(joint.get("name", ""))
    if not changed:
        return urdf_xml, []
    return ET.tostring(root, encoding="unicode"), changed
