"""Load a robot from its config (the I/O side of ``pipeline/robot``).

``load_robot(cfg.robot, cfg.gripper)`` reads the URDF and the disabled-pairs file, checks the
configuration (one clear line per problem: RobotModelError / ConfigError), mounts the gripper on
both arms and returns a :class:`pipeline.robot.robot.Robot`. Built robots are cached per process,
keyed on the config values and the URDF file's path, size and modification time; never pickle one.

``python -m pipeline stage=robot_setup robot=<name>`` writes the robot's collision filter
(:mod:`pipeline.tools.robot_setup`). Also here: the robot with the object registered
(:func:`robot_with_object`) and the online processes' thread count.
"""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin
from joblib import cpu_count

from pipeline import io
from pipeline.config import ComputeConfig, GripperConfig, RobotConfig
from pipeline.errors import ConfigError, RobotModelError
from pipeline.robot.cell import CellPart, compose, continuous_as_revolute, drop_collisions
from pipeline.robot.collision_scene import TableSpec, mounted_gripper_link
from pipeline.robot.gripper import Gripper, flange_T_tcp, rpy_to_matrix
from pipeline.robot.hand import box_exemptions, hand_base_links, hand_gripper
from pipeline.robot.meshes import resolve, search_dirs, with_resolved_meshes
from pipeline.robot.model import ArmSpec, build_robot_model, collision_geometry, parse_urdf
from pipeline.robot.pairs import parse_pairs, srdf_pairs
from pipeline.robot.robot import Box3, Robot

log = logging.getLogger(__name__)
# edited descriptions (cells, drop_links) as files, named by robot and a hash of the text
DESCRIPTION_CACHE = Path.home() / ".cache" / "pipeline" / "descriptions"


def load_robot(cfg: RobotConfig, gripper: GripperConfig | None, n_threads: int = 1) -> Robot:
    """The robot of a config with ``gripper`` (the composed ``cfg.gripper``) on both arms.

    Cached per process. ``n_threads``: threads per collision batch call.
    """
    if gripper is None:
        raise ConfigError(
            f"robot '{cfg.name}' names no gripper: add `defaults: [{{override "
            f"/gripper@_global_.gripper: <name>}}]` to its config, or give gripper=<name>"
        )
    files = []
    for name in _urdf_names(asdict(cfg)):
        path = description_path(asdict(cfg), name)
        stat = path.stat() if path.is_file() else None
        files.append([str(path.resolve()), stat.st_size, stat.st_mtime_ns] if stat else str(path))
    key = json.dumps(
        {
            "robot": asdict(cfg),
            "gripper": asdict(gripper),
            "urdf": files,
            "n_threads": n_threads,
        },
        sort_keys=True,
        default=str,
    )
    return _load(key)


@lru_cache(maxsize=8)
def _load(key: str) -> Robot:
    d = json.loads(key)
    return build_from_config(d["robot"], d["gripper"], int(d["n_threads"]))


def build_from_config(robot: dict, gripper: dict, n_threads: int = 1) -> Robot:
    """Build (uncached) from plain dicts shaped like RobotConfig and GripperConfig."""
    name = robot["name"]
    arms = robot["arms"]
    if set(arms) != {"right", "left"}:
        raise ConfigError(
            f"robot '{name}': arms must be 'right' and 'left', got: {', '.join(arms) or 'none'}"
        )
    g = Gripper.from_config(GripperConfig(**gripper))
    hands = own_hands(robot, gripper.get("clearance_m", GripperConfig.clearance_m))
    for arm_name, (fields_, *_) in hands.items():
        if not same_gripper(fields_, gripper):
            raise ConfigError(
                f"robot '{name}': arms.{arm_name}.hand is the robot's own hand, but the gripper "
                f"'{gripper['name']}' is not that hand; run `python -m pipeline stage=robot_setup "
                f"robot={name}` (it writes conf/gripper/{name}_hand.yaml) and select it: "
                f"defaults: [override /gripper@_global_.gripper: {name}_hand]"
            )
    fingers = sorted({link for _, links, _ in hands.values() for link in links})
    desc = read_description(robot, extra_drops=fingers)
    mounted = {}
    specs = []
    for arm_name, arm in arms.items():
        if arm.get("hand") and arm.get("mount"):
            raise ConfigError(
                f"robot '{name}': arms.{arm_name} has both hand (the robot's own) and mount (a "
                "mounted gripper); give one"
            )
        mounted[arm_name] = g
        specs.append(
            ArmSpec(
                name=arm_name,
                joints=tuple(arm["joints"]),
                flange=arm["flange"],
                home=tuple(float(v) for v in arm["home"]),
                flange_T_tcp=_mount(name, arm_name, arm.get("mount")) @ flange_T_tcp(g),
            )
        )
    model = build_robot_model(
        name,
        desc.xml,
        specs,
        {k: float(v) for k, v in robot["locked"].items()},
        where=desc.where,
        urdf_dir=desc.urdf_dir,
        package_dirs=desc.dirs,
        mesh_mode=(robot.get("collision") or {}).get("mesh_mode", "hull"),
    )
    if robot.get("disabled_pairs"):
        model.disabled = _read_pairs(description_path(robot, robot["disabled_pairs"]), model, desc)
    if hands:
        maker = _maker_pairs(robot, desc)
        model.gripper_exempt = {
            a: box_exemptions(palm, links, maker) for a, (_, links, palm) in hands.items()
        }
    table = _table(name, robot["table"])
    box = _box(name, robot["handover_box"])
    out = Robot(model, mounted, table, box, n_threads=n_threads)
    out.urdf_path = str(desc.path)  # the independent validator parses the same file itself
    out.package_dirs = (*desc.dirs, desc.urdf_dir, desc.urdf_dir.parent)
    out.dropped_links = desc.dropped
    out.srdf_sources = srdf_sources(robot)  # the maker's collision statement, for the validator
    out.hand_fingers = {a: tuple(arms[a]["hand"]["finger_joints"]) for a in hands}
    hits = out.scene.table_body_overlap()
    if hits:
        raise ConfigError(
            f"robot '{name}': the table (top z {table.height_m} m, centre "
            f"{list(table.center_xy_m)}, size {list(table.size_xy_m)}) intersects the robot body "
            f"({', '.join(hits)})"
        )
    return out


def _mount(robot: str, arm: str, mount: dict | None) -> np.ndarray:
    """flange_T_mount (4, 4) of an arm's ``mount`` {xyz, rpy} (identity when none)."""
    T = np.eye(4)
    if not mount:
        return T
    xyz, rpy = mount.get("xyz") or [0.0] * 3, mount.get("rpy") or [0.0] * 3
    if len(xyz) != 3 or len(rpy) != 3:
        raise ConfigError(
            f"robot '{robot}': arms.{arm}.mount needs xyz [x, y, z] (m) and rpy [r, p, y] (rad); "
            f"got {list(xyz)}, {list(rpy)}"
        )
    T[:3, :3] = rpy_to_matrix(tuple(float(v) for v in rpy))  # type: ignore[arg-type]
    T[:3, 3] = [float(v) for v in xyz]
    return T


@dataclass(frozen=True)
class Description:
    """The URDF the planner uses: as published, or composed / edited by the config."""

    path: Path  # a file that holds ``xml`` (the URDF itself, or its cached edited copy)
    xml: str
    where: str  # names the input in messages
    urdf_dir: Path  # relative mesh paths are taken from here
    dirs: tuple[Path, ...]  # package folders
    dropped: tuple[str, ...] = ()  # links whose collision geometry robot.drop_links removed


def _urdf_names(robot: dict) -> list[str]:
    """The URDF file names of a config: its cell's parts, or its urdf; ConfigError if none."""
    cell = robot.get("cell") or []
    if cell and robot.get("urdf"):
        raise ConfigError(
            f"robot '{robot['name']}': give either urdf or cell (a list of URDFs), not both"
        )
    if cell:
        return [part["urdf"] for part in cell]
    if not robot.get("urdf"):
        raise ConfigError(
            f"robot '{robot['name']}': no urdf: set robot.urdf (a path or package:// path) or "
            "robot.cell (a list of {urdf, prefix, xyz, rpy})"
        )
    return [robot["urdf"]]


def own_hands(robot: dict, clearance_m: float) -> dict[str, tuple[dict, list[str], list[str]]]:
    """Per arm with ``arms.<arm>.hand``: the gripper fields of the robot's own hand
    (:func:`pipeline.robot.hand.hand_gripper`), the finger links (the finger joints'
    subtrees), whose collision geometry the gripper's boxes replace, and the hand's base links
    with collision geometry (the flange and the links fixed to it), which its palm box models."""
    todo = {a: arm for a, arm in robot["arms"].items() if arm.get("hand")}
    if not todo:
        return {}
    desc = read_description(robot)
    model, root = parse_urdf(desc.xml, desc.where)
    geom = collision_geometry(model, desc.xml, root, desc.where, desc.urdf_dir, desc.dirs, "hull")
    shaped = {model.frames[g.parentFrame].name for g in geom.geometryObjects}
    out = {}
    for a, arm in todo.items():
        joints = list(arm["hand"].get("finger_joints") or [])
        fields_ = hand_gripper(
            model,
            geom,
            arm["flange"],
            joints,
            f"{robot['name']}_hand",
            f"robot '{robot['name']}' arms.{a}.hand",
            clearance_m,
        )
        links = set()
        for j in joints:
            sub = set(model.subtrees[model.getJointId(j)]) if model.existJointName(j) else set()
            links |= {f.name for f in model.frames if f.parentJoint in sub and f.type == pin.BODY}
        palm = set(hand_base_links(model, arm["flange"])) - links
        out[a] = (fields_, sorted(links), sorted(palm & shaped))
    return out


def same_gripper(fields_: dict, gripper: dict) -> bool:
    """Whether a composed gripper config is the derived hand (names aside, to 1e-6)."""
    for k, v in fields_.items():
        if k in ("name", "mass_kg"):
            continue
        if not np.allclose(np.asarray(gripper.get(k), dtype=float), np.asarray(v), atol=1e-6):
            return False
    return True


def read_description(robot: dict, extra_drops: list[str] | None = None) -> Description:
    """The URDF of a robot config (a dict shaped like RobotConfig), with its cell composed
    (:func:`pipeline.robot.cell.compose`) and ``drop_links`` applied. An edited description is
    written to :data:`DESCRIPTION_CACHE` (meshes as absolute paths) so that tools that read a
    file (the independent validator) read the same robot. RobotModelError / ConfigError."""
    name = robot["name"]
    dirs = search_dirs(robot.get("package_dirs") or [])
    names = _urdf_names(robot)
    if robot.get("cell"):
        parts = []
        for part, urdf in zip(robot["cell"], names, strict=True):
            path, xml = _read_file(robot, urdf)
            root = parse_urdf(xml, str(path))[1]
            xml = with_resolved_meshes(xml, root, path.parent, dirs, str(path))
            parts.append(
                CellPart(xml, part.get("prefix") or "", *_pose_values(name, part), str(path))
            )
        xml, where, urdf_dir = compose(name, parts), f"robot '{name}' (cell)", Path(".")
        src: Path | None = None
    else:
        src, xml = _read_file(robot, names[0])
        where, urdf_dir = str(src), src.parent
    drops = list(robot.get("drop_links") or []) + list(extra_drops or [])
    dropped: list[str] = []
    continuous = 'type="continuous"' in xml or "type='continuous'" in xml
    if drops or continuous:  # an edited description: its meshes' paths made absolute first
        root = parse_urdf(xml, where)[1]
        xml = with_resolved_meshes(xml, root, urdf_dir, dirs, where)
    if drops:
        xml, dropped = drop_collisions(xml, drops, where)
    if continuous:
        limit = float(robot.get("continuous_limit_rad") or np.pi)
        xml, turned = continuous_as_revolute(xml, limit)
        log.info("robot %s: continuous joints %s plan within ±%.3g rad", name, turned, limit)
    if src is not None and not drops and not continuous:
        return Description(src, xml, where, urdf_dir, dirs)
    digest = hashlib.sha1(xml.encode()).hexdigest()[:16]
    path = DESCRIPTION_CACHE / f"{name}-{digest}.urdf"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        with io.atomic_path(path) as tmp:
            Path(tmp).write_text(xml)
    return Description(path, xml, where, urdf_dir, dirs, tuple(dropped))


def srdf_sources(robot: dict) -> tuple[tuple[str, str], ...]:
    """(SRDF path, link-name prefix) of a config: ``robot.srdf``, and each cell part's."""
    out = []
    if robot.get("srdf"):
        out.append((str(description_path(robot, robot["srdf"])), ""))
    for part in robot.get("cell") or []:
        if part.get("srdf"):
            out.append((str(description_path(robot, part["srdf"])), part.get("prefix") or ""))
    for path, _ in out:
        if not Path(path).is_file():
            raise RobotModelError(f"{path}: SRDF not found (robot '{robot['name']}')")
    return tuple(out)


def _pose_values(robot: str, part: dict) -> tuple[tuple[float, ...], tuple[float, ...]]:
    xyz, rpy = part.get("xyz") or [0.0] * 3, part.get("rpy") or [0.0] * 3
    if len(xyz) != 3 or len(rpy) != 3:
        raise ConfigError(
            f"robot '{robot}': cell part {part['urdf']} needs xyz [x, y, z] (m) and rpy "
            f"[r, p, y] (rad); got {list(xyz)}, {list(rpy)}"
        )
    return tuple(float(v) for v in xyz), tuple(float(v) for v in rpy)


def description_path(robot: dict, name: str) -> Path:
    """A config's file path; ``package://...`` found like a mesh (:mod:`pipeline.robot.meshes`)."""
    if not name.startswith("package://"):
        return Path(name)
    found, tried = resolve(name, Path("."), search_dirs(robot.get("package_dirs") or []))
    if found is None:
        raise ConfigError(
            f"robot '{robot['name']}': '{name}' not found (tried: "
            f"{', '.join(str(t) for t in tried[:4])}); install the package that ships it "
            "(pip install example-robot-data) or add its folder to robot.package_dirs"
        )
    return found


def _read_file(robot: dict, name: str) -> tuple[Path, str]:
    """The path and text of one URDF file of a config; RobotModelError if unreadable."""
    path = description_path(robot, name)
    if not path.is_file():
        raise RobotModelError(f"{path}: URDF file not found (robot '{robot['name']}')")
    try:
        return path, path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotModelError(f"{path}: cannot read the URDF ({exc})") from None


def full_geometry(robot: dict) -> tuple[pin.Model, pin.GeometryModel, str, Path]:
    """The full (unreduced) model of a robot config's description, its collision geometry in
    the config's mesh mode, the URDF text and the file that holds it."""
    desc = read_description(robot)
    model, root = parse_urdf(desc.xml, desc.where)
    mode = (robot.get("collision") or {}).get("mesh_mode", "hull")
    geom = collision_geometry(model, desc.xml, root, desc.where, desc.urdf_dir, desc.dirs, mode)
    return model, geom, desc.xml, desc.path


def _maker_pairs(robot: dict, desc: Description) -> set[frozenset[str]]:
    """The link pairs the robot maker's SRDFs disable (robot.srdf, each cell part's)."""
    import xml.etree.ElementTree as ET

    links = {link.get("name", "") for link in ET.fromstring(desc.xml).findall("link")}
    out: set[frozenset[str]] = set()
    for path, prefix in srdf_sources(robot):
        out |= {frozenset(p[:2]) for p in srdf_pairs(Path(path).read_text(), links, path, prefix)}
    return out


def _read_pairs(path: Path, model, desc: Description) -> set[frozenset[str]]:
    if not path.is_file():
        raise RobotModelError(f"{path}: disabled-pairs file not found")
    import xml.etree.ElementTree as ET

    links = {link.get("name", "") for link in ET.fromstring(desc.xml).findall("link")}
    # the mounted grippers' names; where the description has a link of that name, a pair that
    # names it is that (geometry-less) link's, never the mounted gripper's
    links |= {mounted_gripper_link(a, links) for a in model.arms}
    return parse_pairs(path.read_text(), links, str(path))


def _table(robot: str, t: dict) -> TableSpec:
    size, centre = t["size_xy_m"], t["center_xy_m"]
    if len(size) != 2 or len(centre) != 2 or min(size) <= 0 or t["thickness_m"] <= 0:
        raise ConfigError(
            f"robot '{robot}': table needs center_xy_m [x, y], size_xy_m [sx, sy] > 0 and "
            f"thickness_m > 0; got {centre}, {size}, {t['thickness_m']}"
        )
    return TableSpec(float(t["height_m"]), tuple(centre), tuple(size), float(t["thickness_m"]))


def _box(robot: str, b: dict) -> Box3:
    lo, hi = np.asarray(b["min_m"], float), np.asarray(b["max_m"], float)
    if lo.shape != (3,) or hi.shape != (3,) or np.any(lo >= hi):
        raise ConfigError(
            f"robot '{robot}': handover_box needs min_m < max_m (3 values each); got "
            f"{b['min_m']} and {b['max_m']}"
        )
    return Box3(tuple(lo), tuple(hi))  # type: ignore[arg-type]


def robot_with_object(
    robot_cfg: RobotConfig,
    gripper_cfg: GripperConfig,
    obj: str,
    parts: list[tuple[np.ndarray, np.ndarray]],
    n_threads: int = 1,
) -> Robot:
    """The process's cached robot with the object registered for collision checks;
    ``n_threads`` threads per IK and collision batch call (see :func:`online_threads`)."""
    robot = load_robot(robot_cfg, gripper_cfg, n_threads)
    robot.add_object(obj, parts)
    return robot


def online_threads(compute: ComputeConfig) -> int:
    """Threads per batch call for a process that plans online (``queries``, ``plan``): its
    share of the cores, ``compute.n_jobs`` (-1: all) over the ``compute.query_jobs``
    processes; 1 with ``compute=sequential``. Batch stages run one thread per worker process.
    Rows are independent, so the results do not depend on it."""
    if compute.backend == "sequential":
        return 1
    cores = cpu_count() if compute.n_jobs < 1 else compute.n_jobs
    return max(1, cores // max(1, compute.query_jobs))
