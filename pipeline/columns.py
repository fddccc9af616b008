"""Arrays to declared tables and back, shared by stages and tools (no file I/O here)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import polars as pl

from pipeline import schemas
from pipeline.vocab import ARM_NAMES

if TYPE_CHECKING:  # not imported at run time: the feasibility stages need none of regrasp/
    from pipeline.regrasp.steps import Step


def q_series(name: str, q: np.ndarray, ok: np.ndarray) -> pl.Series:
    """A ``List(Float64)`` column of joint configurations, null where ``ok`` is false.

    q: (n, dof) float64 rad; ok: (n,) bool. Built without a Python loop over rows.
    """
    if len(q) == 0:
        return pl.Series(name, [], dtype=pl.List(pl.Float64))
    flat = pl.Series(name, np.ascontiguousarray(q, dtype=np.float64)).cast(pl.List(pl.Float64))
    mask = pl.Series("ok", np.asarray(ok, dtype=bool))
    return pl.select(pl.when(mask).then(flat).otherwise(None).alias(name)).to_series()


def q_matrix(series: pl.Series) -> np.ndarray:
    """A ``List(Float64)`` column without nulls as an (n, dof) float64 array (no row loop)."""
    if series.len() == 0:
        return np.zeros((0, 0))
    flat = series.explode().to_numpy().astype(np.float64)
    return flat.reshape(series.len(), -1)


def steps_frame(steps: tuple[Step, ...] | list[Step], world_T_obj: np.ndarray) -> pl.DataFrame:
    """The ``plan`` table of a plan's steps; world_T_obj (k, 4, 4) the object pose at each."""
    cols = schemas.PLAN.columns
    names = np.array(ARM_NAMES)

    def ids(values: list[int]) -> pl.Series:
        return pl.Series(values, dtype=pl.Int32)

    return pl.DataFrame(
        {
            "step": ids(list(range(len(steps)))),
            "kind": [s.kind for s in steps],
            "arm": [str(names[s.arm]) for s in steps],
            "grasp_id": ids([s.grasp_id for s in steps]),
            "at": [s.at for s in steps],
            "pose_id": ids([s.pose_id for s in steps]),
            "handover_id": ids([s.handover_id for s in steps]),
            "next_arm": pl.Series(
                [str(names[s.next_arm]) if s.next_arm >= 0 else None for s in steps],
                dtype=pl.String,
            ),
            "next_grasp_id": ids([s.next_grasp_id for s in steps]),
            "world_T_obj": pl.Series(
                np.asarray(world_T_obj).reshape(-1, 4, 4), dtype=cols["world_T_obj"]
            ),
        },
        schema=cols,
    )
