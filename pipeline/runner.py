"""Expand a composed config over the stage's axes and run the stage for each combination."""

from __future__ import annotations

import logging
import time
from typing import Any

from hydra import compose
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline.config import Config
from pipeline.errors import ConfigError
from pipeline.registry import COMMANDS

log = logging.getLogger(__name__)

_AXIS_DATASET = {"object": "objects", "robot": "robots", "gripper": "grippers"}


def to_config(cfg: DictConfig) -> Config:
    """A typed :class:`Config` from the composed DictConfig (resolves interpolations)."""
    obj = OmegaConf.to_object(cfg)
    assert isinstance(obj, Config)
    return obj


def combinations(cfg: DictConfig, axes: tuple[str, ...]) -> list[dict[str, str]]:
    """Every assignment of the stage's axes: the chosen name, or all names of the dataset."""
    combos: list[dict[str, str]] = [{}]
    for axis in axes:
        if cfg.get(axis) is not None:
            names = [str(cfg[axis].name)]
        else:
            names = [str(n) for n in cfg.dataset[_AXIS_DATASET[axis]]]
        combos = [{**c, axis: n} for c in combos for n in names]
    return combos


def run(cfg: DictConfig) -> None:
    name = str(cfg.stage.name)
    if name not in COMMANDS:
        raise ConfigError(f"unknown stage '{name}'; stages are: {', '.join(COMMANDS)}")
    spec = COMMANDS[name]
    module = spec.load()
    combos = combinations(cfg, spec.axes)
    overrides = list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else []
    t0 = time.perf_counter()
    for combo in combos:
        sub = cfg if all(cfg.get(a) is not None for a in combo) else _compose(overrides, combo)
        module.run(to_config(sub))
    if len(combos) > 1:
        log.info("stage %s: %d runs in %.1f s", name, len(combos), time.perf_counter() - t0)


def _compose(overrides: list[str], combo: dict[str, Any]) -> DictConfig:
    keep = [o for o in overrides if o.split("=", 1)[0].lstrip("+~") not in combo]
    return compose(config_name="config", overrides=keep + [f"{k}={v}" for k, v in combo.items()])
