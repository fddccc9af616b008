"""The robot with its gripper and the object registered, and the feasibility parameters."""

from __future__ import annotations

import numpy as np

from pipeline.config import Config, GripperConfig, RobotConfig
from pipeline.feasibility.grips import KeyPoseParams
from pipeline.robot.ik import IKParams
from pipeline.robot.robot import Robot
from pipeline.robots import load_robot


def key_pose_params(cfg: Config) -> KeyPoseParams:
    """Key-pose offsets and the batch IK settings of the feasibility stages."""
    c = cfg.ikcd
    ik = IKParams(n_table_seeds=c.ik_table_seeds, iters_table=c.ik_table_iters)
    return KeyPoseParams(c.pregrasp_m, c.lift_m, c.ik_attempts, ik)


def robot_with_object(
    robot_cfg: RobotConfig,
    gripper_cfg: GripperConfig,
    obj: str,
    parts: list[tuple[np.ndarray, np.ndarray]],
) -> Robot:
    """The process's cached robot with the object registered for collision checks."""
    robot = load_robot(robot_cfg, gripper_cfg)
    robot.add_object(obj, parts)
    return robot
