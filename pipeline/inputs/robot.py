"""The robot with its gripper and the object registered, and the feasibility parameters."""

from __future__ import annotations

import numpy as np
from joblib import cpu_count

from pipeline.config import ComputeConfig, Config, GripperConfig, RobotConfig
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
