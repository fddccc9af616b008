"""``robot_setup`` tool: write a robot's collision filter (``disabled_pairs.txt``).

``python -m pipeline stage=robot_setup robot=<name> [stage.n_samples=20000]`` disables the link
pairs that are adjacent, always or never in collision over random configurations, and those of
the robot's SRDF (``robot.srdf``) -- :mod:`pipeline.robot.pairs` -- and writes them to the
config's ``robot.disabled_pairs`` (default ``data/raw/robots/<name>/disabled_pairs.txt``; add
that path to the robot's config). Then the robot is loaded with the new filter: its home
configuration (grippers open, with the table) must be collision-free, else one line names the
colliding links (exit 2).
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict
from pathlib import Path

import pinocchio as pin

from pipeline import io
from pipeline.config import CONF_DIR, Config, GripperConfig
from pipeline.errors import ConfigError
from pipeline.inputs.robot import (
    build_from_config,
    full_geometry,
    load_robot,
    own_hands,
    same_gripper,
    srdf_sources,
)
from pipeline.robot.collision_scene import mounted_gripper_link
from pipeline.robot.pairs import collision_filter, srdf_pairs

log = logging.getLogger(__name__)
FILE = "disabled_pairs.txt"


def run(cfg: Config) -> None:
    assert cfg.robot is not None
    robot = asdict(cfg.robot)
    params = cfg.stage
    t0 = time.perf_counter()
    model, geom, xml, urdf = full_geometry(robot)
    links = {f.name for f in model.frames}
    body_links = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    for arm in robot["arms"]:  # one warning where the description has the planner's name
        mounted_gripper_link(arm, body_links)
    srdf = []
    for path, prefix in srdf_sources(robot):  # robot.srdf, and each cell part's
        srdf += srdf_pairs(Path(path).read_text(), links, path, prefix)
    filt = collision_filter(
        model, geom, xml, srdf, int(params["n_samples"]), float(params["always_fraction"]), cfg.seed
    )
    out = Path(robot["disabled_pairs"] or Path("data/raw/robots", cfg.robot.name, FILE))
    out.parent.mkdir(parents=True, exist_ok=True)
    with io.atomic_path(out) as tmp:
        Path(tmp).write_text(filt.text(float(params["always_fraction"])))
    log.info(
        "robot_setup %s: %d link pairs sampled over %d configurations in %.1f s; disabled: "
        "%d adjacent, %d srdf, %d always, %d never; wrote %s",
        cfg.robot.name,
        filt.n_checked,
        filt.n_samples,
        time.perf_counter() - t0,
        len(filt.adjacent),
        len(filt.srdf),
        len(filt.always),
        len(filt.never),
        out,
    )
    if not robot["disabled_pairs"]:
        log.warning("robot_setup %s: set `disabled_pairs: %s` in its config", cfg.robot.name, out)
    robot["disabled_pairs"] = str(out)
    gripper = _write_hand(cfg, robot)
    if gripper is not None:
        hits = build_from_config(robot, gripper).colliding_links()
        _home_clear(cfg.robot.name, hits, out)
        return
    if cfg.gripper is None:
        load_robot(cfg.robot, None)  # the one-line error naming the missing gripper
    _home_clear(
        cfg.robot.name, build_from_config(robot, asdict(cfg.gripper)).colliding_links(), out
    )


def _home_clear(name: str, hits: list[tuple[str, str, str]], out: Path) -> None:
    if hits:
        pairs = ", ".join(f"{a}–{b} ({s})" for s, a, b in hits[:5])
        raise ConfigError(
            f"robot '{name}': the home configuration collides at links {pairs} with the "
            f"filter just written to {out}; change arms.<arm>.home (or table / locked joints), or "
            "disable the pair in robot.srdf if the links touch by design"
        )


def _write_hand(cfg: Config, robot: dict) -> dict | None:
    """With ``arms.<arm>.hand``: write the robot's own hand as ``conf/gripper/<name>_hand.yaml``
    (:func:`pipeline.inputs.robot.own_hands`) and return it; None for a robot with mounted
    grippers."""
    hands = own_hands(robot, GripperConfig.clearance_m)
    if not hands:
        return None
    if len(hands) != len(robot["arms"]):
        raise ConfigError(
            f"robot '{robot['name']}': arms.<arm>.hand is given for {', '.join(hands)} only; "
            "the planner mounts one gripper on both arms: give both arms their hand"
        )
    (first, (fields_, *_)), *rest = hands.items()
    for arm, (other, *_) in rest:
        if not same_gripper(other, fields_):
            raise ConfigError(
                f"robot '{robot['name']}': the {first} and {arm} hands differ; the planner "
                "mounts one gripper on both arms"
            )
    path = CONF_DIR / "gripper" / f"{fields_['name']}.yaml"
    lines = [
        f"# {robot['name']}'s own hand as a box gripper, derived by stage=robot_setup from the "
        "finger joints' limits and geometry (pipeline/robot/hand.py); do not edit, rerun it",
        *(f"{k}: {_yaml(v)}" for k, v in fields_.items()),
    ]
    with io.atomic_path(path) as tmp:
        Path(tmp).write_text("\n".join(lines) + "\n")
    log.info(
        "robot_setup %s: wrote its own hand as gripper %s (%s)", robot["name"], path.stem, path
    )
    if cfg.gripper is None or cfg.gripper.name != fields_["name"]:
        log.warning(
            "robot_setup %s: select the hand in its config: defaults: [override "
            "/gripper@_global_.gripper: %s]",
            robot["name"],
            fields_["name"],
        )
    return fields_


def _yaml(v: object) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, list | tuple):
        return "[" + ", ".join(repr(float(x)) for x in v) + "]"
    return repr(float(v))  # type: ignore[arg-type]
