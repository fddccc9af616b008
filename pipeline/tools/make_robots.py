"""``make_robots`` tool: author the project's robot descriptions (URDF) from the facts file.

``python -m pipeline stage=make_robots robot=<name>`` rewrites
``data/raw/robots/<name>/<name>.urdf`` (``robot.urdf``) for nextage, hrp2kai and hrp5p (these small
files are committed; a test keeps them equal to :func:`compute`). The numbers come from
``shared/facts/robots-and-objects.md``: Nextage §1.1 (joint table, exact) and §1.2 (link extents),
HRP-2Kai §2.1 and HRP-5P §2.2 (the authors' simplified kinematics). Body geometry of the HRP robots
is not published: their torso/legs/head boxes are our estimates. No third-party URDF or mesh is
used. Collision geometry is primitives only; a ``<collision>`` whose name starts with ``capsule`` is
a cylinder that the loader (``pipeline/robot/model.py``) turns into a capsule of the same radius and
segment length (URDF has no capsule element). Each arm ends in a ``*_flange`` link whose z axis
points out of the tool (the gripper's approach) and y is its closing axis. After editing, rewrite
the disabled pairs: ``python -m pipeline stage=robot_setup robot=<name>``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from pipeline import io
from pipeline.config import Config
from pipeline.errors import ConfigError
from pipeline.paths import project_path

log = logging.getLogger(__name__)
D = math.pi / 180.0


@dataclass
class Geom:
    kind: str  # box | cylinder | capsule | sphere
    dims: tuple[float, ...]  # box: sx sy sz; cylinder/capsule: r, segment length; sphere: r
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass
class Link:
    name: str
    geoms: list[Geom] = field(default_factory=list)
    mass: float = 0.1


@dataclass
class Joint:
    name: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] | None = None  # None: fixed
    lower: float = 0.0
    upper: float = 0.0
    effort: float = 100.0
    velocity: float = 1.0


def box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> Geom:
    """An axis-aligned box from its min and max corners (link frame, m)."""
    c = tuple(0.5 * (a + b) for a, b in zip(lo, hi, strict=True))
    s = tuple(b - a for a, b in zip(lo, hi, strict=True))
    return Geom("box", s, c)  # type: ignore[arg-type]


def segment(p0: tuple[float, ...], p1: tuple[float, ...], r: float, kind: str = "capsule") -> Geom:
    """A capsule (or cylinder) whose axis runs from p0 to p1 (cap centres for a capsule)."""
    a, b = np.asarray(p0, float), np.asarray(p1, float)
    d = b - a
    length = float(np.linalg.norm(d))
    z = d / length
    # rotation taking e_z to z: pitch about y then yaw about z (URDF rpy = (0, pitch, yaw))
    pitch = math.atan2(math.hypot(z[0], z[1]), z[2])
    yaw = math.atan2(z[1], z[0])
    c = 0.5 * (a + b)
    return Geom(kind, (r, length), tuple(c), (0.0, pitch, yaw))  # type: ignore[arg-type]


def mirror(g: Geom) -> Geom:
    """Mirror a primitive in y (left arm -> right arm)."""
    x, y, z = g.xyz
    if g.kind in ("capsule", "cylinder"):
        # mirror the axis direction: (dx, dy, dz) -> (dx, -dy, dz)
        r, p, yaw = g.rpy
        assert r == 0.0
        return Geom(g.kind, g.dims, (x, -y, z), (0.0, p, -yaw))
    assert g.rpy == (0.0, 0.0, 0.0)
    return Geom(g.kind, g.dims, (x, -y, z), g.rpy)


def f(v: float) -> str:
    s = f"{v:.9f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def v3(t: tuple[float, ...]) -> str:
    return " ".join(f(float(x)) for x in t)


def write_urdf(name: str, links: list[Link], joints: list[Joint], header: str) -> str:
    out = ['<?xml version="1.0"?>', f"<!-- {header} -->", f'<robot name="{name}">']
    for link in links:
        out.append(f'  <link name="{link.name}">')
        out.append(
            f'    <inertial><mass value="{f(link.mass)}"/><origin xyz="0 0 0"/>'
            '<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>'
        )
        for i, g in enumerate(link.geoms):
            cname = f"{'capsule' if g.kind == 'capsule' else g.kind}_{i}"
            out.append(f'    <collision name="{cname}">')
            out.append(f'      <origin xyz="{v3(g.xyz)}" rpy="{v3(g.rpy)}"/>')
            if g.kind == "box":
                shape = f'<box size="{v3(g.dims)}"/>'
            elif g.kind == "sphere":
                shape = f'<sphere radius="{f(g.dims[0])}"/>'
            else:
                shape = f'<cylinder radius="{f(g.dims[0])}" length="{f(g.dims[1])}"/>'
            out.append(f"      <geometry>{shape}</geometry>")
            out.append("    </collision>")
        out.append("  </link>")
    for j in joints:
        kind = "fixed" if j.axis is None else "revolute"
        out.append(f'  <joint name="{j.name}" type="{kind}">')
        out.append(f'    <parent link="{j.parent}"/><child link="{j.child}"/>')
        out.append(f'    <origin xyz="{v3(j.xyz)}" rpy="{v3(j.rpy)}"/>')
        if j.axis is not None:
            out.append(f'    <axis xyz="{v3(j.axis)}"/>')
            out.append(
                f'    <limit lower="{f(j.lower)}" upper="{f(j.upper)}" effort="{f(j.effort)}" '
                f'velocity="{f(j.velocity)}"/>'
            )
            out.append('    <dynamics damping="0.2"/>')
        out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """URDF rpy (R = Rz(y) Ry(p) Rx(r)) of a rotation matrix."""
    p = math.asin(-max(-1.0, min(1.0, R[2, 0])))
    r = math.atan2(R[2, 1], R[2, 2])
    y = math.atan2(R[1, 0], R[0, 0])
    return (r, p, y)


def rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


# The flange frame: z along the tool direction (-x of the last link), y kept: Ry(-90 deg).
FLANGE_RPY = (0.0, -math.pi / 2, 0.0)


# ---------------------------------------------------------------------------------- Nextage
def nextage() -> str:
    links = [
        # WAIST bbox -0.477..0.111, ±0.294, -0.970..0.230: the wide stand + PC box below, the
        # narrower waist under the chest above (the arms hang beside it at home)
        Link(
            "WAIST",
            [
                box((-0.477, -0.294, -0.970), (0.111, 0.294, -0.15)),
                box((-0.187, -0.09, -0.15), (0.06, 0.09, 0.230)),
            ],
            10.0,
        ),
        # torso core between the shoulder housings (bbox x -0.187..0.085, z 0.230..0.554)
        Link("CHEST_JOINT0_Link", [box((-0.187, -0.10, 0.230), (0.085, 0.10, 0.554))], 3.0),
        Link("HEAD_JOINT0_Link", [box((-0.054, -0.029, -0.028), (0.029, 0.043, 0.023))], 0.318),
        Link("HEAD_JOINT1_Link", [box((-0.155, -0.109, -0.020), (0.084, 0.109, 0.188))], 0.081),
    ]
    joints = [
        Joint(
            "CHEST_JOINT0",
            "WAIST",
            "CHEST_JOINT0_Link",
            (0, 0, 0),
            (0, 0, 0),
            (0, 0, 1),
            -2.84489,
            2.84489,
            100,
            0.5,
        ),
        Joint(
            "HEAD_JOINT0",
            "CHEST_JOINT0_Link",
            "HEAD_JOINT0_Link",
            (0, 0, 0.5695),
            (0, 0, 0),
            (0, 0, 1),
            -1.22173,
            1.22173,
            100,
            0.5,
        ),
        Joint(
            "HEAD_JOINT1",
            "HEAD_JOINT0_Link",
            "HEAD_JOINT1_Link",
            (0, 0, 0),
            (0, 0, 0),
            (0, 1, 0),
            -0.349066,
            1.22173,
            100,
            0.5,
        ),
    ]
    # left-arm primitives (link frames, m), from the §1.2 extents; right = mirror in y
    left_geoms = [
        [segment((-0.0015, 0.007, -0.014), (-0.0015, 0.007, 0.048), 0.047)],  # shoulder yaw
        [segment((0.006, 0.105, 0.006), (-0.041, 0.116, -0.25), 0.065)],  # upper arm
        [segment((-0.017, 0.02, -0.1), (-0.017, 0.02, -0.018), 0.052)],  # elbow / forearm
        [segment((0.0, 0.013, -0.218), (0.0, 0.013, -0.180), 0.04)],  # wrist yaw
        [segment((-0.004, 0.022, -0.08), (-0.004, 0.022, -0.014), 0.038)],  # wrist pitch
        # wrist disc (x 0..0.038) + Robotiq adapter to the flange at x = -0.053
        [segment((0.038, 0, 0), (-0.053, 0, 0), 0.04, "cylinder")],
    ]
    masses = [1.326, 1.149, 0.578, 0.457, 0.418, 1.052]
    table = {  # joint: (xyz, rpy, axis, lower, upper, effort) for LARM; RARM mirrors
        0: ((0, 0.145, 0.370296), (-0.261799, 0, 0), (0, 0, 1), -1.53589, 1.53589, 150),
        1: ((0, 0, 0), (0, 0, 0), (0, 1, 0), -2.44346, 1.0472, 200),
        2: ((0, 0.095, -0.25), (0, 0, 0), (0, 1, 0), -2.75762, 0, 100),
        3: ((-0.03, 0, 0), (0, 0, 0), (0, 0, 1), -1.8326, 2.87979, 100),
        4: ((0, 0, -0.235), (0, 0, 0), (0, 1, 0), -1.74533, 1.74533, 100),
        5: ((-0.047, 0, -0.09), (0, 0, 0), (1, 0, 0), -2.84489, 2.84489, 100),
    }
    for side, sgn in (("L", 1.0), ("R", -1.0)):
        prev = "CHEST_JOINT0_Link"
        for i in range(6):
            xyz, rpy, axis, lo, hi, eff = table[i]
            xyz = (xyz[0], sgn * xyz[1], xyz[2])
            rpy = (sgn * rpy[0], rpy[1], rpy[2])
            if side == "R" and i == 3:  # JOINT3 limits are mirrored L/R
                lo, hi = -2.87979, 1.8326
            geoms = left_geoms[i] if sgn > 0 else [mirror(g) for g in left_geoms[i]]
            child = f"{side}ARM_JOINT{i}_Link"
            links.append(Link(child, geoms, masses[i]))
            joints.append(
                Joint(f"{side}ARM_JOINT{i}", prev, child, xyz, rpy, axis, lo, hi, eff, 0.5)
            )
            prev = child
        links.append(Link(f"{side}ARM_flange", [], 0.01))
        joints.append(
            Joint(f"{side}ARM_flange_joint", prev, f"{side}ARM_flange", (-0.053, 0, 0), FLANGE_RPY)
        )
    return write_urdf(
        "nextage",
        links,
        joints,
        "Kawada NEXTAGE OPEN, authored from the joint table (facts §1.1) with "
        "primitive collision geometry (§1.2); flange 53 mm beyond JOINT5 (PH adapter)",
    )


# ---------------------------------------------------------------------------------- HRP-2Kai
def hrp2kai() -> str:
    links = [
        Link(
            "WAIST",
            [
                box((-0.11, -0.13, -0.16), (0.11, 0.13, 0.0)),  # pelvis
                box((-0.11, -0.13, -0.80), (0.11, 0.13, -0.16)),
            ],
            20.0,
        ),  # legs
        Link(
            "CHEST_JOINT0_Link",
            [
                box((-0.12, -0.15, 0.0), (0.11, 0.15, 0.30)),  # torso
                box((-0.24, -0.12, 0.05), (-0.12, 0.12, 0.29)),
            ],
            15.0,
        ),  # pack
        Link("HEAD_JOINT0_Link", [], 0.2),
        Link("HEAD_JOINT1_Link", [box((-0.10, -0.085, 0.0), (0.09, 0.085, 0.20))], 1.5),
    ]
    joints = [
        Joint(
            "CHEST_JOINT0",
            "WAIST",
            "CHEST_JOINT0_Link",
            (0, 0, 0),
            (0, 0, 0),
            (0, 0, 1),
            -45 * D,
            45 * D,
        ),
        Joint(
            "HEAD_JOINT0",
            "CHEST_JOINT0_Link",
            "HEAD_JOINT0_Link",
            (0, 0, 0.33),
            (0, 0, 0),
            (0, 0, 1),
            -45 * D,
            45 * D,
        ),
        Joint(
            "HEAD_JOINT1",
            "HEAD_JOINT0_Link",
            "HEAD_JOINT1_Link",
            (0, 0, 0),
            (0, 0, 0),
            (0, 1, 0),
            -30 * D,
            45 * D,
        ),
    ]
    # left arm, PH hrp2k.py (mm -> m); ranges: raw PH values, roll sign so that the init pose is
    # inside (abduction = +roll on the left arm)
    spec = [  # (xyz from parent joint, rpy, axis, lo, hi, geoms)
        (
            (0.008, 0.25, 0.181),
            (0, 0, 0),
            (0, 1, 0),
            -180 * D,
            60 * D,
            [segment((0, -0.03, 0), (0, 0.03, 0), 0.06, "cylinder")],
        ),  # shoulder pitch
        ((0, 0, 0), (0, 0, 0), (1, 0, 0), -10 * D, 90 * D, []),  # shoulder roll
        (
            (0, 0, 0),
            (0, 0, 0),
            (0, 0, 1),
            -92 * D,
            92 * D,
            [segment((0, 0, -0.07), (0, 0, -0.25), 0.055)],
        ),  # shoulder yaw, upper arm 300
        (
            (0, 0, -0.3),
            (0, 0, 0),
            (0, 1, 0),
            -137 * D,
            2 * D,
            [segment((0, 0, 0), (0, 0, -0.19), 0.05)],
        ),  # elbow, forearm 300 (ends 6 cm before the wrist)
        ((0, 0, -0.3), (0, 0, 0), (0, 0, 1), -106 * D, 106 * D, []),  # wrist yaw
        ((0, 0, 0), (0, 0, 0), (1, 0, 0), -112 * D, 112 * D, [Geom("sphere", (0.045,))]),  # wrist
        (
            (0, 0, 0),
            (0, -math.pi / 2, 0),
            (1, 0, 0),
            -152 * D,
            152 * D,
            [segment((0.0, 0, 0), (-0.0273, 0, 0), 0.04, "cylinder")],
        ),  # hand roll
    ]
    _arms(
        links,
        joints,
        spec,
        "CHEST_JOINT0_Link",
        0.0273,
        [f"ARM_JOINT{i}" for i in range(7)],
        "ARM_flange",
    )
    return write_urdf(
        "hrp2kai",
        links,
        joints,
        "HRP-2Kai upper body after the authors' simplified kinematics (facts §2.1); "
        "body boxes are estimates; flange 27.3 mm beyond the wrist centre",
    )


def _arms(
    links: list[Link],
    joints: list[Joint],
    spec: list,
    root: str,
    flange_x: float,
    names: list[str],
    flange: str,
) -> None:
    """Add a left arm from ``spec`` and its y-mirror as the right arm, with flange links.

    Mirroring in y keeps pitch (local y axis) angles and negates roll/yaw (local x/z axis)
    angles, so those joints get mirrored ranges; origin rpy (r, p, y) becomes (-r, p, -y).
    """
    for side, sgn in (("L", 1.0), ("R", -1.0)):
        prev = root
        for i, (xyz, rpy, axis, lo, hi, geoms) in enumerate(spec):
            xyz = (xyz[0], sgn * xyz[1], xyz[2])
            rpy_s = rpy if sgn > 0 else (-rpy[0], rpy[1], -rpy[2])
            if sgn < 0 and axis[1] == 0:
                lo, hi = -hi, -lo
            jname = f"{side}{names[i]}"
            child = f"{jname}_Link"
            gs = geoms if sgn > 0 else [mirror(g) for g in geoms]
            links.append(Link(child, gs, 1.0))
            joints.append(Joint(jname, prev, child, xyz, rpy_s, axis, lo, hi, 100, 2.0))
            prev = child
        fl = f"{side}{flange}"
        links.append(Link(fl, [], 0.01))
        joints.append(Joint(f"{fl}_joint", prev, fl, (-flange_x, 0, 0), FLANGE_RPY))


# ---------------------------------------------------------------------------------- HRP-5P
def hrp5p() -> str:
    links = [
        Link(
            "WAIST",
            [
                box((-0.13, -0.16, -0.20), (0.13, 0.16, 0.05)),  # pelvis
                box((-0.12, -0.17, -0.95), (0.12, 0.17, -0.20)),
            ],
            30.0,
        ),  # legs
        Link(
            "WY_Link",
            [
                box((-0.12, -0.14, 0.10), (0.16, 0.14, 0.50)),  # torso
                box((-0.10, -0.08, 0.50), (0.14, 0.08, 0.60)),  # upper chest
                box((-0.30, -0.14, 0.15), (-0.12, 0.14, 0.55)),
            ],
            30.0,
        ),  # backpack
        Link("HY_Link", [], 0.2),
        Link("HP_Link", [box((-0.10, -0.10, 0.0), (0.11, 0.10, 0.24))], 3.0),
    ]
    joints = [
        Joint("WY", "WAIST", "WY_Link", (0, 0, 0), (0, 0, 0), (0, 0, 1), -60 * D, 60 * D),
        Joint("HY", "WY_Link", "HY_Link", (0.03, 0, 0.63), (0, 0, 0), (0, 0, 1), -60 * D, 60 * D),
        Joint("HP", "HY_Link", "HP_Link", (0, 0, 0), (0, 0, 0), (0, 1, 0), -30 * D, 45 * D),
    ]
    # left arm, PH hrp5n.py (mm -> m); left ranges of §2.2
    hand = rx(-45 * D) @ ry(-90 * D)  # left: Rx(-45) Ry(-90); the mirror gives Rx(+45) Ry(-90)
    spec = [
        (
            (0.032, 0.08, 0.542),
            (0, 0, 0),
            (0, 0, 1),
            -60 * D,
            20 * D,
            [segment((0, 0.04, 0), (0, 0.10, 0), 0.06, "cylinder")],
        ),  # SC scapula
        ((0, 0.13, 0), (0, 0, 0), (0, 1, 0), -200 * D, 70 * D, []),  # SP
        (
            (0, 0, 0),
            (0, 0, 0),
            (1, 0, 0),
            -25 * D,
            95 * D,
            [segment((0, -0.01, 0), (0, 0.04, 0), 0.065, "cylinder")],
        ),  # SR
        (
            (0, 0.02, 0),
            (0, 0, 0),
            (0, 0, 1),
            -120 * D,
            92 * D,
            [segment((0.012, 0, -0.07), (0.043, 0, -0.25), 0.058)],
        ),  # SY, upper arm
        (
            (0.05, 0, -0.295804),
            (0, 0, 0),
            (0, 1, 0),
            -180 * D,
            -17.2 * D,
            [segment((-0.004, 0, -0.02), (-0.043, 0, -0.25), 0.052)],
        ),  # EP, forearm
        ((-0.05, 0, -0.295804), (0, 0, 0), (0, 0, 1), -182 * D, 122 * D, []),  # WRY
        ((0, 0, 0), (0, 0, 0), (1, 0, 0), -70 * D, 47 * D, []),  # WRR (wrist: forearm end + WRP)
        (
            (0, 0, 0),
            (0, 0, 0),
            (0, 1, 0),
            -42 * D,
            42 * D,
            [segment((0, 0, 0), (0, 0.007004, -0.067249), 0.04, "cylinder")],
        ),  # WRP
        ((0, 0.007004, -0.067249), rpy_of(hand), (1, 0, 0), -300 * D, 300 * D, []),  # HDY
    ]
    names = ["SC", "SP", "SR", "SY", "EP", "WRY", "WRR", "WRP", "HDY"]
    _arms(links, joints, spec, "WY_Link", 0.0, names, "_flange")
    return write_urdf(
        "hrp5p",
        links,
        joints,
        "HRP-5P upper body after the authors' simplified kinematics (facts §2.2); "
        "body boxes are estimates; flange = hand frame (TCP 172.7 mm beyond it)",
    )


AUTHORED = {"nextage": nextage, "hrp2kai": hrp2kai, "hrp5p": hrp5p}


def compute(name: str) -> str:
    """The URDF text of authored robot ``name``."""
    return AUTHORED[name]()


def run(cfg: Config) -> None:
    assert cfg.robot is not None
    name = cfg.robot.name
    if name not in AUTHORED:
        raise ConfigError(
            f"robot '{name}' is not authored here; authored robots are: {', '.join(AUTHORED)}"
        )
    path = project_path(cfg.robot.urdf)
    text = compute(name)
    if path.exists() and path.read_text() == text:
        log.info("make_robots %s: %s is up to date", name, path)
        return
    with io.atomic_path(path) as tmp:
        tmp.write_text(text)
    log.info("make_robots %s: wrote %s", name, path)
