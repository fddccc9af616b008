"""``execution`` stage: every validated trajectory of ``queries`` timed for a robot to execute.

Reads ``data/processed/queries/<robot>/<object>/trajectories.parquet`` (the waypoints of every
validated plan) and writes ``data/processed/execution/<robot>/<object>/``:

* ``execution.parquet`` (table ``execution``): per plan the time it takes to execute, moving
  and in gripper events, and the validator's verdict on the timed plan;
* ``timed.parquet`` (table ``timed_trajectories``): the timed samples (t, q, qd, qdd, jaws)
  every ``execution.table_dt_s`` and at every straight line's and event's end.

The time law is :func:`pipeline.motion.timing.time_samplings` (TOPP-RA on every straight line,
rest to rest, all moving joints on one law; grasps and releases at the gripper's speed), with
the URDF's joint velocity limits (``motion.velocity_rad_s`` where it has none) and
``motion.acceleration_rad_s2``. The validator (:mod:`pipeline.motion.validator.dynamics`)
checks every plan sampled every ``motion.timing_dt_s`` against the limits it reads from the URDF
text itself: positions, finite-difference velocities and accelerations, the samples on the
collision-checked path, joints still during gripper events. A plan it refuses keeps its row
with ``timing_ok`` false and the reason, and the stage warns; the report counts them.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import polars as pl

from pipeline import catalog, io
from pipeline.config import Config
from pipeline.errors import ConfigError
from pipeline.inputs.robot import load_robot
from pipeline.motion.timing import (
    EVENT_KINDS,
    Limits,
    TimedTrajectory,
    joint_names,
    robot_limits,
    time_samplings,
)
from pipeline.motion.validator.dynamics import check_timing, robot_urdf_limits
from pipeline.motion.validator.trajectory import Trajectory, trajectory_from_frame
from pipeline.parallel import map_chunks
from pipeline.progress import show_progress
from pipeline.schemas import get
from pipeline.timing import timed

log = logging.getLogger(__name__)
PLAN_KEY = ("task_id", "planner", "condition")
CHUNK = 8  # plans per parallel chunk


@dataclass(frozen=True)
class Checks:
    """What the validator checks a timed plan against: (lower, upper, velocity) per joint from
    the URDF text, the acceleration limit and the gripper's speed."""

    urdf: tuple[np.ndarray, np.ndarray, np.ndarray]
    acceleration_rad_s2: float
    gripper_speed_m_s: float


@dataclass
class Timed:
    """One plan timed: its key, the stored samples, its summary row."""

    key: tuple[int, str, str]
    table: TimedTrajectory
    row: dict[str, object]


def time_plan(
    key: tuple[int, str, str],
    traj: Trajectory,
    limits: Limits,
    checks: Checks,
    check_dt_s: float,
    table_dt_s: float,
) -> Timed:
    """One plan timed once, checked sampled every ``check_dt_s``, stored every ``table_dt_s``
    (a plan TOPP-RA finds no time law for: refused, with no samples)."""
    try:
        fine, coarse = time_samplings(traj, limits, (check_dt_s, table_dt_s))
    except ValueError as exc:
        return _untimed(key, traj, f"timing: {exc}")
    reasons = check_timing(
        fine.t,
        fine.q,
        fine.jaw_m,
        fine.segment,
        traj,
        checks.urdf,
        checks.acceleration_rad_s2,
        checks.gripper_speed_m_s,
    )
    event = np.isin(fine.kind, EVENT_KINDS)
    dt = np.diff(fine.t)
    event_s = float(dt[event[1:]].sum())  # a step belongs to the segment it ends in
    moving = ~np.isin(traj.kind, EVENT_KINDS)
    same = traj.segment[1:] == traj.segment[:-1]
    steps = np.abs(np.diff(traj.q, axis=0)).max(axis=1, initial=0.0) > 1e-12
    row = {
        "task_id": key[0],
        "planner": key[1],
        "condition": key[2],
        "duration_s": fine.duration_s,
        "move_s": fine.duration_s - event_s,
        "event_s": event_s,
        "n_segments": len(np.unique(traj.segment)),
        "n_lines": int((same & steps & moving[1:]).sum()),
        "timing_ok": not reasons,
        "reason": reasons[0] if reasons else "",
    }
    return Timed(key, coarse, row)


def _untimed(key: tuple[int, str, str], traj: Trajectory, reason: str) -> Timed:
    nq, n_arms = traj.q.shape[1], len(traj.arm_names)
    empty = TimedTrajectory(
        np.zeros(0),
        *(np.zeros((0, nq)) for _ in range(3)),
        np.zeros((0, n_arms)),
        np.zeros(0, dtype=np.int64),
        np.zeros(0, dtype=str),
    )
    row = {
        "task_id": key[0],
        "planner": key[1],
        "condition": key[2],
        "duration_s": float("nan"),
        "move_s": float("nan"),
        "event_s": float("nan"),
        "n_segments": len(np.unique(traj.segment)),
        "n_lines": 0,
        "timing_ok": False,
        "reason": reason,
    }
    return Timed(key, empty, row)


def _chunk(
    lo: int,
    hi: int,
    seed: int,
    plans: list[tuple[tuple[int, str, str], Trajectory]],
    limits: Limits,
    checks: Checks,
    check_dt_s: float,
    table_dt_s: float,
) -> list[Timed]:
    """Plans ``lo:hi`` timed (``seed`` unused: the stage draws nothing)."""
    return [time_plan(k, t, limits, checks, check_dt_s, table_dt_s) for k, t in plans[lo:hi]]


def compute(
    cfg: Config,
    trajectories: pl.DataFrame,
    arm_names: tuple[str, ...],
    limits: Limits,
    checks: Checks,
) -> tuple[pl.DataFrame, pl.DataFrame]:
    """Tables ``execution`` and ``timed_trajectories`` of the plans in ``trajectories``."""
    if cfg.execution.table_dt_s <= 0 or cfg.motion.timing_dt_s <= 0:
        raise ConfigError(
            f"execution.table_dt_s = {cfg.execution.table_dt_s} and motion.timing_dt_s = "
            f"{cfg.motion.timing_dt_s}: sample steps must be > 0 s"
        )
    groups = trajectories.sort(*PLAN_KEY).partition_by(PLAN_KEY, maintain_order=True)
    plans = [
        (
            (int(g["task_id"][0]), str(g["planner"][0]), str(g["condition"][0])),
            trajectory_from_frame(g, arm_names),
        )
        for g in groups
    ]
    done = map_chunks(
        _chunk,
        len(plans),
        compute=cfg.compute,
        seed=cfg.seed,
        args=(plans, limits, checks, cfg.motion.timing_dt_s, cfg.execution.table_dt_s),
        desc="execution",
        progress=show_progress(cfg),
        chunk_size=CHUNK,
    )
    timed_plans = [t for chunk in done for t in chunk]
    summary = pl.DataFrame(
        [t.row for t in timed_plans], schema=get("execution").columns, orient="row"
    )
    return summary, samples_frame(timed_plans, arm_names)


def samples_frame(plans: list[Timed], arm_names: tuple[str, ...]) -> pl.DataFrame:
    """The rows of table ``timed_trajectories`` of the timed plans."""
    cols = get("timed_trajectories").columns
    if not plans:
        return pl.DataFrame(schema=cols)
    frames = []
    for p in plans:
        s, n = p.table, len(p.table.t)
        data: dict[str, pl.Series] = {
            "task_id": pl.Series(np.full(n, p.key[0]), dtype=pl.Int32),
            "planner": pl.Series([p.key[1]] * n, dtype=pl.String),
            "condition": pl.Series([p.key[2]] * n, dtype=pl.String),
            "sample": pl.Series(np.arange(n), dtype=pl.Int32),
            "segment": pl.Series(s.segment, dtype=pl.Int32),
            "kind": pl.Series(s.kind.astype(str), dtype=pl.String),
            "t_s": pl.Series(s.t, dtype=pl.Float64),
        }
        for name, v in (("q", s.q), ("qd", s.qd), ("qdd", s.qdd)):
            arr = np.ascontiguousarray(v, dtype=np.float64)
            data[name] = pl.Series(arr).cast(pl.List(pl.Float64))
        for i, a in enumerate(arm_names):
            data[f"jaw_{a}_m"] = pl.Series(s.jaw_m[:, i], dtype=pl.Float64)
        frames.append(pl.DataFrame(data).select(list(cols)))
    return pl.concat(frames)


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    robot_name, obj = cfg.robot.name, cfg.object.name
    m = cfg.motion
    with timed(cfg, "execution", robot_name, catalog.scene_object(cfg, obj)) as info:
        trajectories = catalog.read(cfg, "trajectories")
        robot = load_robot(cfg.robot, cfg.gripper)
        names = joint_names(robot)
        try:
            limits = robot_limits(
                robot, m.velocity_rad_s, m.acceleration_rad_s2, m.gripper_speed_m_s
            )
            urdf = robot_urdf_limits(robot, names, m.velocity_rad_s)
        except ValueError as exc:  # a limit of zero or less; joints the URDF does not have
            raise ConfigError(f"robot '{robot_name}': {exc}") from None
        checks = Checks(urdf, m.acceleration_rad_s2, m.gripper_speed_m_s)
        summary, samples = compute(cfg, trajectories, robot.arm_names, limits, checks)
        meta = {
            "robot": robot_name,
            "object": obj,
            "velocity_rad_s": m.velocity_rad_s,
            "acceleration_rad_s2": m.acceleration_rad_s2,
            "gripper_speed_m_s": m.gripper_speed_m_s,
            "check_dt_s": m.timing_dt_s,
            "table_dt_s": cfg.execution.table_dt_s,
            "joint_names": names,
        }
        with io.OutputSet() as out:
            out.table(summary, "execution", catalog.path(cfg, "execution"), meta)
            out.table(samples, "timed_trajectories", catalog.path(cfg, "timed_trajectories"), meta)
        refused = summary.filter(~pl.col("timing_ok"))
        info.update(plans=len(summary), refused=len(refused), samples=len(samples))
    key = f"{robot_name}/{obj}"
    if len(summary) == 0:
        log.warning(
            "execution %s: no validated trajectory to time: queries validated no plan "
            "(see the failure column of its results.parquet)",
            key,
        )
        return
    if len(refused):
        log.warning(
            "execution %s: the validator refuses %d of %d timed plan(s), first: task %d %s %s: %s",
            key,
            len(refused),
            len(summary),
            refused["task_id"][0],
            refused["planner"][0],
            refused["condition"][0],
            refused["reason"][0],
        )
    d = summary["duration_s"]
    log.info(
        "execution %s: %d plans timed, %d within every limit; execution median %.1f s, p90 %.1f s",
        key,
        len(summary),
        len(summary) - len(refused),
        float(d.median() or 0.0),
        float(d.quantile(0.9, "nearest") or 0.0),
    )
