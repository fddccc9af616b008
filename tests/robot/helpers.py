"""Shared helpers of the robot tests: configs composed as the CLI does."""

from __future__ import annotations

from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from pipeline.config import CONF_DIR, GripperConfig, RobotConfig, register_configs
from pipeline.inputs.robot import load_robot
from pipeline.robot.robot import Robot

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ("nextage", "hrp2kai", "hrp5p")
USER_YAML = ROOT / "tests" / "data" / "robots" / "twoarm" / "twoarm.yaml"


def _compose(overrides: list[str]):
    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        return compose(config_name="config", overrides=overrides)


def robot_config(name: str) -> RobotConfig:
    out = OmegaConf.to_object(_compose([f"robot={name}"]).robot)
    assert isinstance(out, RobotConfig)
    return out


def gripper_config(name: str) -> GripperConfig:
    out = OmegaConf.to_object(_compose([f"gripper={name}"]).gripper)
    assert isinstance(out, GripperConfig)
    return out


def robot_gripper(name: str) -> GripperConfig:
    """The gripper a robot's config composes into ``cfg.gripper``."""
    out = OmegaConf.to_object(_compose([f"robot={name}"]).gripper)
    assert isinstance(out, GripperConfig)
    return out


def load(name: str, n_threads: int = 1) -> Robot:
    """A robot of conf/robot/ with its gripper, as the stages load it."""
    return load_robot(robot_config(name), robot_gripper(name), n_threads)


USER_GRIPPER = "robotiq85"  # what twoarm.yaml's defaults choose


def user_config() -> RobotConfig:
    """The user's two-arm robot of tests/data (its `defaults` list is Hydra's, not a field)."""
    raw = OmegaConf.load(USER_YAML)
    raw.pop("defaults")
    out = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(RobotConfig), raw))
    assert isinstance(out, RobotConfig)
    return out
