"""A task's search (pure): the planners of Table II from G_i to G_g, why a task has no plan.

:func:`search_task` makes the query of the two partial graphs (the paper's five connections,
:mod:`pipeline.regrasp.search`) and searches the planner's graph under a condition (None: any
arms); :func:`failure_reason` says in one line why there is no plan; :func:`count_paths` is the
paper's ``# paths``; :func:`step_poses` places the object at every step of a plan.

Timing split, as in the paper's Table I (wall seconds): ``ikcd_init_s`` = IK,CD(G_i),
``ikcd_goal_s`` = IK,CD(G_g), ``sg_s`` = SG, the per-query super-graph build (the query's nodes
and edges and writing their costs into the search graph), ``search_s`` = Dijkstra and the path's
expansion into steps; ``online_s`` is their sum.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.sparse.csgraph import dijkstra

from pipeline.regrasp.search import (
    CONDITIONS,
    PlanResult,
    Query,
    condition_arms,
    graph_key,
    plan,
    plan_with,
    query_csr,
)
from pipeline.regrasp.search_graph import LIMIT, SearchGraph
from pipeline.regrasp.steps import Step
from pipeline.regrasp.super_graph import ARM_NAMES, FloatArray, IntArray
from pipeline.regrasp.task_graphs import PartialGraph, make_query
from pipeline.vocab import DISCONNECTED, NO_GOAL_GRASP, NO_START_GRASP, NOT_APPLICABLE


@dataclass(frozen=True)
class TaskPlan:
    """A planned task: the search result, the failure reason in words ('' on success) and the
    online timings (module docstring)."""

    planner: str
    condition: str | None
    result: PlanResult
    reason: str
    timings: dict[str, float]

    @property
    def success(self) -> bool:
        """Whether the search found a plan."""
        return self.result.success

    @property
    def steps(self) -> tuple[Step, ...]:
        """The plan's steps (empty on failure)."""
        return self.result.steps


def search_task(
    graphs: Mapping[str, SearchGraph],
    init: PartialGraph,
    goal: PartialGraph,
    planner: str = "auto",
    condition: str | None = None,
    query: Query | None = None,
) -> TaskPlan:
    """Plan from G_i to G_g with a planner of Table II under a condition (None: any arms).

    ``single`` with no condition tries each arm's graph and keeps the cheaper plan.
    ``query`` may be passed when the same task is solved by several planners.
    """
    if planner not in ("single", "dual", "auto"):
        raise ValueError(f"unknown planner '{planner}'; planners are: single, dual, auto")
    if condition is not None and condition not in CONDITIONS:
        raise ValueError(f"unknown condition '{condition}'; conditions are: {list(CONDITIONS)}")
    t0 = time.perf_counter()
    if query is None:
        query = make_query(init, goal)
    build_s = time.perf_counter() - t0
    if planner == "single" and condition is None:
        results = [plan_with(graphs, "single", c, query) for c in ("ir-gr", "il-gl")]
        ok = [r for r in results if r.success]
        result = min(ok, key=lambda r: r.path_cost) if ok else results[0]
        result = replace(result, timings=_sum_timings(results))
    elif planner == "single" or condition is not None:
        result = plan_with(graphs, planner, condition or "", query)
    else:
        result = plan(graphs[planner], query, None)
    sg_s = build_s + result.timings.get("connect_s", 0.0)
    timings = {
        "ikcd_init_s": init.elapsed_s,
        "ikcd_goal_s": goal.elapsed_s,
        "sg_s": sg_s,
        "search_s": result.timings.get("search_s", 0.0),
    }
    timings["online_s"] = sum(timings.values())
    reason = failure_reason(result, init, goal, planner, condition)
    return TaskPlan(planner, condition, result, reason, timings)


def _sum_timings(results: list[PlanResult]) -> dict[str, float]:
    keys = {k for r in results for k in r.timings}
    return {k: sum(r.timings.get(k, 0.0) for r in results) for k in keys}


def failure_reason(
    result: PlanResult,
    init: PartialGraph,
    goal: PartialGraph,
    planner: str,
    condition: str | None,
) -> str:
    """Why there is no plan, in one line ('' on success)."""
    if result.success:
        return ""
    arms = "either arm"
    if result.failure == NOT_APPLICABLE:
        return (
            f"not_applicable: the {planner} planner uses one arm, condition {condition} needs two"
        )
    if result.failure in (NO_START_GRASP, NO_GOAL_GRASP):
        side = init if result.failure == NO_START_GRASP else goal
        where = "initial" if result.failure == NO_START_GRASP else "goal"
        if condition is not None:
            code = CONDITIONS[condition][0 if where == "initial" else 1][0]
            arms = f"the {ARM_NAMES[code]} arm"
        head = f"{result.failure}: no feasible grasp of {arms} at the {where} pose"
        if not any(side.statuses.values()):
            return (
                f"{head} ({side.pose.describe()}): no grasp's open gripper clears the table in "
                f"placement {side.pose.placement_id}"
            )
        counts = "; ".join(f"{a}: {_counts(c)}" for a, c in side.statuses.items())
        return f"{head} ({side.pose.describe()}); statuses of its table-clear grasps: {counts}"
    if result.failure == DISCONNECTED:
        return (
            f"disconnected: no sequence of regrasps and hand-overs joins the initial grasps "
            f"({init.count(0)} right, {init.count(1)} left) to the goal grasps ({goal.count(0)} "
            f"right, {goal.count(1)} left) in the {planner} graph"
        )
    return str(result.failure)


def _counts(c: dict[str, int]) -> str:
    return ", ".join(f"{v} {k}" for k, v in sorted(c.items(), key=lambda kv: -kv[1])) or "none"


def count_paths(
    search_graph: SearchGraph, query: Query, condition: str | None = None
) -> int | None:
    """Alternatives of equal quality: the (initial grasp, goal grasp) pairs joined by a path with
    the fewest regrasps + hand-overs (the paper's ``# paths`` column, our definition). 0 if none;
    None when the graph's costs are not counts (``search.cost=time``)."""
    graph = search_graph.graph
    if not graph.config.counts:
        return None
    arms = condition_arms(condition, graph)
    if arms is None:
        return 0
    hub0 = graph.hub0
    src = _slots(graph.start_node, query.start_arm, query.start_grasp, arms[0]) - hub0
    dst = _slots(graph.goal_node, query.goal_arm, query.goal_grasp, arms[1]) - hub0
    if not len(src) or not len(dst):
        return 0
    csr = query_csr(search_graph, query)
    best = dijkstra(csr, indices=src, min_only=True, limit=LIMIT)[dst].min()
    if not np.isfinite(best):
        return 0
    count = np.floor(best)
    dist = dijkstra(csr, indices=src, limit=count + 1.0)[:, dst]
    return int(np.sum(np.isfinite(dist) & (np.floor(dist) == count)))


def _slots(
    node_of: Callable[[IntArray, IntArray], IntArray],
    arm: IntArray,
    grasp: IntArray,
    arms: tuple[int, ...],
) -> IntArray:
    """Unique compact slot ids of the (arm, grasp) rows whose arm is in ``arms``."""
    keep = np.isin(arm, arms)
    g = int(grasp.max(initial=0)) + 1
    key = np.unique(arm[keep] * g + grasp[keep])
    return np.asarray(node_of(key // g, key % g), dtype=np.int64)


def step_poses(
    steps: Sequence[Step],
    init_T: FloatArray,
    goal_T: FloatArray,
    pose_T: FloatArray,
    handover_T: FloatArray,
) -> FloatArray:
    """The object pose at each step: (k, 4, 4) from the task poses, the table poses (n, 4, 4)
    (``poses.world_T_obj``) and the hand-over poses (h, 4, 4)."""
    out = np.empty((len(steps), 4, 4))
    for i, s in enumerate(steps):
        if s.at == "initial":
            out[i] = init_T
        elif s.at == "goal":
            out[i] = goal_T
        elif s.at == "table":
            out[i] = pose_T[s.pose_id]
        else:
            out[i] = handover_T[s.handover_id]
    return out


def plan_graph(tp: TaskPlan) -> str:
    """The search graph ``tp`` was found in: the planner's under its condition, and for
    ``single`` with any arms the graph of the arm it uses."""
    if tp.planner == "single" and tp.condition is None:
        return f"single-{ARM_NAMES[tp.result.arms_used[0]]}"
    return graph_key(tp.planner, tp.condition) if tp.condition else tp.planner
