"""Where a stage's outputs and timings go: ``data/processed/<stage>/<key>/`` and
``reports/timings/<stage>/<key>.json``."""

from __future__ import annotations

from pathlib import Path

from pipeline.config import Config


def processed_dir(cfg: Config, stage: str, *key: str) -> Path:
    """``data/processed/<stage>/<key...>/``."""
    return Path(cfg.paths.processed, stage, *key)


def timing_path(cfg: Config, stage: str, *key: str) -> Path:
    """``reports/timings/<stage>/<key...>.json``: git-ignored, not a DVC output or dependency."""
    *head, last = key
    return Path(cfg.paths.reports, "timings", stage, *head, f"{last}.json")


def project_path(path: str) -> Path:
    """A config path: absolute, or relative to the working directory (the project root)."""
    return Path(path).expanduser()
