"""Online planning of one task (pure): the partial graphs G_i and G_g, the query, the search.

A task pose is (placement, x, y, yaw) anywhere on the table (:class:`TaskPose`). Online, for the
initial and the goal pose, :func:`partial_graph` runs IK + collision of every grasp that clears
the table in that placement, for both arms, one batched
:func:`~pipeline.feasibility.grips.table_feasibility` call per arm: the paper's partial
regrasp graphs G_i and G_g. :func:`solve` makes the query of the two (the paper's five
connections, :mod:`pipeline.regrasp.search`) and searches the planner's graph.

Timing split, as in the paper's Table I (wall seconds): ``ikcd_init_s`` = IK,CD(G_i),
``ikcd_goal_s`` = IK,CD(G_g), ``sg_s`` = SG, the per-query super-graph build (the query's nodes
and edges and writing their costs into the search graph), ``search_s`` = Dijkstra and the path's
expansion into steps; ``online_s`` is their sum.
"""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.sparse.csgraph import dijkstra

from pipeline.feasibility.grips import KeyPoseParams, rest_status, table_feasibility
from pipeline.geometry.poses import world_T_table_obj
from pipeline.regrasp.search import (
    CONDITIONS,
    PlanResult,
    Query,
    condition_arms,
    plan,
    plan_with,
    query_csr,
)
from pipeline.regrasp.search_graph import LIMIT, SearchGraph
from pipeline.regrasp.steps import Step
from pipeline.regrasp.super_graph import ARM_NAMES, FloatArray, IntArray, arm_codes
from pipeline.robot.collision import OK
from pipeline.robot.robot import Robot
from pipeline.vocab import (
    DISCONNECTED,
    GOAL_IN_COLLISION,
    NO_GOAL_GRASP,
    NO_START_GRASP,
    NOT_APPLICABLE,
    START_IN_COLLISION,
)


@dataclass(frozen=True)
class TaskPose:
    """An object pose on the table: placement id, (x, y) metres (world frame), yaw radians."""

    placement_id: int
    x: float
    y: float
    yaw: float

    def describe(self) -> str:
        xy = f"({self.x:.3f}, {self.y:.3f}) m"
        return f"placement {self.placement_id} at {xy}, yaw {self.yaw:.2f} rad"


@dataclass(frozen=True)
class ObjectGrasps:
    """What online IK needs of an object and the robot's gripper.

    name: the object as registered in the robot (``Robot.add_object``). table_T_obj: (p, 4, 4)
    stable placements; obj_T_grasp: (k, 4, 4) TCP frames; jaw_m, open_jaw_m: (k,) metres;
    accessible: (p, k) bool, the grasp's open gripper clears the table in that placement;
    table_height_m: z of the table top in the world frame.
    """

    name: str
    table_T_obj: FloatArray
    obj_T_grasp: FloatArray
    jaw_m: FloatArray
    open_jaw_m: FloatArray
    accessible: np.ndarray
    table_height_m: float

    @property
    def n_placements(self) -> int:
        return len(self.table_T_obj)

    def world_T_obj(self, pose: TaskPose) -> FloatArray:
        """(4, 4) object pose in the world frame."""
        return world_T_table_obj(
            np.array([pose.x]),
            np.array([pose.y]),
            np.array([pose.yaw]),
            self.table_height_m,
            self.table_T_obj[[pose.placement_id]],
        )[0]


@dataclass(frozen=True)
class PartialGraph:
    """G_i or G_g: the feasible grasps of both arms at one pose.

    arm: (n,) int64 (0 right, 1 left); grasp: (n,) int64; q: (n, dof) float64 rad at the grasp;
    world_T_obj: (4, 4); statuses: per arm name, the count of each status over the accessible
    grasps; elapsed_s: wall time of the IK + collision checks.
    """

    pose: TaskPose
    world_T_obj: FloatArray
    arm: IntArray
    grasp: IntArray
    q: FloatArray
    statuses: dict[str, dict[str, int]] = field(default_factory=dict)
    elapsed_s: float = 0.0
    q_pregrasp: FloatArray | None = None  # (n, dof) rad, for motion planning
    q_lift: FloatArray | None = None  # (n, dof) rad

    def __len__(self) -> int:
        return len(self.arm)

    def count(self, arm: int) -> int:
        return int(np.sum(self.arm == arm))

    def only_arm(self, arm: int) -> PartialGraph:
        """The same partial graph with the other arm's grasps removed."""
        keep = self.arm == arm
        pre = None if self.q_pregrasp is None else self.q_pregrasp[keep]
        lift = None if self.q_lift is None else self.q_lift[keep]
        return replace(
            self,
            arm=self.arm[keep],
            grasp=self.grasp[keep],
            q=self.q[keep],
            q_pregrasp=pre,
            q_lift=lift,
        )


def partial_graph(
    robot: Robot,
    obj: ObjectGrasps,
    pose: TaskPose,
    params: KeyPoseParams,
    arms: Sequence[str] = ARM_NAMES,
) -> PartialGraph:
    """IK + collision of every table-accessible grasp at ``pose``: one batched call per arm."""
    return partial_graphs(robot, obj, [pose], params, arms)[0]


def partial_graphs(
    robot: Robot,
    obj: ObjectGrasps,
    poses: Sequence[TaskPose],
    params: KeyPoseParams,
    arms: Sequence[str] = ARM_NAMES,
) -> list[PartialGraph]:
    """:func:`partial_graph` of several poses (G_i and G_g of a task) in one batched call per
    arm, so that the IK and collision threads share one bigger batch. Every row is computed
    alone, so each graph is the one :func:`partial_graph` gives; the call's wall time is shared
    out as ``elapsed_s`` in proportion to each pose's number of rows."""
    t0 = time.perf_counter()
    world_T = [obj.world_T_obj(p) for p in poses]
    grasps = [np.flatnonzero(obj.accessible[p.placement_id]) for p in poses]
    pose_of = np.repeat(np.arange(len(poses)), [len(g) for g in grasps])
    rows = np.concatenate([np.zeros(0, np.int64), *grasps])
    all_T = np.asarray(world_T).reshape(-1, 4, 4)[pose_of]
    found: list[dict[str, list[np.ndarray]]] = [defaultdict(list) for _ in poses]
    statuses: list[dict[str, dict[str, int]]] = [{} for _ in poses]
    for name in arms:
        res = table_feasibility(
            robot,
            name,
            obj.name,
            all_T,
            obj.obj_T_grasp[rows],
            obj.jaw_m[rows],
            obj.open_jaw_m[rows],
            params,
        )
        for i, got in enumerate(found):
            mine = pose_of == i
            status = res.status[mine]
            ok = status == OK
            got["arm"].append(np.full(int(ok.sum()), arm_codes([name])[0]))
            got["grasp"].append(grasps[i][ok])
            got["q"].append(res.q_grasp[mine][ok])
            got["pre"].append(res.q_pregrasp[mine][ok])
            got["lift"].append(res.q_lift[mine][ok])
            values, counts = np.unique(status, return_counts=True)
            statuses[i][name] = {str(v): int(c) for v, c in zip(values, counts, strict=True)}
    share = (time.perf_counter() - t0) / max(1, len(rows))
    dof = robot.arm(arms[0]).dof if arms else 0
    return [
        PartialGraph(
            pose=pose,
            world_T_obj=world_T[i],
            arm=_cat_int(got["arm"]),
            grasp=_cat_int(got["grasp"]),
            q=_cat_q(got["q"], dof),
            statuses=statuses[i],
            elapsed_s=share * len(grasps[i]),
            q_pregrasp=_cat_q(got["pre"], dof),
            q_lift=_cat_q(got["lift"], dof),
        )
        for i, (pose, got) in enumerate(zip(poses, found, strict=True))
    ]


def rest_failure(robot: Robot, obj: str, init_T: np.ndarray, goal_T: np.ndarray) -> str | None:
    """``start_in_collision`` / ``goal_in_collision`` when the object at the initial / goal pose
    (4, 4) touches the robot at rest (:func:`rest_status`), else None."""
    at_rest = rest_status(robot, obj, np.stack([init_T, goal_T]))
    for status, failure in zip(at_rest, (START_IN_COLLISION, GOAL_IN_COLLISION), strict=True):
        if status != OK:
            return failure
    return None


def _cat_q(parts: list[np.ndarray], dof: int) -> FloatArray:
    return np.concatenate(parts) if parts else np.zeros((0, dof))


def _cat_int(parts: list[np.ndarray]) -> IntArray:
    return np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, np.int64)


def make_query(init: PartialGraph, goal: PartialGraph) -> Query:
    """The search query of two partial graphs (start = G_i, goal = G_g)."""
    return Query(init.arm, init.grasp, goal.arm, goal.grasp, init.q, goal.q)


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
        return self.result.success

    @property
    def steps(self) -> tuple[Step, ...]:
        return self.result.steps


def solve(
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


def count_paths(search_graph: SearchGraph, query: Query, condition: str | None = None) -> int:
    """Alternatives of equal quality: the (initial grasp, goal grasp) pairs joined by a path with
    the fewest regrasps + hand-overs (the paper's ``# paths`` column, our definition). 0 if none.
    """
    graph = search_graph.graph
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
