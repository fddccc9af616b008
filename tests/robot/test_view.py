"""Meshes of the collision shapes for views."""

from __future__ import annotations

import numpy as np

from pipeline.robot.robot import Robot
from pipeline.robot.view import robot_meshes


def test_meshes_cover_every_shape_and_the_table(robots: dict[str, Robot]) -> None:
    robot = robots["nextage"]
    meshes = robot_meshes(robot.scene, robot.q_home)
    assert len(meshes) == len(robot.scene.info)
    table = next(m for name, _, m in meshes if name == "table")
    t = robot.table
    assert t is not None
    np.testing.assert_allclose(table.bounds[1, 2], t.height_m, atol=1e-9)
    np.testing.assert_allclose(table.bounds[:, 0], np.array(t.center_xy_m[0]) + [-0.2, 0.2])
    assert {owner for _, owner, _ in meshes} == {"body", "right", "left", "table"}
