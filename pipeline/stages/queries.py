"""``queries`` stage: seeded tasks of every condition, solved by every planner, every plan's
motion planned and validated.

Writes ``data/processed/queries/<robot>/<object>/``: ``tasks.parquet`` (``scale.n_queries``
tasks per condition), ``results.parquet`` (task x planner, under the task's condition),
``plans.parquet`` (the steps of every validated plan), ``trajectories.parquet`` (the validated
motion of every row that succeeded), and ``reports/timings/queries/<robot>/<object>.parquet``
(table ``online_timings``: per task IK,CD(G_i), IK,CD(G_g), SG and search of the auto planner
with any arms, the paper's Table I, ``# paths`` and the motion time of the task's rows).

The work is :mod:`pipeline.online`; this stage reads the inputs, draws the tasks from their
seeded streams and writes the tables. Tasks mean what the paper's Table II means
(:mod:`pipeline.online.tasks`): a task *of* condition ``ir-gl`` is one where the right arm has a
feasible grasp at the initial pose and the left arm one at the goal pose. Its poses are drawn
from ``rng(cfg, "queries", robot, object, condition)`` on the scene's table inset by
``poses.table_margin_m``, at most ``queries.max_tries`` times each. Each task records its
*stratum*: the fewest regrasps + hand-overs of the auto planner under the condition (null when
G_i and G_g are not connected).

Every planner's plan (``single``, ``dual``, ``auto``) under the task's condition is a success
only with a validated trajectory (``queries.motion``, on by default; task i's motion is seeded
with ``seed * 100003 + 7 i`` and each segment's content, so a segment that several planners'
plans share is planned once and a trajectory validated once, and each row's ``motion_s`` counts
the planning of all its segments): :func:`pipeline.online.solve.solve` computes G_i and
G_g in one batched call, with this process's share of the cores as IK and collision threads
(:func:`~pipeline.inputs.robot.online_threads`; Table I's IK,CD time, shared out by rows),
searches, plans the motion with ``motion.planner`` (a blocked segment removes its graph edge
and that planner's graph is searched again, the paper's Alg. 1) and validates it.
``graph_success`` keeps the graph search's own verdict beside it. Tasks run one after another
in this process, so their timings are not disturbed by each other; ``compute.query_jobs=N``
runs the conditions in N processes instead (the same tables but the timings; each process
loads the graphs, ~5 GB at ``scale=paper``).

With ``queries.scene=random`` and ``queries.n_obstacles`` = K each task also gets K seeded
boxes on the table (from ``rng(cfg, "queries-boxes", robot, object, condition, task)``: the
same tasks as K = 0), clear of its initial and goal footprints, and is planned in that cell.
"""

from __future__ import annotations

import logging
import os
from dataclasses import asdict, replace
from typing import Any

import numpy as np

from pipeline import catalog, io
from pipeline import query_tables as tables
from pipeline.config import Config
from pipeline.errors import ConfigError
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.online import (
    ONLINE_BYTES_PER_HANDOVER_EDGE,
    OnlineInputs,
    grip_index,
    load_online,
)
from pipeline.inputs.robot import load_robot
from pipeline.memory import available_bytes
from pipeline.motion.replanning import GripIndex
from pipeline.online.cell import Parts
from pipeline.online.solve import MotionInputs, Solved, solve
from pipeline.online.tasks import footprint_radius, sample_task, task_boxes
from pipeline.parallel import fingerprint, map_chunks
from pipeline.progress import progress, show_progress
from pipeline.regrasp.search import CONDITIONS
from pipeline.seeds import rng
from pipeline.timing import timed

log = logging.getLogger(__name__)
MESH = tuple[np.ndarray, np.ndarray]  # the object mesh: vertices (n, 3) metres, faces (f, 3)


def compute(
    cfg: Config,
    inputs: OnlineInputs,
    index: GripIndex | None,
    mesh: MESH | None,
    parts: Parts | None = None,
    conditions: list[str] | None = None,
    bar: bool = True,
) -> list[Solved]:
    """``scale.n_queries`` tasks per condition of ``queries.conditions``, each drawn and
    solved (``index``: the offline grips' configurations, ``mesh``: the object's, for the
    validator; both None when ``queries.motion`` is off; ``parts``: the object's convex parts
    for the tasks' cells, default the inputs').

    ``conditions``: only the tasks of these conditions (default all), exactly as in a run of
    all: each condition draws its tasks from its own stream, and a task's motion seed and boxes
    follow its place among all tasks, so conditions can run in separate processes
    (:func:`compute_parallel`). ``bar``: a progress bar over the tasks (if ``progress``)."""
    assert cfg.robot is not None and cfg.object is not None and inputs.robot.table is not None
    q, table = cfg.queries, inputs.robot.table
    cell = inputs if parts is None else replace(inputs, parts=parts)
    motion = None if index is None or mesh is None else MotionInputs(index, cfg.motion, *mesh)
    radius = footprint_radius(mesh[0] if mesh is not None else None)
    jobs = [(c, j) for c in q.conditions for j in range(cfg.scale.n_queries)]
    chosen = [(i, c) for i, (c, _) in enumerate(jobs) if conditions is None or c in conditions]
    gens = {c: rng(cfg, "queries", cfg.robot.name, cfg.object.name, c) for c in CONDITIONS}
    desc = f"queries {cfg.robot.name}/{cfg.object.name}"
    outcomes = []
    for i, cond in progress(chosen, desc, enabled=show_progress(cfg) and bar, unit="tasks"):
        task = sample_task(gens[cond], cell, cond, cfg.poses.table_margin_m, q.max_tries)
        if q.n_obstacles > 0:
            gen = rng(cfg, "queries-boxes", cfg.robot.name, cfg.object.name, cond, i)
            task = replace(task, boxes=task_boxes(gen, table, q.n_obstacles, task, radius))
        seed = cfg.seed * 100_003 + i * 7
        outcomes.append(solve(task, cell, inputs.graphs, q.planners, motion, seed))
    return outcomes


_LOADED: dict[str, tuple[Any, ...]] = {}  # a worker's inputs, for its next condition


def _worker_inputs(cfg: Config) -> tuple[Any, ...]:
    """A worker's (inputs, grip index, mesh) for ``cfg``, loaded once per process (the last
    pair only, so that a pool reused across pairs holds one pair's graphs)."""
    key = fingerprint(asdict(cfg))
    if key not in _LOADED:
        _LOADED.clear()
        _LOADED[key] = _load(cfg)
    return _LOADED[key]


def _load(cfg: Config) -> tuple[OnlineInputs, GripIndex | None, MESH | None]:
    """(inputs, grip index, mesh (vertices, faces)) of the stage; the last two None when
    ``queries.motion`` is off."""
    assert cfg.object is not None
    inputs = load_online(cfg)
    if not cfg.queries.motion:
        return inputs, None, None
    m = load_mesh_outputs(cfg, cfg.object.name).mesh
    mesh = (np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64))
    return inputs, grip_index(cfg, inputs), mesh


def condition_chunk(lo: int, hi: int, seed: int, cfg: Config) -> list[Solved]:
    """A worker of :func:`compute_parallel` (``seed`` unused): the tasks of conditions
    ``lo:hi`` of ``queries.conditions``."""
    inputs, index, mesh = _worker_inputs(cfg)
    conds = list(cfg.queries.conditions)[lo:hi]
    return compute(cfg, inputs, index, mesh, conditions=conds, bar=False)


def compute_parallel(cfg: Config, n_jobs: int) -> list[Solved]:
    """:func:`compute` with the conditions in ``n_jobs`` processes (``compute.query_jobs``),
    each loading its own inputs: the same outcomes in the same order, only the timings differ
    (each process has a core; two processes share the memory bandwidth)."""
    assert cfg.robot is not None and cfg.object is not None
    conds = list(cfg.queries.conditions)
    parts = map_chunks(
        condition_chunk,
        len(conds),
        compute=replace(cfg.compute, n_jobs=n_jobs),
        seed=cfg.seed,
        args=(cfg,),
        desc=f"queries {cfg.robot.name}/{cfg.object.name} ({n_jobs} processes)",
        progress=show_progress(cfg),
        chunk_size=1,
    )
    return [o for chunk in parts for o in chunk]


def check_config(cfg: Config) -> int:
    """``queries.scene`` is fixed (no random boxes) or random with K >= 1 boxes per task, and
    ``compute.query_jobs`` >= 1; the number of processes to run the conditions in (no more
    than the conditions, nor than the cores ``compute.n_jobs`` gives)."""
    q = cfg.queries
    if q.scene not in ("fixed", "random"):
        raise ConfigError(f"queries.scene={q.scene}: use fixed or random")
    if q.scene == "random" and q.n_obstacles < 1:
        raise ConfigError(
            f"queries.scene=random needs queries.n_obstacles=K >= 1 boxes per task "
            f"(got {q.n_obstacles})"
        )
    if q.scene == "fixed" and q.n_obstacles != 0:
        raise ConfigError(
            f"queries.n_obstacles={q.n_obstacles} needs queries.scene=random (random boxes per "
            "task); with scene=fixed every task is planned in the cell of scene=<name>"
        )
    if cfg.compute.query_jobs < 1:
        raise ConfigError(
            f"compute.query_jobs={cfg.compute.query_jobs}: give the number of processes for "
            "the conditions, 1 (one after another, clean timings) up to 4"
        )
    if cfg.compute.backend == "sequential":
        return 1
    cores = cfg.compute.n_jobs if cfg.compute.n_jobs >= 1 else (os.cpu_count() or 1)
    return min(cfg.compute.query_jobs, len(q.conditions), cores)


def processes_that_fit(cfg: Config, n_jobs: int, available: int | None = None) -> int:
    """How many of the ``n_jobs`` condition processes fit in memory: each loads the pair's
    search graphs (~``ONLINE_BYTES_PER_HANDOVER_EDGE`` bytes a hand-over edge, ~14 GB for the
    drill pairs at paper scale), so fewer, with a warning, where ``n_jobs`` of them would take
    more than the system has ``available`` (bytes; psutil's figure by default)."""
    if n_jobs <= 1 or not cfg.compute.memory_check:
        return n_jobs
    meta = catalog.read_metadata(cfg, "nodes")
    need = int(meta.get("stats", {}).get("edges_handover", 0)) * ONLINE_BYTES_PER_HANDOVER_EDGE
    have = available_bytes() if available is None else available
    fit = max(1, min(n_jobs, have // max(need, 1)))
    if fit < n_jobs:
        log.warning(
            "queries %s/%s: %d processes (compute.query_jobs) would hold %.1f GB of search "
            "graphs, %.1f GB available: the conditions run in %d",
            cfg.robot.name if cfg.robot else "?",
            cfg.object.name if cfg.object else "?",
            n_jobs,
            n_jobs * need / 1e9,
            have / 1e9,
            fit,
        )
    return int(fit)


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None and cfg.gripper is not None
    n_jobs = processes_that_fit(cfg, check_config(cfg))
    if n_jobs != cfg.compute.query_jobs:  # the threads of one process: the cores it has
        cfg = replace(cfg, compute=replace(cfg.compute, query_jobs=n_jobs))
    robot, obj = cfg.robot.name, cfg.object.name
    if n_jobs == 1:
        inputs, index, mesh = _load(cfg)
        pose_T, handover_T, arms = inputs.pose_T, inputs.handover_T, inputs.robot
    else:  # the workers load the graphs; this process reads the small tables only
        arms = load_robot(cfg.robot, cfg.gripper)  # fail early on a bad robot description
        pose_T = catalog.read(cfg, "poses")["world_T_obj"].to_numpy().reshape(-1, 4, 4)
        handover_T = catalog.read(cfg, "handover_poses")["world_T_obj"].to_numpy()
        handover_T = handover_T.reshape(-1, 4, 4)
    dof = sum(arms.arm(a).dof for a in arms.arm_names)
    scene = catalog.scene_key(cfg)  # '' in the empty cell; else the tables' object key has it
    with timed(
        cfg,
        "queries",
        robot,
        catalog.scene_object(cfg),
        gripper=cfg.gripper.name,
        dof=dof,
        processes=n_jobs,
    ) as info:
        if n_jobs == 1:
            outcomes = compute(cfg, inputs, index, mesh)
        else:
            outcomes = compute_parallel(cfg, n_jobs)
        results, timings = tables.results_frame(outcomes), tables.timings_frame(outcomes)
        meta = {"robot": robot, "object": obj, "seed": cfg.seed, "n_queries": cfg.scale.n_queries}
        meta |= {"scene": scene} if scene else {}
        with io.OutputSet() as o:
            o.table(tables.tasks_frame(outcomes), "tasks", catalog.path(cfg, "tasks"), meta)
            o.table(results, "results", catalog.path(cfg, "results"), meta)
            plans = tables.plans_frame(outcomes, pose_T, handover_T)
            o.table(plans, "plans", catalog.path(cfg, "plans"), meta)
            trajectories = tables.trajectories_frame(outcomes)
            o.table(trajectories, "trajectories", catalog.path(cfg, "trajectories"), meta)
            o.table(timings, "online_timings", catalog.path(cfg, "online_timings"), meta)
        info.update(tables.summary(outcomes, results, timings))
    log_outcomes(cfg, outcomes, info["success"], info["median_online_s"])


def log_outcomes(
    cfg: Config, outcomes: list[Solved], rates: dict[str, float], median: float
) -> None:
    """A warning when tasks have no feasible grasp of their condition's arms; the summary."""
    assert cfg.robot is not None and cfg.object is not None
    key = f"{cfg.robot.name}/{cfg.object.name}"
    infeasible = sum(
        1
        for o in outcomes
        if not any(o.init.count(a) for a in CONDITIONS[str(o.condition)][0])
        or not any(o.goal.count(a) for a in CONDITIONS[str(o.condition)][1])
    )
    if infeasible:
        log.warning(
            "queries %s: %d of %d task(s) have no feasible grasp of the condition's arm at the "
            "initial or goal pose after %d tries: the table may be out of that arm's reach",
            key,
            infeasible,
            len(outcomes),
            cfg.queries.max_tries,
        )
    log.info(
        "queries %s: %d tasks, median online %.3f s; success %s",
        key,
        len(outcomes),
        median,
        ", ".join(f"{k} {v:.2f}" for k, v in rates.items()),
    )
