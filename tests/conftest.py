"""Shared fixtures: a composed config pointing its outputs into a temporary folder."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from pipeline.config import CONF_DIR, Config, register_configs
from pipeline.runner import to_config

ROOT = Path(__file__).resolve().parent.parent
register_configs()


def make_config(tmp_path: Path, overrides: list[str] | None = None) -> Config:
    """A typed Config composed like the CLI does, with outputs under ``tmp_path``."""
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose(
            config_name="config",
            overrides=[
                f"paths.processed={tmp_path}/processed",
                f"paths.reports={tmp_path}/reports",
                "progress=false",
                *(overrides or []),
            ],
        )
    return to_config(cfg)


@pytest.fixture
def tmp_config(tmp_path: Path):
    return lambda overrides=None: make_config(tmp_path, overrides)


def run_cli(*args: str, tmp_path: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``python -m pipeline`` from the project root; outputs into ``tmp_path`` if given."""
    extra = []
    if tmp_path is not None:
        extra = [f"paths.processed={tmp_path}/processed", f"paths.reports={tmp_path}/reports"]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    return subprocess.run(
        [sys.executable, "-m", "pipeline", *args, *extra],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )


def run_stage(tmp_path: Path, stage: str, overrides: list[str]) -> Config:
    """Run one stage's ``run(cfg)`` in-process with outputs under ``tmp_path``."""
    from pipeline.stages import STAGES

    cfg = make_config(tmp_path, [f"stage={stage}", *overrides])
    STAGES[stage].load().run(cfg)
    return cfg


@pytest.fixture(scope="session")
def smoke_data(tmp_path_factory):
    """mesh -> grasps -> placements -> poses -> ikcd for nextage x ttube at scale=smoke."""
    tmp = tmp_path_factory.mktemp("smoke")
    common = ["object=ttube", "scale=smoke", "compute.n_jobs=1", "ikcd.grasps_per_chunk=4"]
    run_stage(tmp, "mesh", common)
    run_stage(tmp, "grasps", [*common, "gripper=robotiq85"])
    run_stage(tmp, "placements", common)
    run_stage(tmp, "poses", [*common, "robot=nextage"])
    cfg = run_stage(tmp, "ikcd", [*common, "robot=nextage"])
    return tmp, cfg
