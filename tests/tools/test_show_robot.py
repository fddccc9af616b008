"""The show_robot view writes a picture of the robot from its collision model; the scene model
it draws covers every collision shape, with the table where the config puts it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.inputs.robot import load_robot
from pipeline.report.geometry import COLOURS
from pipeline.report.scene import SceneModel, parts_limits
from tests.conftest import make_config, run_stage


def test_show_robot_writes_a_png(tmp_path):
    cfg = run_stage(tmp_path, "show_robot", ["robot=nextage"])
    png = Path(cfg.paths.reports, "figures", "robot_nextage.png")
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_parts_cover_every_shape_and_the_table(tmp_path):
    cfg = make_config(tmp_path, ["robot=nextage"])
    assert cfg.robot is not None
    robot = load_robot(cfg.robot, cfg.gripper)
    parts = SceneModel(robot).robot_parts(robot.q_home)
    assert len(parts) == len(robot.scene.info)
    table = parts_limits([p for p in parts if p.name == "table"])
    t = cfg.robot.table
    np.testing.assert_allclose(table[1, 2], t.height_m, atol=1e-9)
    np.testing.assert_allclose(table[:, 0], np.array(t.center_xy_m[0]) + [-0.2, 0.2])
    owners = {p.owner for p in parts}
    assert owners == {"body", "right", "left", "table"}
    assert owners <= set(COLOURS)  # every owner has its colour
