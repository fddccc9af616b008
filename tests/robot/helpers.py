"""Shared helpers of the robot tests: configs composed as the CLI does."""

from __future__ import annotations

from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from pipeline.config import CONF_DIR, RobotConfig, register_configs

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ("nextage", "hrp2kai", "hrp5p")
USER_YAML = ROOT / "tests" / "data" / "robots" / "twoarm" / "twoarm.yaml"


def robot_config(name: str) -> RobotConfig:
    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose(config_name="config", overrides=[f"robot={name}"])
    out = OmegaConf.to_object(cfg.robot)
    assert isinstance(out, RobotConfig)
    return out


def user_config() -> RobotConfig:
    out = OmegaConf.to_object(
        OmegaConf.merge(OmegaConf.structured(RobotConfig), OmegaConf.load(USER_YAML))
    )
    assert isinstance(out, RobotConfig)
    return out
