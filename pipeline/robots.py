"""Load a robot from its config (the I/O side of ``pipeline/robot``).

``load_robot(cfg.robot, cfg.gripper)`` reads the URDF and the disabled-pairs file, checks the
configuration (one clear line per problem: RobotModelError / ConfigError), mounts the gripper on
both arms and returns a :class:`pipeline.robot.robot.Robot`. Built robots are cached per process,
keyed on the config values and the URDF file's path, size and modification time; never pickle one.

``python -m pipeline stage=robot_setup robot=<name>`` writes the robot's collision filter
(:mod:`pipeline.tools.robot_setup`); ``python -m pipeline.robots <name> ...`` does the same.
"""

from __future__ import annotations

import argparse
import json
import logging
from dataclasses import asdict
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from pipeline.config import GripperConfig, RobotConfig
from pipeline.errors import ConfigError, RobotModelError
from pipeline.robot.collision import TableSpec
from pipeline.robot.gripper import Gripper, flange_T_tcp
from pipeline.robot.meshes import resolve, search_dirs
from pipeline.robot.model import ArmSpec, build_robot_model, collision_geometry, parse_urdf
from pipeline.robot.pairs import parse_pairs
from pipeline.robot.robot import Box3, Robot

log = logging.getLogger(__name__)


def load_robot(cfg: RobotConfig, gripper: GripperConfig | None, n_threads: int = 1) -> Robot:
    """The robot of a config with ``gripper`` (the composed ``cfg.gripper``) on both arms.

    Cached per process. ``n_threads``: threads per collision batch call.
    """
    if gripper is None:
        raise ConfigError(
            f"robot '{cfg.name}' names no gripper: add `defaults: [{{override "
            f"/gripper@_global_.gripper: <name>}}]` to its config, or give gripper=<name>"
        )
    path = description_path(asdict(cfg), cfg.urdf)
    stat = path.stat() if path.is_file() else None
    key = json.dumps(
        {
            "robot": asdict(cfg),
            "gripper": asdict(gripper),
            "urdf": [str(path.resolve()), stat.st_size, stat.st_mtime_ns] if stat else str(path),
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
    path, xml = read_urdf(robot)
    arms = robot["arms"]
    if set(arms) != {"right", "left"}:
        raise ConfigError(
            f"robot '{name}': arms must be 'right' and 'left', got: {', '.join(arms) or 'none'}"
        )
    mounted = {}
    specs = []
    g = Gripper.from_config(GripperConfig(**gripper))
    for arm_name, arm in arms.items():
        mounted[arm_name] = g
        specs.append(
            ArmSpec(
                name=arm_name,
                joints=tuple(arm["joints"]),
                flange=arm["flange"],
                home=tuple(float(v) for v in arm["home"]),
                flange_T_tcp=flange_T_tcp(g),
            )
        )
    dirs = search_dirs(robot.get("package_dirs") or [])
    model = build_robot_model(
        name,
        xml,
        specs,
        {k: float(v) for k, v in robot["locked"].items()},
        where=str(path),
        urdf_dir=path.parent,
        package_dirs=dirs,
        mesh_mode=(robot.get("collision") or {}).get("mesh_mode", "hull"),
    )
    if robot.get("disabled_pairs"):
        model.disabled = _read_pairs(description_path(robot, robot["disabled_pairs"]), model, xml)
    table = _table(name, robot["table"])
    box = _box(name, robot["handover_box"])
    out = Robot(model, mounted, table, box, n_threads=n_threads)
    out.urdf_path = str(path)  # the independent validator parses the same file itself
    out.package_dirs = (*dirs, path.parent, path.parent.parent)
    hits = out.scene.table_body_overlap()
    if hits:
        raise ConfigError(
            f"robot '{name}': the table (top z {table.height_m} m, centre "
            f"{list(table.center_xy_m)}, size {list(table.size_xy_m)}) intersects the robot body "
            f"({', '.join(hits)})"
        )
    return out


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


def read_urdf(robot: dict) -> tuple[Path, str]:
    """The URDF path and text of a robot config (as a dict); RobotModelError if unreadable.

    ``urdf`` may be a ``package://`` path (robot.package_dirs, installed description packages).
    """
    path = description_path(robot, robot["urdf"])
    if not path.is_file():
        raise RobotModelError(f"{path}: URDF file not found (robot '{robot['name']}')")
    try:
        return path, path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotModelError(f"{path}: cannot read the URDF ({exc})") from None


def full_geometry(robot: dict) -> tuple[pin.Model, pin.GeometryModel, str, Path]:
    """The full (unreduced) model of a robot config's URDF, its collision geometry in the
    config's mesh mode, the URDF text and path."""
    path, xml = read_urdf(robot)
    model, root = parse_urdf(xml, str(path))
    dirs = search_dirs(robot.get("package_dirs") or [])
    mode = (robot.get("collision") or {}).get("mesh_mode", "hull")
    geom = collision_geometry(model, xml, root, str(path), path.parent, dirs, mode)
    return model, geom, xml, path


def _read_pairs(path: Path, model, xml: str) -> set[frozenset[str]]:
    if not path.is_file():
        raise RobotModelError(f"{path}: disabled-pairs file not found")
    import xml.etree.ElementTree as ET

    links = {link.get("name", "") for link in ET.fromstring(xml).findall("link")}
    links |= {f"{a}_gripper" for a in model.arms}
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


def main(argv: list[str] | None = None) -> None:
    """``python -m pipeline.robots <name> ...``: ``stage=robot_setup`` for each robot."""
    import subprocess
    import sys

    parser = argparse.ArgumentParser(description="write disabled_pairs.txt of robots")
    parser.add_argument("robots", nargs="+", help="robot names of conf/robot/")
    parser.add_argument("--samples", type=int, default=None, help="random configurations")
    args = parser.parse_args(argv)
    for name in args.robots:
        cmd = [sys.executable, "-m", "pipeline", "stage=robot_setup", f"robot={name}"]
        if args.samples:
            cmd.append(f"stage.n_samples={args.samples}")
        code = subprocess.call(cmd)
        if code:
            raise SystemExit(code)


if __name__ == "__main__":
    main()
