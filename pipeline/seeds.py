"""Seeded random streams: one generator per (seed, stage, keys...), the same in any process."""

from __future__ import annotations

import hashlib

import numpy as np

from pipeline.config import Config


def rng(cfg: Config, stage: str, *keys: object) -> np.random.Generator:
    """A generator derived from (seed, stage, keys...): same inputs, same draws, any process."""
    text = "/".join([str(cfg.seed), stage, *map(str, keys)])
    digest = hashlib.sha256(text.encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))
