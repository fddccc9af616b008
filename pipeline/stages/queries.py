"""``queries`` stage: seeded random tasks, solved by every planner under every condition.

Writes ``data/processed/queries/<robot>/<object>/``: ``tasks.parquet`` (``scale.n_queries``
tasks), ``results.parquet`` (task x planner x condition; plus ``auto`` with condition ``any``,
the planner's own choice of arms), ``plans.parquet`` (the steps of every successful plan), and
``reports/timings/queries/<robot>/<object>.parquet`` (table ``online_timings``: per task
IK,CD(G_i), IK,CD(G_g), SG, search of the ``auto``/``any`` plan, and ``# paths``).

A task pose is a uniformly random placement, a uniform (x, y) on the table inset by
``poses.table_margin_m`` and a uniform yaw in [0, 2 pi), drawn from
``rng(cfg, "queries", robot, object)``; it is drawn again (at most ``queries.max_tries`` times)
until at least one arm has a feasible grasp there. The initial pose is drawn first, then the
goal. G_i and G_g are computed once per task and reused by every planner and condition; tasks
run one after another in this process, so their timings are not disturbed by each other.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
import polars as pl

from pipeline import io, schemas
from pipeline.config import Config
from pipeline.planning.graph import ARM_NAMES
from pipeline.planning.online import (
    PartialGraph,
    TaskPlan,
    TaskPose,
    count_paths,
    make_query,
    partial_graph,
    solve,
    step_poses,
)
from pipeline.stages.common import processed_dir, rng, show_progress, timed, timing_path
from pipeline.stages.plan import OnlineInputs, load_online, steps_frame, table_bounds

log = logging.getLogger(__name__)
ANY = "any"  # the condition value of the auto planner's own choice of arms


def sample_pose(
    gen: np.random.Generator, n_placements: int, lo: np.ndarray, hi: np.ndarray
) -> TaskPose:
    """A random placement at a uniform (x, y) in [lo, hi] (2,) metres and a uniform yaw."""
    pid = int(gen.integers(n_placements))
    x, y = gen.uniform(lo, hi)
    return TaskPose(pid, float(x), float(y), float(gen.uniform(0.0, 2.0 * np.pi)))


def sample_feasible(
    gen: np.random.Generator, inputs: OnlineInputs, margin_m: float, max_tries: int
) -> tuple[PartialGraph, int]:
    """Draw poses until one arm has a feasible grasp; (its partial graph, tries). After
    ``max_tries`` the last (infeasible) draw is returned."""
    lo, hi = table_bounds(inputs.table, margin_m)
    for tries in range(1, max_tries + 1):
        pose = sample_pose(gen, inputs.obj.n_placements, lo, hi)
        g = partial_graph(inputs.robot, inputs.obj, pose, inputs.params)
        if len(g):
            return g, tries
    return g, max_tries


@dataclass
class TaskOutcome:
    """One task: its partial graphs, every plan, and the timed auto/any plan."""

    init: PartialGraph
    goal: PartialGraph
    init_tries: int
    goal_tries: int
    plans: list[TaskPlan]
    timed_plan: TaskPlan
    n_paths: int


def solve_task(
    inputs: OnlineInputs,
    init: PartialGraph,
    goal: PartialGraph,
    planners: list[str],
    conditions: list[str],
) -> tuple[list[TaskPlan], TaskPlan, int]:
    """Every planner x condition on one task (one shared query), then the timed auto/any plan
    (which builds its own query, so that SG includes it) and its ``# paths``."""
    query = make_query(init, goal)
    plans = [solve(inputs.graphs, init, goal, p, c, query) for p in planners for c in conditions]
    timed_plan = solve(inputs.graphs, init, goal, "auto", None)
    return plans, timed_plan, count_paths(inputs.graphs["auto"], query)


def compute(cfg: Config, inputs: OnlineInputs) -> list[TaskOutcome]:
    assert cfg.robot is not None and cfg.object is not None
    gen = rng(cfg, "queries", cfg.robot.name, cfg.object.name)
    margin, tries = cfg.poses.table_margin_m, cfg.queries.max_tries
    outcomes = []
    tasks = range(cfg.scale.n_queries)
    if show_progress(cfg):
        from tqdm import tqdm

        tasks = tqdm(tasks, desc=f"queries {cfg.robot.name}/{cfg.object.name}")
    for _ in tasks:
        gi, ti = sample_feasible(gen, inputs, margin, tries)
        gg, tg = sample_feasible(gen, inputs, margin, tries)
        plans, timed_plan, n_paths = solve_task(
            inputs, gi, gg, list(cfg.queries.planners), list(cfg.queries.conditions)
        )
        outcomes.append(TaskOutcome(gi, gg, ti, tg, plans, timed_plan, n_paths))
    return outcomes


def tasks_frame(outcomes: list[TaskOutcome]) -> pl.DataFrame:
    rows: dict[str, list[Any]] = {c: [] for c in schemas.TASKS.columns}
    for i, o in enumerate(outcomes):
        rows["task_id"].append(i)
        for side, g, tries in (("init", o.init, o.init_tries), ("goal", o.goal, o.goal_tries)):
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


def _all_plans(o: TaskOutcome) -> list[TaskPlan]:
    return [*o.plans, o.timed_plan]


def results_frame(outcomes: list[TaskOutcome]) -> pl.DataFrame:
    rows = []
    for i, o in enumerate(outcomes):
        for tp in _all_plans(o):
            r = tp.result
            rows.append(
                {
                    "task_id": i,
                    "planner": tp.planner,
                    "condition": tp.condition or ANY,
                    "success": r.success,
                    "n_regrasp": r.n_regrasp if r.success else None,
                    "n_handover": r.n_handover if r.success else None,
                    "arms_used": "+".join(ARM_NAMES[a] for a in r.arms_used) if r.success else None,
                    "path_cost": r.path_cost if r.success else None,
                    "failure": None if r.success else r.failure,
                }
            )
    return pl.DataFrame(rows, schema=schemas.RESULTS.columns)


def plans_frame(outcomes: list[TaskOutcome], inputs: OnlineInputs) -> pl.DataFrame:
    frames = []
    for i, o in enumerate(outcomes):
        for tp in _all_plans(o):
            if not tp.success:
                continue
            poses = step_poses(
                tp.steps, o.init.world_T_obj, o.goal.world_T_obj, inputs.pose_T, inputs.handover_T
            )
            frames.append(
                steps_frame(tp.steps, poses).with_columns(
                    pl.lit(i, dtype=pl.Int32).alias("task_id"),
                    pl.lit(tp.planner).alias("planner"),
                    pl.lit(tp.condition or ANY).alias("condition"),
                )
            )
    if not frames:
        return pl.DataFrame(schema=schemas.PLANS.columns)
    return pl.concat(frames).select(list(schemas.PLANS.columns))


def timings_frame(outcomes: list[TaskOutcome]) -> pl.DataFrame:
    rows = [
        {
            "task_id": i,
            **o.timed_plan.timings,
            "n_init_grips": len(o.init),
            "n_goal_grips": len(o.goal),
            "n_paths": o.n_paths,
        }
        for i, o in enumerate(outcomes)
    ]
    return pl.DataFrame(rows, schema=schemas.ONLINE_TIMINGS.columns)


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    robot, obj = cfg.robot.name, cfg.object.name
    inputs = load_online(cfg)
    out = processed_dir(cfg, "queries", robot, obj)
    with timed(cfg, "queries", robot, obj) as info:
        outcomes = compute(cfg, inputs)
        results = results_frame(outcomes)
        timings = timings_frame(outcomes)
        meta = {"robot": robot, "object": obj, "seed": cfg.seed, "n_queries": cfg.scale.n_queries}
        with io.OutputSet() as o:
            o.table(tasks_frame(outcomes), "tasks", out / "tasks.parquet", meta)
            o.table(results, "results", out / "results.parquet", meta)
            o.table(plans_frame(outcomes, inputs), "plans", out / "plans.parquet", meta)
            tpath = timing_path(cfg, "queries", robot, obj).with_suffix(".parquet")
            o.table(timings, "online_timings", tpath, meta)
        rates = success_rates(results)
        median = float(timings["online_s"].median() or 0.0) if timings.height else 0.0
        info.update(tasks=len(outcomes), success=rates, median_online_s=median)
    infeasible = sum(1 for o in outcomes if not len(o.init) or not len(o.goal))
    if infeasible:
        log.warning(
            "queries %s/%s: %d task(s) have no feasible grasp at the initial or goal pose after "
            "%d tries",
            robot,
            obj,
            infeasible,
            cfg.queries.max_tries,
        )
    log.info(
        "queries %s/%s: %d tasks, median online %.3f s; success %s",
        robot,
        obj,
        len(outcomes),
        median,
        ", ".join(f"{k} {v:.2f}" for k, v in rates.items()),
    )


def success_rates(results: pl.DataFrame) -> dict[str, float]:
    """Success rate per planner over its applicable conditions (``any`` excluded)."""
    df = results.filter(pl.col("condition") != ANY).filter(
        pl.col("failure").is_null() | (pl.col("failure") != "not_applicable")
    )
    agg = df.group_by("planner").agg(pl.col("success").mean()).sort("planner")
    return {str(p): float(s) for p, s in agg.iter_rows()}
