"""Table and hand-over pose discretisation, and the exact gripper-table clearance test."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.config import GripperConfig
from pipeline.geometry import poses as gp
from pipeline.robot.gripper import Gripper


def _gripper() -> Gripper:
    return Gripper.from_config(GripperConfig(name="g"))


def test_table_poses_count_yaw_and_height():
    table_T_obj = np.stack([np.eye(4), np.eye(4)])
    table_T_obj[:, 2, 3] = [0.01, 0.02]
    cells = gp.table_cells(np.array([0.4, 0.0]), np.array([0.6, 0.8]), (5, 6), margin_m=0.05)
    assert cells.shape == (5, 6, 2)
    assert np.all(np.abs(cells[..., 0] - 0.4) <= 0.25) and np.all(np.abs(cells[..., 1]) <= 0.35)
    tp = gp.table_poses(table_T_obj, 8, cells, height_m=0.7)
    assert len(tp.world_T_obj) == 2 * 8 * 30
    np.testing.assert_allclose(tp.world_T_obj[:, 2, 3], 0.7 + np.where(tp.placement_id, 0.02, 0.01))
    yaw = np.arctan2(tp.world_T_obj[:, 1, 0], tp.world_T_obj[:, 0, 0]) % (2 * np.pi)
    np.testing.assert_allclose(np.cos(yaw), np.cos(tp.yaw_idx * np.pi / 4), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(tp.world_T_obj[:, :3, :3]), 1.0)


def test_gripper_min_height_pointing_down():
    g = _gripper()
    table_T_tcp = np.eye(4)
    table_T_tcp[:3, :3] = np.diag([1.0, -1.0, -1.0])  # approach (z) points down
    table_T_tcp[2, 3] = 0.1
    low = gp.gripper_min_height(g, table_T_tcp[None], np.array([0.05]))
    assert low[0] == pytest.approx(0.1 - g.pad_length_m / 2)


def test_grasp_from_below_rejected():
    g = _gripper()
    up, down = np.eye(4), np.eye(4)
    down[:3, :3] = np.diag([1.0, -1.0, -1.0])
    up[2, 3] = down[2, 3] = 0.03  # grasp centre 3 cm above the table
    ok = gp.grasps_clear_table(
        g, np.eye(4)[None], np.stack([down, up]), np.array([0.04, 0.04]), min_clearance_m=0.002
    )
    assert ok.tolist() == [[True, False]]  # from above fine, from below the palm is in the table


def test_handover_orientations_and_positions():
    assert len(gp.icosphere_directions(1)) == 42
    rots = gp.handover_orientations(1, 8)
    assert rots.shape == (336, 3, 3)
    np.testing.assert_allclose(
        rots @ rots.transpose(0, 2, 1), np.broadcast_to(np.eye(3), rots.shape), atol=1e-12
    )
    assert len(np.unique(np.round(rots.reshape(336, 9), 9), axis=0)) == 336
    pos = gp.lattice_positions(np.array([0.3, -0.1, 0.2]), np.array([0.5, 0.1, 0.4]), (3, 3, 3))
    assert pos.shape == (27, 3) and np.allclose(pos.min(0), [0.3, -0.1, 0.2])
    com = np.array([0.01, 0.0, 0.02])
    hp = gp.handover_poses(pos, rots, com)
    world_com = (hp.world_T_obj[:, :3, :3] @ com) + hp.world_T_obj[:, :3, 3]
    np.testing.assert_allclose(world_com, pos[hp.position_id], atol=1e-12)
    single = gp.lattice_positions(np.zeros(3), np.ones(3), (1, 1, 1))
    np.testing.assert_allclose(single, [[0.5, 0.5, 0.5]])
