"""The feasibility stages' parameters (``ikcd``): key-pose offsets and the batch IK settings."""

from __future__ import annotations

from pipeline.config import Config
from pipeline.feasibility.grips import KeyPoseParams
from pipeline.robot.ik import IKParams


def key_pose_params(cfg: Config) -> KeyPoseParams:
    """Key-pose offsets and the batch IK settings of the feasibility stages."""
    c = cfg.ikcd
    ik = IKParams(n_table_seeds=c.ik_table_seeds, iters_table=c.ik_table_iters)
    return KeyPoseParams(c.pregrasp_m, c.lift_m, c.ik_attempts, ik)
