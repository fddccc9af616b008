"""Expand a composed config over the stage's axes and run the stage for each combination.

Each run logs one line when it starts and one when it ends, with its DVC-style name and, under
``dvc repro``, its place in the build: ``[23/66] ikcd@nextage-ttube: done in 1 min 23 s``. DVC
sets ``DVC_STAGE`` (the stage's name) and ``DVC_ROOT`` in a stage's environment, and runs the
stages of ``dvc.yaml`` in file order (its plan is a depth-first post-order of the stage graph,
and each stage is listed after the ones it depends on), so ``k`` is the stage's position in
:func:`build_stages`. A run by hand over several names counts those instead (``[2/5]``).
"""

from __future__ import annotations

import logging
import os
import time
from itertools import product
from pathlib import Path
from typing import Any

import yaml
from hydra import compose
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import MissingMandatoryValue

from pipeline.config import Config
from pipeline.errors import ConfigError
from pipeline.progress import duration
from pipeline.registry import COMMANDS

log = logging.getLogger(__name__)

_AXIS_DATASET = {"object": "objects", "robot": "robots", "gripper": "grippers"}


def to_config(cfg: DictConfig) -> Config:
    """A typed :class:`Config` from the composed DictConfig (resolves interpolations)."""
    try:
        obj = OmegaConf.to_object(cfg)
    except MissingMandatoryValue as exc:
        key = exc.full_key or "?"
        hint = (
            "give object.path=<mesh file>, or the object's recorded name "
            "(object=<name>: stage=mesh writes conf/object/<name>.yaml)"
            if key.startswith("object.")
            else "give it on the command line"
        )
        raise ConfigError(f"missing value for '{key}': {hint}") from None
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
    for i, combo in enumerate(combos):
        sub = cfg if all(cfg.get(a) is not None for a in combo) else _compose(overrides, combo)
        label, place = _label(name, combo), _place(i, len(combos))
        log.info("%s%s: start", place, label)
        t1 = time.perf_counter()
        module.run(to_config(sub))
        log.info("%s%s: done in %s", place, label, duration(time.perf_counter() - t1))
    if len(combos) > 1:
        log.info("stage %s: %d runs in %s", name, len(combos), duration(time.perf_counter() - t0))


def stage_name(stage: str, combo: dict[str, str]) -> str:
    """The DVC-style name of one run: ``ikcd@nextage-ttube``, ``report``."""
    return f"{stage}@{'-'.join(combo.values())}" if combo else stage


def _label(stage: str, combo: dict[str, str]) -> str:
    """The DVC stage's name (``ikcd@nextage-ttube``); a DVC stage that runs every name of the
    dataset in one process (``mesh``) names each run (``mesh@drill``)."""
    dvc = os.environ.get("DVC_STAGE")
    return dvc if dvc and dvc != stage else stage_name(stage, combo)


def _place(index: int, count: int) -> str:
    """``[k/N] `` of this run in the ``dvc repro`` build, else among the runs of this call."""
    if os.environ.get("DVC_STAGE"):
        try:
            names = build_stages(Path(os.environ.get("DVC_ROOT", ".")) / "dvc.yaml")
            return f"[{names.index(os.environ['DVC_STAGE']) + 1}/{len(names)}] "
        except (OSError, ValueError, KeyError, yaml.YAMLError):
            return ""  # a dvc.yaml this reader does not follow: the name alone
    return f"[{index + 1}/{count}] " if count > 1 else ""


def build_stages(dvc_yaml: Path) -> list[str]:
    """The stage names of ``dvc_yaml`` in file order, ``foreach``/``matrix`` rows expanded and
    named as DVC names them (a mapping's key; a matrix row's values joined by ``-``, a
    non-scalar value as ``<key><index>``); ``tests/test_dvc.py`` compares with
    ``dvc stage list``."""
    doc = yaml.safe_load(dvc_yaml.read_text())
    context: dict[str, Any] = {}
    for entry in doc.get("vars", []):
        if isinstance(entry, dict):
            context.update(entry)
            continue
        file, _, keys = str(entry).partition(":")
        values = yaml.safe_load((dvc_yaml.parent / file).read_text())
        context.update({k: values[k] for k in keys.split(",")} if keys else values)
    names = []
    for stage, body in doc["stages"].items():
        if "foreach" in body:
            items = _resolve(body["foreach"], context)
            keys = (
                items if isinstance(items, dict) else [_key(v, "", i) for i, v in enumerate(items)]
            )
            names += [f"{stage}@{k}" for k in keys]
        elif "matrix" in body:
            axes = {k: list(enumerate(_resolve(v, context))) for k, v in body["matrix"].items()}
            for row in product(*axes.values()):
                parts = [_key(v, k, i) for k, (i, v) in zip(axes, row, strict=True)]
                names.append(f"{stage}@{'-'.join(parts)}")
        else:
            names.append(stage)
    return names


def _resolve(value: Any, context: dict[str, Any]) -> Any:
    """A whole-value ``${a.b}`` reference looked up in ``context``; anything else as is."""
    if isinstance(value, str) and value.startswith("${") and value.endswith("}"):
        out: Any = context
        for part in value[2:-1].split("."):
            out = out[part]
        return out
    return value


def _key(value: Any, axis: str, index: int) -> str:
    if isinstance(value, (dict, list)):
        return f"{axis}{index}"
    return str(value).lower() if isinstance(value, bool) else str(value)


def _compose(overrides: list[str], combo: dict[str, Any]) -> DictConfig:
    keep = [o for o in overrides if o.split("=", 1)[0].lstrip("+~") not in combo]
    return compose(config_name="config", overrides=keep + [f"{k}={v}" for k, v in combo.items()])
