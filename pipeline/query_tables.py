"""Solved tasks (:class:`~pipeline.online.solve.Solved`) as the ``queries`` stage's tables of
:mod:`pipeline.schemas`.

``tasks`` (one row per task: its poses, tries, G_i / G_g grasp counts, stratum, boxes as JSON),
``results`` (task x planner), ``plans`` (the steps of every successful row, the object pose at
each), ``trajectories`` (the validated motion of every successful row) and ``online_timings``
(Table I: the timed auto plan's split, ``# paths`` and the motion time). Task ids are the
positions in the list given. :func:`summary` and :func:`success_rates` are the counts the stage
logs and stores beside its wall time.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import polars as pl

from pipeline import schemas
from pipeline.columns import steps_frame
from pipeline.motion.replanning import TaskMotion
from pipeline.motion.validator.trajectory import trajectory_frame
from pipeline.online.search import step_poses
from pipeline.online.solve import Solved
from pipeline.robot.obstacles import Obstacle
from pipeline.vocab import ARM_NAMES, NOT_APPLICABLE


def boxes_json(boxes: tuple[Obstacle, ...]) -> str:
    """A task's boxes as JSON: name, size_m, xyz (world, m), yaw (rad)."""
    out = [
        {
            "name": b.name,
            "size_m": [round(v, 6) for v in b.size_m],
            "xyz": [round(float(v), 6) for v in b.world_T[:3, 3]],
            "yaw": round(float(np.arctan2(b.world_T[1, 0], b.world_T[0, 0])), 6),
        }
        for b in boxes
    ]
    return json.dumps(out)


def tasks_frame(outcomes: list[Solved]) -> pl.DataFrame:
    rows: dict[str, list[Any]] = {c: [] for c in schemas.TASKS.columns}
    for i, o in enumerate(outcomes):
        rows["task_id"].append(i)
        rows["condition"].append(o.condition)
        rows["stratum"].append(o.stratum)
        rows["n_obstacles"].append(len(o.boxes))
        rows["obstacles"].append(boxes_json(o.boxes))
        t = o.task
        for side, g, tries in (("init", o.init, t.init_tries), ("goal", o.goal, t.goal_tries)):
            rows[f"{side}_placement"].append(g.pose.placement_id)
            rows[f"{side}_x"].append(g.pose.x)
            rows[f"{side}_y"].append(g.pose.y)
            rows[f"{side}_yaw"].append(g.pose.yaw)
            rows[f"{side}_world_T_obj"].append(g.world_T_obj)
            rows[f"{side}_tries"].append(tries)
            rows[f"{side}_grips_right"].append(g.count(0))
            rows[f"{side}_grips_left"].append(g.count(1))
    cols = schemas.TASKS.columns
    return pl.DataFrame(
        [
            pl.Series(c, np.asarray(v).reshape(-1, 4, 4) if "T_obj" in c else v, dtype=cols[c])
            for c, v in rows.items()
        ]
    )


def results_frame(outcomes: list[Solved]) -> pl.DataFrame:
    rows = []
    for i, o in enumerate(outcomes):
        for row in o.rows:
            r, ok = row.final(), row.success
            rows.append(
                {
                    "task_id": i,
                    "planner": row.plan.planner,
                    "condition": o.condition,
                    "success": ok,
                    "graph_success": row.plan.success,
                    "n_regrasp": r.n_regrasp if ok else None,
                    "n_handover": r.n_handover if ok else None,
                    "arms_used": "+".join(ARM_NAMES[a] for a in r.arms_used) if ok else None,
                    "path_cost": r.path_cost if ok else None,
                    "failure": row.failure(),
                    "motion_success": None if row.motion is None else row.motion.success,
                    "n_replans": None if row.motion is None else row.motion.outcome.n_replans,
                    **_clearance(row.motion),
                }
            )
    return pl.DataFrame(rows, schema=schemas.RESULTS.columns)


def _clearance(motion: TaskMotion | None) -> dict[str, float]:
    """The validator's clearance and penetration (metres), NaN where nothing was validated."""
    v = None if motion is None else motion.validation
    return {
        "min_clearance_m": float("nan") if v is None else v.min_clearance_m,
        "max_penetration_m": float("nan") if v is None else v.max_penetration_m,
    }


def trajectories_frame(outcomes: list[Solved]) -> pl.DataFrame:
    frames = []
    for i, o in enumerate(outcomes):
        for row in o.rows:
            if row.motion is not None and row.motion.success:
                motion = row.motion.outcome.motion
                assert motion is not None and motion.trajectory is not None
                cond = str(o.condition)
                frames.append(trajectory_frame(motion.trajectory, i, row.plan.planner, cond))
    if not frames:
        return pl.DataFrame(schema=schemas.TRAJECTORIES.columns)
    return pl.concat(frames)


def plans_frame(outcomes: list[Solved], pose_T: np.ndarray, handover_T: np.ndarray) -> pl.DataFrame:
    """The steps of every successful row; pose_T (n, 4, 4), handover_T (h, 4, 4): the graph's
    table and hand-over poses."""
    frames = []
    for i, o in enumerate(outcomes):
        for row in o.rows:
            if not row.success:
                continue
            r = row.final()
            poses = step_poses(r.steps, o.init.world_T_obj, o.goal.world_T_obj, pose_T, handover_T)
            frames.append(
                steps_frame(r.steps, poses).with_columns(
                    pl.lit(i, dtype=pl.Int32).alias("task_id"),
                    pl.lit(row.plan.planner).alias("planner"),
                    pl.lit(o.condition).alias("condition"),
                )
            )
    if not frames:
        return pl.DataFrame(schema=schemas.PLANS.columns)
    return pl.concat(frames).select(list(schemas.PLANS.columns))


def timings_frame(outcomes: list[Solved]) -> pl.DataFrame:
    rows = [
        {
            "task_id": i,
            **o.timed_plan.timings,
            "n_init_grips": len(o.init),
            "n_goal_grips": len(o.goal),
            "n_paths": o.n_paths,
            "motion_s": o.motion_s if any(r.motion for r in o.rows) else None,
        }
        for i, o in enumerate(outcomes)
    ]
    return pl.DataFrame(rows, schema=schemas.ONLINE_TIMINGS.columns)


def summary(outcomes: list[Solved], results: pl.DataFrame, timings: pl.DataFrame) -> dict:
    """The stage timing record's counts: tasks, success rates, medians."""
    median = float(timings["online_s"].median() or 0.0) if timings.height else 0.0
    motions = [r.motion for o in outcomes for r in o.rows if r.motion is not None]
    times = [m.outcome.motion_s for m in motions]
    replans = [m.outcome.n_replans for m in motions]
    return {
        "tasks": len(outcomes),
        "success": success_rates(results),
        "median_online_s": median,
        "motion_success": sum(m.success for m in motions),
        "motion_planned": len(motions),
        "median_motion_s": float(np.median(times)) if motions else None,
        "replans_per_task": float(np.mean(replans)) if motions else None,
    }


def success_rates(results: pl.DataFrame) -> dict[str, float]:
    """Validated success rate per planner over the tasks of its applicable conditions."""
    df = results.filter(pl.col("failure").is_null() | (pl.col("failure") != NOT_APPLICABLE))
    agg = df.group_by("planner").agg(pl.col("success").mean()).sort("planner")
    return {str(p): float(s) for p, s in agg.iter_rows()}
