"""The robot's kinematic model: a reduced pinocchio model with its arms, TCP frames and links.

Built from the URDF text (no file access here). Every joint that is not an arm joint is locked
(at its value in ``locked``, else 0 clipped into its limits) and folded into the fixed
placements with ``pinocchio.buildReducedModel``, so ``q`` holds exactly the arm joints, in the
model's (depth-first) order; each :class:`Arm` knows its indices ``q_idx`` into it.
Collision geometry from the URDF becomes a ``pinocchio.GeometryModel`` on the reduced model; a
``<collision name="capsule...">`` cylinder becomes a ``coal.Capsule`` (URDF has no capsule), and a
mesh becomes a convex hull, convex parts or a BVH (``mesh_mode``, :mod:`pipeline.robot.meshes`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from pipeline.errors import RobotModelError
from pipeline.robot.chain import SerialChain, extract_chain
from pipeline.robot.meshes import mesh_shapes, with_resolved_meshes

BODY = "body"


@dataclass(frozen=True)
class ArmSpec:
    """What a config says about one arm (pure data)."""

    name: str  # "right" / "left"
    joints: tuple[str, ...]  # base to flange
    flange: str  # a link (frame) of the URDF on the chain
    home: tuple[float, ...]  # rad, one per joint
    flange_T_tcp: np.ndarray  # (4, 4) float64, metres: the gripper's TCP in the flange frame


@dataclass
class Arm:
    """One arm of the reduced model: joints, frames, TCP, home posture and limits (rad), and
    its serial chain."""

    name: str
    joints: tuple[str, ...]
    joint_ids: np.ndarray  # (dof,) int, joint indices of the reduced model, base to flange
    q_idx: np.ndarray  # (dof,) int, indices into the robot's q
    flange_frame: int
    tcp_frame: int
    flange_T_tcp: np.ndarray  # (4, 4) metres: the TCP in the flange frame (mount included)
    home: np.ndarray  # (dof,) rad
    lower: np.ndarray  # (dof,) rad
    upper: np.ndarray  # (dof,) rad
    chain: SerialChain

    @property
    def dof(self) -> int:
        """Number of joints."""
        return len(self.joints)


@dataclass
class RobotModel:
    """Reduced kinematic model + link collision geometry (no grippers, table or objects)."""

    name: str
    model: pin.Model
    geom: pin.GeometryModel
    geom_link: list[str]  # link name of each geometry object
    geom_body: list[int]  # moving body (reduced joint id) of each geometry object
    arms: dict[str, Arm]
    q_home: np.ndarray  # (nq,) rad
    locked: dict[str, float]  # every locked joint and its value, rad
    disabled: set[frozenset[str]] = field(default_factory=set)  # link pairs never checked
    # arm -> gripper box (palm, finger_left, ...) -> robot links it is never checked against: a
    # robot's own hand, whose boxes stand for links the maker's SRDF exempts (inputs.robot)
    gripper_exempt: dict[str, dict[str, frozenset[str]]] = field(default_factory=dict)

    @property
    def nq(self) -> int:
        """Length of the robot's configuration q."""
        return int(self.model.nq)


def parse_urdf(urdf_xml: str, where: str) -> tuple[pin.Model, ET.Element]:
    """The full pinocchio model and the XML root of a URDF text; RobotModelError if unusable."""
    try:
        root = ET.fromstring(urdf_xml)
    except ET.ParseError as exc:
        raise RobotModelError(f"{where}: not valid XML ({exc})") from None
    if root.tag != "robot":
        raise RobotModelError(f"{where}: root element is <{root.tag}>, not <robot>")
    try:
        model = pin.buildModelFromXML(urdf_xml)
    except (RuntimeError, ValueError) as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotModelError(f"{where}: URDF does not parse ({msg})") from None
    return model, root


def _capsule_names(root: ET.Element) -> dict[str, list[str]]:
    """Per link, the names of its <collision> elements in order ('' when unnamed)."""
    return {
        link.get("name", ""): [c.get("name", "") for c in link.findall("collision")]
        for link in root.findall("link")
    }


def collision_geometry(
    model: pin.Model,
    urdf_xml: str,
    root: ET.Element,
    where: str,
    urdf_dir: Path = Path("."),
    package_dirs: tuple[Path, ...] = (),
    mesh_mode: str = "hull",
) -> pin.GeometryModel:
    """The URDF's collision geometry on ``model``: primitives as they are (capsule-named
    cylinders as capsules), meshes (found from ``urdf_dir`` and ``package_dirs``) per
    ``mesh_mode``. RobotModelError / ConfigError when something does not load."""
    xml = with_resolved_meshes(urdf_xml, root, urdf_dir, package_dirs, where)
    try:
        geom = pin.buildGeomFromUrdfString(model, xml, pin.COLLISION)
    except (RuntimeError, ValueError) as exc:
        msg = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
        raise RobotModelError(f"{where}: collision geometry does not load ({msg})") from None
    names = _capsule_names(root)
    counters: dict[str, int] = {}
    meshes = False
    for go in geom.geometryObjects:
        link = model.frames[go.parentFrame].name
        i = counters.get(link, 0)
        counters[link] = i + 1
        tag = names.get(link, [])
        if i < len(tag) and tag[i].startswith("capsule") and isinstance(go.geometry, coal.Cylinder):
            cyl = go.geometry
            go.geometry = coal.Capsule(cyl.radius, 2.0 * cyl.halfLength)
        meshes |= isinstance(go.geometry, coal.BVHModelBase)
    return _mesh_geometry(geom, mesh_mode) if meshes else geom


def _mesh_geometry(geom: pin.GeometryModel, mode: str) -> pin.GeometryModel:
    """A copy of ``geom`` with each mesh replaced by its shapes in ``mode`` (parts of one mesh
    keep its placement and are named ``<name>_<k>``)."""
    out = pin.GeometryModel()
    for go in geom.geometryObjects:
        if not isinstance(go.geometry, coal.BVHModelBase):
            out.addGeometryObject(go)
            continue
        shapes = mesh_shapes(go.geometry, go.meshPath, np.asarray(go.meshScale), mode)
        for k, shape in enumerate(shapes):
            name = go.name if len(shapes) == 1 else f"{go.name}_{k}"
            part = pin.GeometryObject(
                name, go.parentJoint, go.parentFrame, go.placement, shape, go.meshPath, go.meshScale
            )
            out.addGeometryObject(part)
    return out


def _arm_joint_ids(model: pin.Model, spec: ArmSpec, where: str) -> list[int]:
    names = list(model.names)[1:]
    ids = []
    for j in spec.joints:
        if not model.existJointName(j):
            raise RobotModelError(
                f"{where}: arm '{spec.name}' joint '{j}' not in the URDF; joints are: "
                + ", ".join(names)
            )
        ids.append(model.getJointId(j))
    if len(set(ids)) != len(ids):
        raise RobotModelError(f"{where}: arm '{spec.name}' lists a joint twice")
    if not model.existFrame(spec.flange):
        links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        raise RobotModelError(
            f"{where}: arm '{spec.name}' flange link '{spec.flange}' not in the URDF; links are: "
            + ", ".join(links)
        )
    fj = model.frames[model.getFrameId(spec.flange)].parentJoint
    support = [j for j in model.supports[fj] if j != 0]
    missing = [model.names[j] for j in ids if j not in support]
    if missing:
        raise RobotModelError(
            f"{where}: arm '{spec.name}' flange link '{spec.flange}' is not on the chain of joints "
            f"{', '.join(missing)}; its chain is: " + ", ".join(model.names[j] for j in support)
        )
    order = [j for j in support if j in ids]
    if order != ids:
        raise RobotModelError(
            f"{where}: arm '{spec.name}' joints must be listed from the base to the flange: "
            + ", ".join(model.names[j] for j in order)
        )
    if len(spec.home) != len(ids):
        raise RobotModelError(
            f"{where}: arm '{spec.name}' home has {len(spec.home)} values for {len(ids)} joints"
        )
    for j, v in zip(ids, spec.home, strict=True):
        iq = model.joints[j].idx_q
        lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
        if model.joints[j].nq != 1:
            raise RobotModelError(
                f"{where}: arm '{spec.name}' joint '{model.names[j]}' is "
                f"{model.joints[j].shortname()}; arms need 1-DoF revolute/prismatic joints"
            )
        if not lo - 1e-9 <= v <= hi + 1e-9:
            raise RobotModelError(
                f"{where}: arm '{spec.name}' home {v:.6g} of joint '{model.names[j]}' is outside "
                f"its limits [{lo:.6g}, {hi:.6g}]"
            )
    return ids


def _locked_values(
    model: pin.Model, arm_ids: set[int], locked: dict[str, float], where: str
) -> tuple[list[int], np.ndarray, dict[str, float]]:
    q_ref = pin.neutral(model)
    for name in locked:
        if not model.existJointName(name):
            raise RobotModelError(
                f"{where}: locked joint '{name}' not in the URDF; joints are: "
                + ", ".join(list(model.names)[1:])
            )
        if model.getJointId(name) in arm_ids:
            raise RobotModelError(f"{where}: joint '{name}' is both locked and an arm joint")
    lock_ids, values = [], {}
    for j in range(1, model.njoints):
        if j in arm_ids:
            continue
        jm = model.joints[j]
        lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
        name = model.names[j]
        if jm.nq == 1:
            v = float(locked.get(name, np.clip(0.0, lo, hi)))
            if not lo - 1e-9 <= v <= hi + 1e-9:
                raise RobotModelError(
                    f"{where}: locked value {v:.6g} of joint '{name}' is outside its limits "
                    f"[{lo:.6g}, {hi:.6g}]"
                )
            q_ref[jm.idx_q] = v
            values[name] = v
        lock_ids.append(j)
    return lock_ids, q_ref, values


def build_robot_model(
    name: str,
    urdf_xml: str,
    arms: list[ArmSpec],
    locked: dict[str, float] | None = None,
    disabled: set[frozenset[str]] | None = None,
    where: str | None = None,
    urdf_dir: Path = Path("."),
    package_dirs: tuple[Path, ...] = (),
    mesh_mode: str = "hull",
) -> RobotModel:
    """The reduced model of a robot from its URDF text and arm descriptions.

    ``where`` names the input in error messages (the URDF path); collision meshes are looked
    up from ``urdf_dir`` and ``package_dirs`` and built per ``mesh_mode``
    (:mod:`pipeline.robot.meshes`). Raises RobotModelError (ConfigError for a missing mesh).
    """
    where = where or name
    full, root = parse_urdf(urdf_xml, where)
    full_geom = collision_geometry(full, urdf_xml, root, where, urdf_dir, package_dirs, mesh_mode)
    if not arms:
        raise RobotModelError(f"{where}: no arms configured")
    arm_ids = {spec.name: _arm_joint_ids(full, spec, where) for spec in arms}
    flat = [j for ids in arm_ids.values() for j in ids]
    if len(set(flat)) != len(flat):
        raise RobotModelError(f"{where}: two arms share a joint")
    lock_ids, q_ref, values = _locked_values(full, set(flat), dict(locked or {}), where)
    if lock_ids:
        model, geom = pin.buildReducedModel(full, full_geom, lock_ids, q_ref)
    else:
        model, geom = full, full_geom
    geom_link = [model.frames[g.parentFrame].name for g in geom.geometryObjects]
    geom_body = [int(g.parentJoint) for g in geom.geometryObjects]
    out: dict[str, Arm] = {}
    q_home = pin.neutral(model)
    for spec in arms:
        ids = [model.getJointId(full.names[j]) for j in arm_ids[spec.name]]
        flange = model.getFrameId(spec.flange)
        fr = model.frames[flange]
        tcp_frame = model.addFrame(
            pin.Frame(
                f"{spec.name}_tcp",
                fr.parentJoint,
                flange,
                fr.placement * pin.SE3(np.asarray(spec.flange_T_tcp, dtype=np.float64)),
                pin.FrameType.OP_FRAME,
            )
        )
        chain = extract_chain(model, ids, tcp_frame, f"{where}: arm '{spec.name}'")
        q_idx = np.array([model.joints[j].idx_q for j in ids], dtype=np.int64)
        home = np.asarray(spec.home, dtype=np.float64)
        q_home[q_idx] = home
        out[spec.name] = Arm(
            name=spec.name,
            joints=tuple(spec.joints),
            joint_ids=np.asarray(ids, dtype=np.int64),
            q_idx=q_idx,
            flange_frame=flange,
            tcp_frame=tcp_frame,
            flange_T_tcp=np.array(spec.flange_T_tcp, dtype=np.float64),
            home=home,
            lower=chain.lower.copy(),
            upper=chain.upper.copy(),
            chain=chain,
        )
    return RobotModel(
        name=name,
        model=model,
        geom=geom,
        geom_link=geom_link,
        geom_body=geom_body,
        arms=out,
        q_home=q_home,
        locked=values,
        disabled=set(disabled or set()),
    )


def urdf_adjacent_links(urdf_xml: str) -> list[tuple[str, str]]:
    """Link pairs adjacent in the URDF tree, skipping links without collision geometry."""
    root = ET.fromstring(urdf_xml)
    has_geom = {
        link.get("name", ""): bool(link.findall("collision")) for link in root.findall("link")
    }
    parent = {
        j.find("child").get("link", ""): j.find("parent").get("link", "")  # type: ignore[union-attr]
        for j in root.findall("joint")
    }
    pairs = set()
    for link, ok in has_geom.items():
        if not ok:
            continue
        p = parent.get(link)
        while p is not None and not has_geom.get(p, False):
            p = parent.get(p)
        if p is not None:
            pairs.add(tuple(sorted((link, p))))
    return sorted(pairs)  # type: ignore[arg-type]
