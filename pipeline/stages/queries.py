"""``queries`` stage: seeded random tasks, solved by every planner under every condition.

Writes ``data/processed/queries/<robot>/<object>/``: ``tasks.parquet`` (``scale.n_queries``
tasks), ``results.parquet`` (task x planner x condition; plus ``auto`` with condition ``any``,
the planner's own choice of arms), ``plans.parquet`` (the steps of every successful plan), and
``reports/timings/queries/<robot>/<object>.parquet`` (table ``online_timings``: per task
IK,CD(G_i), IK,CD(G_g), SG, search of the ``auto``/``any`` plan, ``# paths`` and motion time),
and ``trajectories.parquet``: the validated motion of every ``auto``/``any`` plan.

Motion (``queries.motion``, on by default): the ``auto``/``any`` plan of each task is expanded
into key configurations and planned with ``motion.planner``; a blocked segment removes its graph
edge and the search runs again (the paper's Alg. 1). That row counts as a success only when the
trajectory passes the independent validator; the other planner x condition rows are graph
plans, as in the paper's Table II.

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

from pipeline import catalog, io, schemas
from pipeline.common import rng, show_progress, timed
from pipeline.config import Config
from pipeline.frames import steps_frame
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.online import (
    OnlineInputs,
    grip_index,
    load_online,
    table_bounds,
)
from pipeline.motion.replanning import GripIndex, TaskMotion, plan_task_motion
from pipeline.motion.validate import trajectory_frame
from pipeline.regrasp.partial import (
    PartialGraph,
    TaskPlan,
    TaskPose,
    count_paths,
    make_query,
    partial_graph,
    solve,
    step_poses,
)
from pipeline.vocab import ANY, ARM_NAMES

log = logging.getLogger(__name__)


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
    motion: TaskMotion | None = None

    def timed_success(self) -> bool:
        """The auto/any plan succeeds: searched, and its motion validated when planned."""
        if self.motion is None:
            return self.timed_plan.success
        return self.timed_plan.success and self.motion.success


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


def compute(
    cfg: Config, inputs: OnlineInputs, index: GripIndex | None, vertices: np.ndarray | None
) -> list[TaskOutcome]:
    """Every task of ``cfg.scale.n_queries``: sampled, solved by every planner x condition, and
    the motion of its auto/any plan (``index``: the offline grips' configurations, ``vertices``:
    the object mesh's (n, 3) metres; both None when ``queries.motion`` is off)."""
    assert cfg.robot is not None and cfg.object is not None
    gen = rng(cfg, "queries", cfg.robot.name, cfg.object.name)
    margin, tries = cfg.poses.table_margin_m, cfg.queries.max_tries
    outcomes = []
    tasks = range(cfg.scale.n_queries)
    if show_progress(cfg):
        from tqdm import tqdm

        tasks = tqdm(tasks, desc=f"queries {cfg.robot.name}/{cfg.object.name}")
    for i in tasks:
        gi, ti = sample_feasible(gen, inputs, margin, tries)
        gg, tg = sample_feasible(gen, inputs, margin, tries)
        plans, timed_plan, n_paths = solve_task(
            inputs, gi, gg, list(cfg.queries.planners), list(cfg.queries.conditions)
        )
        motion = None
        if index is not None and vertices is not None and timed_plan.success:
            motion = plan_task_motion(
                inputs.robot,
                inputs.obj,
                inputs.graphs["auto"],
                index,
                gi,
                gg,
                timed_plan.result,
                cfg.motion,
                vertices,
                seed=cfg.seed * 100_003 + int(i),
            )
        outcomes.append(TaskOutcome(gi, gg, ti, tg, plans, timed_plan, n_paths, motion))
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


def _all_plans(o: TaskOutcome) -> list[tuple[TaskPlan, bool]]:
    """(plan, is the timed auto/any plan) for every result row of a task."""
    return [*((p, False) for p in o.plans), (o.timed_plan, True)]


def _final(o: TaskOutcome, tp: TaskPlan, timed: bool) -> tuple[Any, bool, str | None]:
    """The row's plan result (after Alg. 1's replans), success and failure."""
    r = tp.result
    if not timed or o.motion is None:
        return r, r.success, None if r.success else r.failure
    out = o.motion.outcome
    final = out.plan if out.success else r
    if o.motion.success:
        return final, True, None
    if not out.success:
        return r, False, f"motion: {out.failure}"
    reasons = o.motion.validation.reasons if o.motion.validation else ["not validated"]
    return r, False, f"motion: invalid trajectory ({reasons[0]})"


def results_frame(outcomes: list[TaskOutcome]) -> pl.DataFrame:
    rows = []
    for i, o in enumerate(outcomes):
        for tp, is_timed in _all_plans(o):
            r, ok, failure = _final(o, tp, is_timed)
            m = o.motion.outcome if (is_timed and o.motion is not None) else None
            rows.append(
                {
                    "task_id": i,
                    "planner": tp.planner,
                    "condition": tp.condition or ANY,
                    "success": ok,
                    "n_regrasp": r.n_regrasp if ok else None,
                    "n_handover": r.n_handover if ok else None,
                    "arms_used": "+".join(ARM_NAMES[a] for a in r.arms_used) if ok else None,
                    "path_cost": r.path_cost if ok else None,
                    "failure": failure,
                    "motion_success": None if m is None else bool(o.motion and o.motion.success),
                    "n_replans": None if m is None else m.n_replans,
                }
            )
    return pl.DataFrame(rows, schema=schemas.RESULTS.columns)


def trajectories_frame(outcomes: list[TaskOutcome]) -> pl.DataFrame:
    frames = []
    for i, o in enumerate(outcomes):
        if o.motion is not None and o.motion.success:
            motion = o.motion.outcome.motion
            assert motion is not None and motion.trajectory is not None
            frames.append(trajectory_frame(motion.trajectory, i, "auto", ANY))
    if not frames:
        return pl.DataFrame(schema=schemas.TRAJECTORIES.columns)
    return pl.concat(frames)


def plans_frame(outcomes: list[TaskOutcome], inputs: OnlineInputs) -> pl.DataFrame:
    frames = []
    for i, o in enumerate(outcomes):
        for tp, is_timed in _all_plans(o):
            r, ok, _ = _final(o, tp, is_timed)
            if not ok:
                continue
            poses = step_poses(
                r.steps, o.init.world_T_obj, o.goal.world_T_obj, inputs.pose_T, inputs.handover_T
            )
            frames.append(
                steps_frame(r.steps, poses).with_columns(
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
            "motion_s": o.motion.outcome.motion_s if o.motion is not None else None,
        }
        for i, o in enumerate(outcomes)
    ]
    return pl.DataFrame(rows, schema=schemas.ONLINE_TIMINGS.columns)


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    robot, obj = cfg.robot.name, cfg.object.name
    assert cfg.gripper is not None
    inputs = load_online(cfg)
    index, vertices = None, None
    if cfg.queries.motion:
        index = grip_index(cfg, inputs)
        vertices = np.asarray(load_mesh_outputs(cfg, obj).mesh.vertices)
    dof = sum(inputs.robot.arm(a).dof for a in inputs.robot.arm_names)
    with timed(cfg, "queries", robot, obj, gripper=cfg.gripper.name, dof=dof) as info:
        outcomes = compute(cfg, inputs, index, vertices)
        results = results_frame(outcomes)
        timings = timings_frame(outcomes)
        meta = {"robot": robot, "object": obj, "seed": cfg.seed, "n_queries": cfg.scale.n_queries}
        with io.OutputSet() as o:
            o.table(tasks_frame(outcomes), "tasks", catalog.path(cfg, "tasks"), meta)
            o.table(results, "results", catalog.path(cfg, "results"), meta)
            o.table(plans_frame(outcomes, inputs), "plans", catalog.path(cfg, "plans"), meta)
            o.table(
                trajectories_frame(outcomes),
                "trajectories",
                catalog.path(cfg, "trajectories"),
                meta,
            )
            o.table(timings, "online_timings", catalog.path(cfg, "online_timings"), meta)
        rates = success_rates(results)
        median = float(timings["online_s"].median() or 0.0) if timings.height else 0.0
        motions = [o.motion for o in outcomes if o.motion is not None]
        info.update(
            tasks=len(outcomes),
            success=rates,
            median_online_s=median,
            motion_success=sum(m.success for m in motions),
            motion_planned=len(motions),
            median_motion_s=float(np.median([m.outcome.motion_s for m in motions]))
            if motions
            else None,
            replans_per_task=float(np.mean([m.outcome.n_replans for m in motions]))
            if motions
            else None,
        )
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
