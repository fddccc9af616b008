"""``show_robot`` stage: a PNG of a robot at its home configuration with its table.

``python -m pipeline stage=show_robot robot=nextage`` writes ``reports/figures/robot_<name>.png``
(two views), drawn from the collision model itself (links, grippers, table), so what is shown is
what the planner checks.
"""

from __future__ import annotations

import logging
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from pipeline import io  # noqa: E402
from pipeline.config import Config  # noqa: E402
from pipeline.robot.view import draw, robot_meshes  # noqa: E402
from pipeline.robots import load_robot  # noqa: E402

log = logging.getLogger(__name__)


def run(cfg: Config) -> None:
    assert cfg.robot is not None
    robot = load_robot(cfg.robot)
    meshes = robot_meshes(robot.scene, robot.q_home)
    fig = plt.figure(figsize=(10, 5))
    for i, (elev, azim) in enumerate(((20.0, 30.0), (5.0, 90.0))):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        draw(ax, meshes)
        ax.view_init(elev=elev, azim=azim)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
    fig.suptitle(f"{robot.name}: home configuration, {robot.nq} arm joints, table and grippers")
    path = Path(cfg.paths.reports, "figures", f"robot_{robot.name}.png")
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=cfg.show.dpi)
    plt.close(fig)
    log.info("show_robot: wrote %s", path)
