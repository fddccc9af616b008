"""``show_robot`` tool: a PNG of a robot at its home configuration with its table.

``python -m pipeline stage=show_robot robot=nextage`` writes ``reports/figures/robot_<name>.png``
(two oblique views with metre axes, a legend of the arms, body and table), drawn from the
collision model itself (links, grippers, table) with the meshes and colours of every other
figure (:mod:`pipeline.report.geometry`), so what is shown is what the planner checks.
"""

from __future__ import annotations

import logging
from pathlib import Path

from pipeline import io
from pipeline.config import Config
from pipeline.inputs.robot import load_robot
from pipeline.report.scene import SceneModel, robot_figure

log = logging.getLogger(__name__)


def run(cfg: Config) -> None:
    assert cfg.robot is not None
    robot = load_robot(cfg.robot, cfg.gripper)
    title = f"{robot.name}: home configuration, {robot.nq} arm joints, table and grippers"
    fig = robot_figure(SceneModel(robot), robot.q_home, title)
    path = Path(cfg.paths.reports, "figures", f"robot_{robot.name}.png")
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=cfg.show.dpi)
    log.info("show_robot: wrote %s", path)
