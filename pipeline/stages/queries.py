"""``queries`` stage: seeded tasks of every condition, solved by every planner, every plan's
motion planned and validated.

Writes ``data/processed/queries/<robot>/<object>/``: ``tasks.parquet`` (``scale.n_queries``
tasks per condition), ``results.parquet`` (task x planner, under the task's condition),
``plans.parquet`` (the steps of every validated plan), ``trajectories.parquet`` (the validated
motion of every row that succeeded), and ``reports/timings/queries/<robot>/<object>.parquet``
(table ``online_timings``: per task IK,CD(G_i), IK,CD(G_g), SG and search of the auto planner
with any arms, the paper's Table I, ``# paths`` and the motion time of the task's rows).

Tasks mean what the paper's Table II means: a task *of* condition ``ir-gl`` is one where the
right arm has a feasible grasp at the initial pose and the left arm one at the goal pose. A task
pose is a uniformly random placement, a uniform (x, y) on the table inset by
``poses.table_margin_m`` and a uniform yaw in [0, 2 pi), drawn from ``rng(cfg, "queries",
robot, object, condition)``; it is drawn again (at most ``queries.max_tries`` times) until the
condition's arm has a feasible grasp there and the object clears the robot at rest, which every
plan starts and ends at (the initial pose first, then the goal). Each task
records its *stratum*: the fewest regrasps + hand-overs of the auto planner under the condition
(null when G_i and G_g are not connected).

Every planner's plan (``single``, ``dual``, ``auto``) under the task's condition is a success
only with a validated trajectory (``queries.motion``, on by default): the plan is expanded into
key configurations and planned with ``motion.planner``; a blocked segment removes its graph
edge and that planner's graph is searched again (the paper's Alg. 1); the trajectory must pass
the independent validator. ``graph_success`` keeps the graph search's own verdict beside it.
The task's G_i and G_g that the planners use are computed again once both poses are drawn, as a
planner given the task would: in one batched call, with this process's share of the cores as
IK and collision threads (:func:`~pipeline.inputs.robot.online_threads`); that call is Table I's
IK,CD time, shared out by rows. Rows are computed alone, so these are the sampler's graphs.
Tasks run one after another in this process, so their timings are not disturbed by each other;
``compute.query_jobs=N`` runs the conditions in N processes instead (the same tables but the
timings; each process loads the graphs, ~5 GB at ``scale=paper``).
"""

from __future__ import annotations

import json
import logging
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
import polars as pl

from pipeline import catalog, io, schemas
from pipeline.columns import steps_frame
from pipeline.config import Config
from pipeline.errors import ConfigError
from pipeline.feasibility.grips import rest_status
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.online import (
    OnlineInputs,
    grip_index,
    load_online,
    table_bounds,
)
from pipeline.inputs.robot import load_robot
from pipeline.motion.replanning import GripIndex, TaskMotion, plan_task_motion
from pipeline.motion.validator.trajectory import trajectory_frame
from pipeline.parallel import fingerprint, map_chunks
from pipeline.progress import progress, show_progress
from pipeline.regrasp.partial import (
    PartialGraph,
    TaskPlan,
    TaskPose,
    count_paths,
    make_query,
    partial_graph,
    partial_graphs,
    solve,
    step_poses,
)
from pipeline.regrasp.search import CONDITIONS, graph_key
from pipeline.robot.obstacles import Obstacle, random_boxes
from pipeline.seeds import rng
from pipeline.timing import timed
from pipeline.vocab import ARM_NAMES, NOT_APPLICABLE, OK

log = logging.getLogger(__name__)


def sample_pose(
    gen: np.random.Generator, n_placements: int, lo: np.ndarray, hi: np.ndarray
) -> TaskPose:
    """A random placement at a uniform (x, y) in [lo, hi] (2,) metres and a uniform yaw."""
    pid = int(gen.integers(n_placements))
    x, y = gen.uniform(lo, hi)
    return TaskPose(pid, float(x), float(y), float(gen.uniform(0.0, 2.0 * np.pi)))


def sample_feasible(
    gen: np.random.Generator,
    inputs: OnlineInputs,
    margin_m: float,
    max_tries: int,
    arms: tuple[int, ...] = (0, 1),
) -> tuple[PartialGraph, int]:
    """Draw poses until one of ``arms`` (codes) has a feasible grasp and the object there
    clears the robot at rest (:func:`~pipeline.feasibility.grips.rest_status`); (its partial
    graph, tries). After ``max_tries`` the last (infeasible) draw is returned. The checks do
    not draw, so the stream of poses is the same whichever rejects a draw."""
    lo, hi = table_bounds(inputs.table, margin_m)
    for tries in range(1, max_tries + 1):
        pose = sample_pose(gen, inputs.obj.n_placements, lo, hi)
        g = partial_graph(inputs.robot, inputs.obj, pose, inputs.params)
        if any(g.count(a) for a in arms) and rest_clear(inputs, g):
            return g, tries
    return g, max_tries


def rest_clear(inputs: OnlineInputs, g: PartialGraph) -> bool:
    """The object at ``g``'s pose clears the robot at rest."""
    return bool(rest_status(inputs.robot, inputs.obj.name, g.world_T_obj)[0] == OK)


@dataclass
class Row:
    """One planner on one task: the graph plan and, when planned, its motion."""

    plan: TaskPlan
    motion: TaskMotion | None = None

    @property
    def success(self) -> bool:
        """A validated trajectory (or, with ``queries.motion`` off, the graph plan)."""
        if not self.plan.success:
            return False
        return self.motion is None or self.motion.success

    def final(self) -> Any:
        """The plan result that was executed: after Alg. 1's replans when it succeeded."""
        if self.motion is not None and self.motion.outcome.success:
            return self.motion.outcome.plan
        return self.plan.result

    def failure(self) -> str | None:
        if self.success:
            return None
        if not self.plan.success or self.motion is None:
            return self.plan.result.failure
        out = self.motion.outcome
        if not out.success:
            return f"motion: {out.failure}"
        v = self.motion.validation  # falsy when it failed: test for None, not truth
        reasons = (v.reasons or ["no reason given"]) if v is not None else ["not validated"]
        return f"motion: invalid trajectory ({reasons[0]})"


@dataclass
class TaskOutcome:
    """One task of a condition: its partial graphs, each planner's row, the timed auto plan."""

    condition: str
    init: PartialGraph
    goal: PartialGraph
    init_tries: int
    goal_tries: int
    rows: list[Row]
    timed_plan: TaskPlan  # auto, any arms: Table I's online timings
    n_paths: int
    stratum: int | None  # fewest regrasps + hand-overs of auto under the condition
    boxes: tuple[Obstacle, ...] = ()  # the task's random obstacles (queries.n_obstacles)

    @property
    def motion_s(self) -> float:
        return sum(r.motion.outcome.motion_s for r in self.rows if r.motion is not None)


def solve_task(
    inputs: OnlineInputs, init: PartialGraph, goal: PartialGraph, planners: list[str], cond: str
) -> tuple[list[TaskPlan], TaskPlan, int]:
    """Every planner under ``cond`` (one shared query), then the timed auto/any plan (which
    builds its own query, so that SG includes it) and its ``# paths``."""
    query = make_query(init, goal)
    plans = [solve(inputs.graphs, init, goal, p, cond, query) for p in planners]
    timed_plan = solve(inputs.graphs, init, goal, "auto", None)
    return plans, timed_plan, count_paths(inputs.graphs["auto"], query)


def footprint_radius(vertices: np.ndarray | None) -> float:
    """A disc that holds the object's footprint in any yaw, plus 3 cm for the fingers, metres."""
    if vertices is None or not len(vertices):
        return 0.1
    xy = np.asarray(vertices)[:, :2]
    return float(np.linalg.norm(xy - xy.mean(axis=0), axis=1).max()) + 0.03


def task_boxes(
    cfg: Config,
    inputs: OnlineInputs,
    cond: str,
    i: int,
    gi: PartialGraph,
    gg: PartialGraph,
    radius: float,
) -> tuple[Obstacle, ...]:
    """Task i's ``queries.n_obstacles`` random boxes, from their own stream (seed, task)."""
    assert cfg.robot is not None and cfg.object is not None
    gen = rng(cfg, "queries-boxes", cfg.robot.name, cfg.object.name, cond, i)
    t = inputs.table
    keep = [(np.array([g.pose.x, g.pose.y]), radius) for g in (gi, gg)]
    return tuple(
        random_boxes(
            gen,
            (t.center_xy_m[0], t.center_xy_m[1]),
            (t.size_xy_m[0], t.size_xy_m[1]),
            t.height_m,
            cfg.queries.n_obstacles,
            keep,
        )
    )


def in_cell(
    inputs: OnlineInputs, boxes: tuple[Obstacle, ...], parts: list[tuple[np.ndarray, np.ndarray]]
) -> OnlineInputs:
    """The inputs with the robot in a cell of the scene's obstacles plus ``boxes``."""
    robot = inputs.robot.in_scene(None, inputs.robot.obstacles + boxes)
    robot.add_object(inputs.obj.name, parts)
    return replace(inputs, robot=robot)


def stratum_of(
    inputs: OnlineInputs, init: PartialGraph, goal: PartialGraph, cond: str
) -> int | None:
    """The fewest regrasps + hand-overs of the auto planner under ``cond`` (None: none)."""
    r = solve(inputs.graphs, init, goal, "auto", cond).result
    return int(r.n_regrasp + r.n_handover) if r.success else None


def compute(
    cfg: Config,
    inputs: OnlineInputs,
    index: GripIndex | None,
    mesh: tuple[np.ndarray, np.ndarray] | None,
    parts: list[tuple[np.ndarray, np.ndarray]] | None = None,
    conditions: list[str] | None = None,
    bar: bool = True,
) -> list[TaskOutcome]:
    """``scale.n_queries`` tasks per condition of ``queries.conditions``: sampled, solved by
    every planner, and each plan's motion planned and validated (``index``: the offline grips'
    configurations, ``mesh``: the object mesh's vertices (n, 3) metres and faces (f, 3), for
    the validator; both None when ``queries.motion`` is off).

    ``conditions``: only the tasks of these conditions (default all), exactly as in a run of
    all: each condition draws its tasks from its own stream, and a task's motion seed and boxes
    follow its place among all tasks, so conditions can run in separate processes
    (:func:`compute_parallel`). ``bar``: a progress bar over the tasks (if ``progress``).

    With ``queries.scene=random`` and ``queries.n_obstacles`` = K each task also gets K seeded
    boxes on the table, clear of its initial and goal footprints (the same tasks as K = 0: the
    boxes have their own random stream), and is planned in that cell: G_i and G_g again, the
    offline grips checked on the found paths, motion and validation with the boxes (``parts``:
    the object's convex parts, to register it in each task's cell)."""
    assert cfg.robot is not None and cfg.object is not None
    margin, tries = cfg.poses.table_margin_m, cfg.queries.max_tries
    radius = footprint_radius(mesh[0] if mesh is not None else None)
    planners = list(cfg.queries.planners)
    jobs = [(c, j) for c in cfg.queries.conditions for j in range(cfg.scale.n_queries)]
    chosen = [(i, c) for i, (c, _) in enumerate(jobs) if conditions is None or c in conditions]
    gens = {c: rng(cfg, "queries", cfg.robot.name, cfg.object.name, c) for c in CONDITIONS}
    desc = f"queries {cfg.robot.name}/{cfg.object.name}"
    outcomes = []
    for i, cond in progress(chosen, desc, enabled=show_progress(cfg) and bar, unit="tasks"):
        start, goal_arms = CONDITIONS[cond]
        gi, ti = sample_feasible(gens[cond], inputs, margin, tries, start)
        gg, tg = sample_feasible(gens[cond], inputs, margin, tries, goal_arms)
        task_inputs, boxes = inputs, ()
        if cfg.queries.n_obstacles > 0:
            boxes = task_boxes(cfg, inputs, cond, i, gi, gg, radius)
            task_inputs = in_cell(inputs, boxes, parts or [])
        # the planner is given the two poses: G_i and G_g again, in one batched call (timed)
        gi, gg = partial_graphs(task_inputs.robot, inputs.obj, [gi.pose, gg.pose], inputs.params)
        plans, timed_plan, n_paths = solve_task(task_inputs, gi, gg, planners, cond)
        rows = []
        for k, tp in enumerate(plans):
            motion = None
            if index is not None and mesh is not None and tp.success:
                motion = plan_task_motion(
                    task_inputs.robot,
                    inputs.obj,
                    inputs.graphs[graph_key(tp.planner, cond)],
                    index,
                    gi,
                    gg,
                    tp.result,
                    cfg.motion,
                    mesh[0],
                    seed=cfg.seed * 100_003 + i * 7 + k,
                    condition=cond,
                    object_faces=mesh[1],
                )
            rows.append(Row(tp, motion))
        stratum = stratum_of(inputs, gi, gg, cond)
        outcomes.append(
            TaskOutcome(cond, gi, gg, ti, tg, rows, timed_plan, n_paths, stratum, boxes)
        )
    return outcomes


_LOADED: dict[str, tuple[Any, ...]] = {}  # a worker's inputs, for its next condition


def _worker_inputs(cfg: Config) -> tuple[Any, ...]:
    """A worker's (inputs, grip index, mesh, parts) for ``cfg``, loaded once per process (the
    last pair only, so that a pool reused across pairs holds one pair's graphs)."""
    key = fingerprint(asdict(cfg))
    if key not in _LOADED:
        _LOADED.clear()
        _LOADED[key] = _load(cfg)
    return _LOADED[key]


def _load(cfg: Config) -> tuple[Any, ...]:
    """(inputs, grip index, mesh (vertices, faces), convex parts) of the stage; the last three
    None when ``queries.motion`` is off."""
    assert cfg.object is not None
    inputs = load_online(cfg)
    if not cfg.queries.motion:
        return inputs, None, None, None
    outputs = load_mesh_outputs(cfg, cfg.object.name)
    m = outputs.mesh
    mesh = (np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64))
    return inputs, grip_index(cfg, inputs), mesh, outputs.parts


def condition_chunk(lo: int, hi: int, seed: int, cfg: Config) -> list[TaskOutcome]:
    """A worker of :func:`compute_parallel` (``seed`` unused): the tasks of conditions
    ``lo:hi`` of ``queries.conditions``."""
    inputs, index, mesh, parts = _worker_inputs(cfg)
    conds = list(cfg.queries.conditions)[lo:hi]
    return compute(cfg, inputs, index, mesh, parts, conditions=conds, bar=False)


def compute_parallel(cfg: Config, n_jobs: int) -> list[TaskOutcome]:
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


def tasks_frame(outcomes: list[TaskOutcome]) -> pl.DataFrame:
    rows: dict[str, list[Any]] = {c: [] for c in schemas.TASKS.columns}
    for i, o in enumerate(outcomes):
        rows["task_id"].append(i)
        rows["condition"].append(o.condition)
        rows["stratum"].append(o.stratum)
        rows["n_obstacles"].append(len(o.boxes))
        rows["obstacles"].append(boxes_json(o.boxes))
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


def results_frame(outcomes: list[TaskOutcome]) -> pl.DataFrame:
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


def trajectories_frame(outcomes: list[TaskOutcome]) -> pl.DataFrame:
    frames = []
    for i, o in enumerate(outcomes):
        for row in o.rows:
            if row.motion is not None and row.motion.success:
                motion = row.motion.outcome.motion
                assert motion is not None and motion.trajectory is not None
                frames.append(trajectory_frame(motion.trajectory, i, row.plan.planner, o.condition))
    if not frames:
        return pl.DataFrame(schema=schemas.TRAJECTORIES.columns)
    return pl.concat(frames)


def plans_frame(
    outcomes: list[TaskOutcome], pose_T: np.ndarray, handover_T: np.ndarray
) -> pl.DataFrame:
    """The steps of every validated row; pose_T, handover_T: the graph's table and hand-over
    poses (:class:`OnlineInputs`)."""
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


def timings_frame(outcomes: list[TaskOutcome]) -> pl.DataFrame:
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


def check_scene_mode(cfg: Config) -> None:
    """``queries.scene`` is fixed (no random boxes) or random with K >= 1 boxes per task."""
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


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    check_scene_mode(cfg)
    if cfg.compute.query_jobs < 1:
        raise ConfigError(
            f"compute.query_jobs={cfg.compute.query_jobs}: give the number of processes for "
            "the conditions, 1 (one after another, clean timings) up to 4"
        )
    robot, obj = cfg.robot.name, cfg.object.name
    assert cfg.gripper is not None
    n_jobs = min(cfg.compute.query_jobs, len(cfg.queries.conditions))
    if cfg.compute.backend == "sequential":
        n_jobs = 1
    if n_jobs == 1:
        inputs, index, mesh, parts = _load(cfg)
        pose_T, handover_T, arms = inputs.pose_T, inputs.handover_T, inputs.robot
    else:  # the workers load the graphs; this process reads the small tables only
        arms = load_robot(cfg.robot, cfg.gripper)  # fail early on a bad robot description
        pose_T = catalog.read(cfg, "poses")["world_T_obj"].to_numpy().reshape(-1, 4, 4)
        handover_T = catalog.read(cfg, "handover_poses")["world_T_obj"].to_numpy()
        handover_T = handover_T.reshape(-1, 4, 4)
    dof = sum(arms.arm(a).dof for a in arms.arm_names)
    with timed(
        cfg, "queries", robot, obj, gripper=cfg.gripper.name, dof=dof, processes=n_jobs
    ) as info:
        if n_jobs == 1:
            outcomes = compute(cfg, inputs, index, mesh, parts)
        else:
            outcomes = compute_parallel(cfg, n_jobs)
        results = results_frame(outcomes)
        timings = timings_frame(outcomes)
        meta = {"robot": robot, "object": obj, "seed": cfg.seed, "n_queries": cfg.scale.n_queries}
        with io.OutputSet() as o:
            o.table(tasks_frame(outcomes), "tasks", catalog.path(cfg, "tasks"), meta)
            o.table(results, "results", catalog.path(cfg, "results"), meta)
            plans = plans_frame(outcomes, pose_T, handover_T)
            o.table(plans, "plans", catalog.path(cfg, "plans"), meta)
            o.table(
                trajectories_frame(outcomes),
                "trajectories",
                catalog.path(cfg, "trajectories"),
                meta,
            )
            o.table(timings, "online_timings", catalog.path(cfg, "online_timings"), meta)
        rates = success_rates(results)
        median = float(timings["online_s"].median() or 0.0) if timings.height else 0.0
        motions = [r.motion for o in outcomes for r in o.rows if r.motion is not None]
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
    infeasible = sum(
        1
        for o in outcomes
        if not any(o.init.count(a) for a in CONDITIONS[o.condition][0])
        or not any(o.goal.count(a) for a in CONDITIONS[o.condition][1])
    )
    if infeasible:
        log.warning(
            "queries %s/%s: %d of %d task(s) have no feasible grasp of the condition's arm at the "
            "initial or goal pose after %d tries: the table may be out of that arm's reach",
            robot,
            obj,
            infeasible,
            len(outcomes),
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
    """Validated success rate per planner over the tasks of its applicable conditions."""
    df = results.filter(pl.col("failure").is_null() | (pl.col("failure") != NOT_APPLICABLE))
    agg = df.group_by("planner").agg(pl.col("success").mean()).sort("planner")
    return {str(p): float(s) for p, s in agg.iter_rows()}
