"""The trajectory the validator checks: a plan's waypoints, and its rows of ``trajectories``.

A :class:`Trajectory` is the waypoint table of one plan (``trajectories.parquet``, one row per
waypoint, in order). Between consecutive waypoints the robot moves on the straight joint-space
line, the jaws open or close linearly, and a held object follows its holding TCP.
:func:`trajectory_frame` and :func:`trajectory_from_frame` convert it to and from the table's
rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import polars as pl

NONE, BOTH = "none", "both"


@dataclass
class Trajectory:
    """Waypoints of a plan (n rows, in order).

    q: (n, nq) rad; jaw_m: (n, n_arms) metres and grasp: (n, n_arms) int (-1: not holding),
    columns in ``arm_names`` order; world_T_obj: (n, 4, 4) metres; step, segment, index: (n,)
    int; kind (segment kind), arm (moving arms: an arm name, 'both' or 'none'): (n,) str.
    """

    arm_names: tuple[str, ...]
    q: np.ndarray
    jaw_m: np.ndarray
    grasp: np.ndarray
    world_T_obj: np.ndarray
    step: np.ndarray
    segment: np.ndarray
    index: np.ndarray
    kind: np.ndarray
    arm: np.ndarray

    def __len__(self) -> int:
        return len(self.q)

    @property
    def attached(self) -> np.ndarray:
        """(n,) str: the holding arm, 'both' or 'none'."""
        held = self.grasp >= 0
        out = np.full(len(self), NONE, dtype=object)
        for i, a in enumerate(self.arm_names):
            out[held[:, i] & (held.sum(axis=1) == 1)] = a
        out[held.sum(axis=1) > 1] = BOTH
        return out.astype(str)

    def rows(self, sel: np.ndarray) -> Trajectory:
        """The rows ``sel`` (index array or bool mask)."""
        return Trajectory(
            self.arm_names,
            *(getattr(self, f)[sel] for f in _ROW_FIELDS),
        )

    @staticmethod
    def concat(parts: Sequence[Trajectory]) -> Trajectory:
        """The trajectories ``parts`` one after another (arm names of the first)."""
        return Trajectory(
            parts[0].arm_names,
            *(np.concatenate([getattr(p, f) for p in parts]) for f in _ROW_FIELDS),
        )


_ROW_FIELDS = ("q", "jaw_m", "grasp", "world_T_obj", "step", "segment", "index", "kind", "arm")


def trajectory_frame(traj: Trajectory, task_id: int, planner: str, condition: str) -> pl.DataFrame:
    """The rows of table ``trajectories`` for one plan."""
    n = len(traj)
    cols: dict[str, pl.Series] = {
        "task_id": pl.Series(np.full(n, task_id), dtype=pl.Int32),
        "planner": pl.Series([planner] * n, dtype=pl.String),
        "condition": pl.Series([condition] * n, dtype=pl.String),
        "segment": pl.Series(traj.segment, dtype=pl.Int32),
        "index": pl.Series(traj.index, dtype=pl.Int32),
        "step": pl.Series(traj.step, dtype=pl.Int32),
        "kind": pl.Series(traj.kind.astype(str), dtype=pl.String),
        "arm": pl.Series(traj.arm.astype(str), dtype=pl.String),
        "attached": pl.Series(traj.attached, dtype=pl.String),
        "q": pl.Series(np.ascontiguousarray(traj.q, dtype=np.float64)).cast(pl.List(pl.Float64)),
    }
    for i, a in enumerate(traj.arm_names):
        cols[f"jaw_{a}_m"] = pl.Series(traj.jaw_m[:, i], dtype=pl.Float64)
        cols[f"grasp_{a}"] = pl.Series(traj.grasp[:, i], dtype=pl.Int32)
    cols["world_T_obj"] = pl.Series(
        np.ascontiguousarray(traj.world_T_obj, dtype=np.float64), dtype=pl.Array(pl.Float64, (4, 4))
    )
    return pl.DataFrame(cols)


def trajectory_from_frame(df: pl.DataFrame, arm_names: Sequence[str]) -> Trajectory:
    """A Trajectory from rows of table ``trajectories`` (one plan, sorted by segment, index).

    Raises ValueError when the ``attached`` column disagrees with the grasp columns.
    """
    df = df.sort("segment", "index")
    n = len(df)
    traj = Trajectory(
        tuple(arm_names),
        q=np.asarray(df["q"].to_list(), dtype=np.float64).reshape(n, -1),
        jaw_m=np.stack([df[f"jaw_{a}_m"].to_numpy() for a in arm_names], axis=1),
        grasp=np.stack([df[f"grasp_{a}"].to_numpy() for a in arm_names], axis=1).astype(np.int64),
        world_T_obj=df["world_T_obj"].to_numpy().reshape(n, 4, 4).astype(np.float64),
        step=df["step"].to_numpy().astype(np.int64),
        segment=df["segment"].to_numpy().astype(np.int64),
        index=df["index"].to_numpy().astype(np.int64),
        kind=df["kind"].to_numpy().astype(str),
        arm=df["arm"].to_numpy().astype(str),
    )
    bad = np.flatnonzero(traj.attached != df["attached"].to_numpy().astype(str))
    if len(bad):
        raise ValueError(f"row {int(bad[0])}: 'attached' disagrees with the grasp columns")
    return traj


def row_label(traj: Trajectory, i: int) -> str:
    """How a reason names row i: its segment, kind and step."""
    return f"row {i} (segment {traj.segment[i]} {traj.kind[i]}, step {traj.step[i]})"
