"""Motion for a searched plan (pure): key configurations of its grips, Alg. 1, validation.

The grips a plan visits come from three places: the online partial graphs at the initial and
goal poses, ``ikcd`` (table poses) and ``handover_grasps`` (hand-over poses). :class:`GripIndex`
looks their configurations up by (place, grasp) with sorted keys and ``searchsorted``, so the
hand-over table's million rows need no Python dictionary.
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from pipeline.motion.planner import MotionMemo, MotionParams, MotionResult, plan_motion
from pipeline.motion.segments import Grip, key_steps
from pipeline.motion.validator.verdict import Validation, validate
from pipeline.regrasp import search
from pipeline.regrasp.blacklist import Blacklist, Transition, grip_edges
from pipeline.regrasp.kinds import ARM_NAMES, NodeKind
from pipeline.regrasp.search import PlanResult, SearchGraph
from pipeline.regrasp.task_graphs import ObjectGrasps, PartialGraph, make_query, rest_failure
from pipeline.robot.robot import Robot

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ArmGrips:
    """Feasible grips of one arm: sorted keys ``place * n_grasps + grasp`` and their q rows."""

    keys: np.ndarray  # (n,) int64, sorted
    q_grasp: np.ndarray  # (n, dof) rad
    q_pregrasp: np.ndarray
    q_lift: np.ndarray | None  # None at hand-over poses

    @staticmethod
    def build(
        place: np.ndarray,
        grasp: np.ndarray,
        n_grasps: int,
        q_grasp: np.ndarray,
        q_pregrasp: np.ndarray,
        q_lift: np.ndarray | None,
    ) -> ArmGrips:
        """The grips of rows (place, grasp ids (n,), q (n, dof) rad), sorted by key; ``q_lift``
        None at hand-over poses."""
        keys = place.astype(np.int64) * n_grasps + grasp.astype(np.int64)
        order = np.argsort(keys, kind="stable")
        lift = None if q_lift is None else q_lift[order]
        return ArmGrips(keys[order], q_grasp[order], q_pregrasp[order], lift)

    def row(self, place: int, grasp: int, n_grasps: int) -> int:
        """Row of the grip (place, grasp); KeyError if it is not feasible."""
        key = place * n_grasps + grasp
        i = int(np.searchsorted(self.keys, key))
        if i >= len(self.keys) or self.keys[i] != key:
            raise KeyError(f"no feasible grip at place {place} with grasp {grasp}")
        return i


@dataclass(frozen=True)
class GripIndex:
    """Every offline grip's configurations, per arm name, at table and hand-over poses."""

    table: dict[str, ArmGrips]
    handover: dict[str, ArmGrips]
    pose_T: np.ndarray  # (n_poses, 4, 4) world_T_obj of table poses
    handover_T: np.ndarray  # (n_handover, 4, 4)


def grip_lookup(
    index: GripIndex, obj: ObjectGrasps, init: PartialGraph, goal: PartialGraph
) -> Callable[[str, int, str, int, int], Grip]:
    """``grip_of(arm, grasp_id, at, pose_id, handover_id) -> Grip`` for :func:`key_steps`."""
    k = len(obj.jaw_m)

    def partial(g: PartialGraph, arm: str, grasp: int) -> Grip:
        code = 0 if arm == "right" else 1
        hit = np.flatnonzero((g.arm == code) & (g.grasp == grasp))
        if len(hit) == 0 or g.q_pregrasp is None or g.q_lift is None:
            raise KeyError(f"grasp {grasp} of the {arm} arm is not in the partial graph")
        i = int(hit[0])
        return _grip(arm, grasp, g.world_T_obj, g.q[i], g.q_pregrasp[i], g.q_lift[i])

    def _grip(
        arm: str,
        grasp: int,
        world_T_obj: np.ndarray,
        qg: np.ndarray,
        qp: np.ndarray,
        ql: np.ndarray | None,
    ) -> Grip:
        return Grip(
            arm,
            grasp,
            world_T_obj,
            obj.obj_T_grasp[grasp],
            float(obj.jaw_m[grasp]),
            float(obj.open_jaw_m[grasp]),
            qg,
            qp,
            ql,
        )

    def grip_of(arm: str, grasp: int, at: str, pose_id: int, handover_id: int) -> Grip:
        if at == "initial":
            return partial(init, arm, grasp)
        if at == "goal":
            return partial(goal, arm, grasp)
        if at == "table":
            a = index.table[arm]
            i = a.row(pose_id, grasp, k)
            assert a.q_lift is not None
            return _grip(
                arm, grasp, index.pose_T[pose_id], a.q_grasp[i], a.q_pregrasp[i], a.q_lift[i]
            )
        a = index.handover[arm]
        i = a.row(handover_id, grasp, k)
        return _grip(arm, grasp, index.handover_T[handover_id], a.q_grasp[i], a.q_pregrasp[i], None)

    return grip_of


@dataclass
class TaskMotion:
    """One task's motion: the Alg. 1 outcome and the validation of its trajectory (None when
    no trajectory was planned)."""

    outcome: ReplanOutcome
    validation: Validation | None

    @property
    def success(self) -> bool:
        """Whether the motion was planned and its trajectory passed validation."""
        return self.outcome.success and self.validation is not None and self.validation.ok


def plan_task_motion(
    robot: Robot,
    obj: ObjectGrasps,
    graph: SearchGraph,
    index: GripIndex,
    init: PartialGraph,
    goal: PartialGraph,
    first: PlanResult,
    params: MotionParams,
    object_vertices: np.ndarray,
    seed: int,
    condition: str | None = None,
    object_faces: np.ndarray | None = None,
    memo: MotionMemo | None = None,
) -> TaskMotion:
    """Alg. 1 on a plan searched in ``graph`` under ``condition`` (None: any arms), then the
    independent validator (object_vertices (k, 3) m and object_faces (f, 3): the object's mesh).
    Replans search the same graph under the same condition, with every
    transition blacklisted so far in this task.

    A task whose object touches the robot at rest (:func:`rest_failure`) fails at once, as
    ``start_in_collision`` (at the initial pose) or ``goal_in_collision`` (at the goal pose):
    every plan starts and ends at rest, so no replan could help.

    ``memo``: the task's segments planned and trajectories validated so far, by any planner
    (:class:`~pipeline.motion.planner.MotionMemo`): the same results, planned once."""
    failure = rest_failure(robot, obj.name, init.world_T_obj, goal.world_T_obj)
    if failure is not None:
        log.warning("task motion: %s (the object touches the robot at rest)", failure)
        return TaskMotion(ReplanOutcome(False, first, None, 0, [], {}, failure, 0.0), None)
    query = make_query(init, goal)
    grip_of = grip_lookup(index, obj, init, goal)
    blacklist = [Blacklist()]

    clear: set[int] = set()  # grip nodes already checked against the scene

    def motion_of(result: PlanResult):  # noqa: ANN202 - MotionResult
        if robot.obstacles:
            blocked = scene_blocked(robot, obj.name, graph, result.nodes, grip_of, clear)
            if blocked:
                return MotionResult(
                    False, None, [], blocked_by=blocked, cause="scene: a grip hits an obstacle"
                )
        try:
            steps = key_steps(result.steps, grip_of)
            return plan_motion(robot, obj.name, steps, params, seed=seed, memo=memo)
        except ValueError as e:  # a plan the motion layer cannot expand: this task fails, loudly
            log.warning("task motion: %s; plan: %s", e, [st.describe() for st in result.steps])
            return MotionResult(False, None, [], cause=f"unexpandable plan ({e})")

    def replan(block: Transition) -> PlanResult | None:
        blacklist[0] = blacklist[0].add(block)
        res = search.replan(graph, query, blacklist[0], condition)
        return res if res.success else None

    outcome = plan_with_replanning(first, motion_of, replan, params.max_replans)
    validation = None
    done = outcome.motion.keys if outcome.motion is not None else ()
    if memo is not None and outcome.success and done in memo.validations:
        validation = memo.validations[done]  # the same trajectory, validated already
    elif outcome.success and outcome.motion is not None and outcome.motion.trajectory is not None:
        validation = validate(
            robot,
            obj.name,
            outcome.motion.trajectory,
            {arm: obj.obj_T_grasp for arm in robot.arm_names},
            object_vertices,
            obj.table_T_obj,
            init.world_T_obj,
            goal.world_T_obj,
            motion=params,
            object_faces=object_faces,
        )
        if memo is not None and done:
            memo.validations[done] = validation
    return TaskMotion(outcome, validation)


def scene_blocked(
    robot: Robot,
    obj: str,
    graph: SearchGraph,
    nodes: np.ndarray,
    grip_of: Callable[[str, int, str, int, int], Grip],
    clear: set[int],
) -> Transition:
    """The offline grips of a path that the scene's obstacles block, as a Transition that
    removes them (empty: all clear). Checked lazily, only the grips a found path visits, and,
    where one of them is blocked, the same arm's other grips at that pose: an obstacle that
    blocks one grip there often blocks its neighbours, and one batch for all of them costs less
    than a replan for each (on nextage x ttube with 10 boxes, auto spent its 20 replans on one
    pose's grips, one or two a replan). A grip's check (:func:`_scene_ok`) is the same whether
    it is visited or a neighbour, so the grips removed are those the lazy check would remove
    one replan at a time. The start and goal grips come from G_i and G_g, computed in the scene
    already. ``clear`` collects the grips that passed, so a replan does not check them again."""
    g = graph.graph
    info = g.node_info(nodes)
    todo = [
        int(n)
        for k, n in enumerate(np.asarray(nodes).tolist())
        if n < g.hub0 and n not in clear and info["kind"][k] in (NodeKind.GRIP, NodeKind.HGRIP)
    ]
    if not todo:
        return Transition()
    ok = _scene_ok(robot, obj, graph, todo, grip_of)
    bad = [n for n, good in zip(todo, ok, strict=True) if not good]
    clear.update(n for n, good in zip(todo, ok, strict=True) if good)
    if bad:
        near = [n for n in _same_pose(graph, bad).tolist() if n not in clear and n not in bad]
        ok = _scene_ok(robot, obj, graph, near, grip_of)
        bad += [n for n, good in zip(near, ok, strict=True) if not good]
        clear.update(n for n, good in zip(near, ok, strict=True) if good)
    return Transition(removed=grip_edges(graph, np.asarray(sorted(bad)))) if bad else Transition()


def _same_pose(graph: SearchGraph, nodes: list[int]) -> np.ndarray:
    """Every grip node of the offline graph with the arm and pose (table or hand-over) of one
    of ``nodes``, sorted."""
    g = graph.graph
    info = g.node_info(np.asarray(nodes, dtype=np.int64))
    kind, arm = g.node_kind[: g.hub0], g.node_arm[: g.hub0]
    out = []
    groups = zip(
        info["kind"].tolist(),
        info["arm"].tolist(),
        info["pose"].tolist(),
        info["handover"].tolist(),
        strict=True,
    )
    for k, a, pose, handover in sorted(set(groups)):
        where = (
            g.node_pose[: g.hub0] == pose
            if k == NodeKind.GRIP
            else g.node_handover[: g.hub0] == handover
        )
        out.append(np.flatnonzero((kind == k) & (arm == a) & where))
    return np.unique(np.concatenate(out)) if out else np.zeros(0, dtype=np.int64)


def _scene_ok(
    robot: Robot,
    obj: str,
    graph: SearchGraph,
    nodes: list[int],
    grip_of: Callable[[str, int, str, int, int], Grip],
) -> np.ndarray:
    """(k,) bool: whether each grip node clears the scene's obstacles, in batched calls (two
    per arm): its stored pre-grasp and grasp configurations with the object resting at its
    pose, and its lift (at a hand-over pose: its grasp) holding it."""
    ok = np.ones(len(nodes), dtype=bool)
    if not nodes:
        return ok
    info = graph.graph.node_info(np.asarray(nodes, dtype=np.int64))
    grips = []
    for k in range(len(nodes)):
        arm = ARM_NAMES[int(info["arm"][k])]
        table = int(info["kind"][k]) == NodeKind.GRIP
        pose, handover = (int(info["pose"][k]), -1) if table else (-1, int(info["handover"][k]))
        at = "table" if table else "handover"
        grips.append((arm, grip_of(arm, int(info["grasp"][k]), at, pose, handover)))
    cats = ("table_collision", "object_collision")
    for arm in robot.arm_names:  # per arm: one call at rest, one holding (<= 4 calls in all)
        mine = [i for i, (a, _) in enumerate(grips) if a == arm]
        if not mine:
            continue
        gs = [grips[i][1] for i in mine]
        # resting: the pre-grasp (open) and the grasp (closed), the object at the grip's pose
        q = np.stack([q for gr in gs for q in (gr.q_pregrasp, gr.q_grasp)])
        jaw = np.array([w for gr in gs for w in (gr.open_jaw_m, gr.jaw_m)])
        T = np.stack([gr.world_T_obj for gr in gs for _ in range(2)])
        st = robot.check(robot.full_q({arm: q}), {arm: jaw}, obj, T, categories=cats)
        ok[mine] &= (st == "ok").reshape(-1, 2).all(axis=1)
        # holding: the lift at a table pose, the grasp itself at a hand-over pose
        qh = np.stack([gr.q_lift if gr.q_lift is not None else gr.q_grasp for gr in gs])
        jh = np.array([gr.jaw_m for gr in gs])
        tcp_T_obj = np.linalg.inv(np.stack([gr.obj_T_grasp for gr in gs]))
        st = robot.check(
            robot.full_q({arm: qh}),
            {arm: jh},
            obj,
            held_by=arm,
            tcp_T_obj=tcp_T_obj,
            categories=cats,
        )
        ok[mine] &= st == "ok"
    return ok


def search_in_scene(
    robot: Robot,
    obj: ObjectGrasps,
    graph: SearchGraph,
    index: GripIndex,
    init: PartialGraph,
    goal: PartialGraph,
    first: PlanResult,
    condition: str | None = None,
    max_rounds: int = 100,
) -> tuple[PlanResult, int]:
    """The fewest-regrasp plan whose offline grips clear the scene's obstacles: check the found
    path's grips (:func:`scene_blocked`), remove the blocked ones, search again. Returns the
    plan (or the failed search) and how many grips were removed."""
    if not robot.obstacles or not first.success:
        return first, 0
    query = make_query(init, goal)
    grip_of = grip_lookup(index, obj, init, goal)
    clear: set[int] = set()
    bl, res, removed = Blacklist(), first, 0
    for _ in range(max_rounds):
        blocked = scene_blocked(robot, obj.name, graph, res.nodes, grip_of, clear)
        if not blocked:
            return res, removed
        removed += len({e for e in blocked.removed})
        bl = bl.add(blocked)
        res = search.replan(graph, query, bl, condition)
        if not res.success:
            return res, removed
    return replace(res, success=False, failure="max_rounds"), removed


@dataclass
class ReplanOutcome:
    """Alg. 1's result: the plan whose motion was found (or why none), replans and blacklisted
    transitions by cause. failure: 'no_path' (the search found no other path), 'unblockable'
    (a blocked segment had no transition to blacklist), 'max_replans', 'start_in_collision' /
    'goal_in_collision' (the object touches the robot at rest; nothing was planned)."""

    success: bool
    plan: Any
    motion: MotionResult | None
    n_replans: int
    blocked: list[tuple[Transition, str, str]]  # (transition, segment kind, cause)
    causes: dict[str, int]
    failure: str | None
    motion_s: float


def plan_with_replanning(
    plan: Any,
    motion_of: Callable[[Any], MotionResult],
    replan: Callable[[Transition], Any | None],
    max_replans: int = 20,
) -> ReplanOutcome:
    """The paper's Alg. 1: plan motion for ``plan``; while blocked, blacklist the failed
    transition and search again.

    motion_of(plan) -> MotionResult (e.g. ``plan_motion`` on ``key_steps(plan.steps, ...)``);
    replan(transition) -> the next plan, or None if no path remains -- with
    :func:`pipeline.regrasp.search.replan` the caller keeps the query's blacklist::

        bl = [Blacklist()]
        def replan_fn(transition):
            bl[0] = bl[0].add(transition)
            res = search.replan(search_graph, query, bl[0], condition)
            return res if res.success else None
    """
    blocked: list[tuple[Transition, str, str]] = []
    causes: Counter[str] = Counter()
    total = 0.0
    n = 0
    while True:
        res = motion_of(plan)
        total += res.time_s
        if res.success:
            return ReplanOutcome(True, plan, res, n, blocked, dict(causes), None, total)
        kind = res.segments[res.blocked].kind if res.blocked >= 0 else "-"
        cause = res.cause or "unknown"
        blocked.append((res.blocked_by, kind, cause))
        causes[cause] += 1
        if not res.blocked_by:
            return ReplanOutcome(False, plan, res, n, blocked, dict(causes), "unblockable", total)
        if n >= max_replans:
            return ReplanOutcome(False, plan, res, n, blocked, dict(causes), "max_replans", total)
        nxt = replan(res.blocked_by)
        n += 1
        if nxt is None:
            return ReplanOutcome(False, plan, res, n, blocked, dict(causes), "no_path", total)
        plan = nxt
