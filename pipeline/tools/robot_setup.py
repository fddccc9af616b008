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

from pipeline import io
from pipeline.config import Config
from pipeline.errors import ConfigError, RobotModelError
from pipeline.robot.pairs import collision_filter, srdf_pairs
from pipeline.robots import build_from_config, description_path, full_geometry, load_robot

log = logging.getLogger(__name__)
FILE = "disabled_pairs.txt"


def run(cfg: Config) -> None:
    assert cfg.robot is not None
    robot = asdict(cfg.robot)
    params = cfg.stage
    t0 = time.perf_counter()
    model, geom, xml, urdf = full_geometry(robot)
    links = {f.name for f in model.frames}
    srdf = []
    if robot["srdf"]:
        path = description_path(robot, robot["srdf"])
        if not path.is_file():
            raise RobotModelError(f"{path}: SRDF not found (robot.srdf of '{cfg.robot.name}')")
        srdf = srdf_pairs(path.read_text(), links, str(path))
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
    if cfg.gripper is None:
        load_robot(cfg.robot, None)  # the one-line error naming the missing gripper
    hits = build_from_config(robot, asdict(cfg.gripper)).colliding_links()
    if hits:
        pairs = ", ".join(f"{a}–{b} ({s})" for s, a, b in hits[:5])
        raise ConfigError(
            f"robot '{cfg.robot.name}': the home configuration collides at links {pairs} with the "
            f"filter just written to {out}; change arms.<arm>.home (or table / locked joints), or "
            "disable the pair in robot.srdf if the links touch by design"
        )
