"""Solving one task (pure): the paper's online phase, the one body of the ``queries`` stage and
the ``plan`` tool.

:func:`solve` takes a :class:`~pipeline.online.tasks.Task`, the robot x object's
:class:`~pipeline.online.cell.Cell` and the search graphs of every planner, and:

1. puts the robot in the task's cell (the task's boxes, :func:`~pipeline.online.cell.in_cell`);
2. computes G_i and G_g in one batched call (:func:`~pipeline.regrasp.task_graphs.partial_graphs`:
   Table I's IK,CD times);
3. searches every planner's graph under the task's condition from one shared query
   (:func:`~pipeline.online.search.search_task`), then the auto planner with any arms (which
   builds its own query, so that SG includes it: the plan Table I times) and its ``# paths``;
4. with :class:`MotionInputs`, plans and validates each found plan's motion
   (:func:`~pipeline.motion.replanning.plan_task_motion`: the paper's Alg. 1 removes a blocked
   transition and searches again; the scene's obstacles are checked on the way); without, and
   given the offline grips, checks the plans' grips against the cell's obstacles
   (:func:`~pipeline.motion.replanning.search_in_scene`);
5. the task's stratum (:func:`~pipeline.online.tasks.stratum`).

The planners' motions share the task's seed and one
:class:`~pipeline.motion.planner.MotionMemo`: a segment's motion is seeded by its content, so a
segment two planners' plans (or two of Alg. 1's replans) have in common is planned once, and a
trajectory validated once. A :class:`Row` is one planner's answer: a success only with a
validated trajectory when its motion was planned.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

from pipeline.motion.params import MotionParams
from pipeline.motion.planner import MotionMemo
from pipeline.motion.replanning import GripIndex, TaskMotion, plan_task_motion, search_in_scene
from pipeline.online.cell import Cell, in_cell
from pipeline.online.search import TaskPlan, count_paths, plan_graph, search_task
from pipeline.online.tasks import Task, stratum
from pipeline.regrasp.search import PlanResult
from pipeline.regrasp.search_graph import SearchGraph
from pipeline.regrasp.super_graph import FloatArray, IntArray
from pipeline.regrasp.task_graphs import PartialGraph, make_query, partial_graphs
from pipeline.robot.obstacles import Obstacle


@dataclass(frozen=True)
class MotionInputs:
    """What motion planning and validation need besides the cell: the offline grips'
    configurations, the motion parameters and the object's mesh (vertices (k, 3) m, faces
    (f, 3)) for the validator."""

    index: GripIndex
    params: MotionParams
    vertices: FloatArray
    faces: IntArray


@dataclass
class Row:
    """One planner on one task: the graph plan and, when planned, its motion; ``blocked``: the
    offline graph edges the scene removed (the grips check without motion), else None."""

    plan: TaskPlan
    motion: TaskMotion | None = None
    blocked: int | None = None

    @property
    def success(self) -> bool:
        """A validated trajectory (or, when no motion was planned, the graph plan)."""
        if not self.plan.success:
            return False
        return self.motion is None or self.motion.success

    def final(self) -> PlanResult:
        """The plan result that was executed: after Alg. 1's replans when it succeeded."""
        if self.motion is not None and self.motion.outcome.success:
            return self.motion.outcome.plan
        return self.plan.result

    def failure(self) -> str | None:
        """Why this row is no success, in one line (None: a success)."""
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
class Solved:
    """A solved task: G_i and G_g (in the task's cell), each planner's row, the timed auto plan
    with any arms (Table I's online timings), its ``# paths`` and the task's stratum."""

    task: Task
    init: PartialGraph
    goal: PartialGraph
    rows: list[Row]
    timed_plan: TaskPlan
    n_paths: int | None  # None: the search's costs are not counts (search.cost=time)
    stratum: int | None

    @property
    def condition(self) -> str | None:
        """The task's condition (None: any arms)."""
        return self.task.condition

    @property
    def boxes(self) -> tuple[Obstacle, ...]:
        """The task's boxes (world frame)."""
        return self.task.boxes

    @property
    def motion_s(self) -> float:
        """Wall seconds of motion planning over the rows."""
        return sum(r.motion.outcome.motion_s for r in self.rows if r.motion is not None)


def solve(
    task: Task,
    cell: Cell,
    graphs: Mapping[str, SearchGraph],
    planners: Sequence[str],
    motion: MotionInputs | None = None,
    seed: int = 0,
    index: GripIndex | None = None,
) -> Solved:
    """``task`` solved by every planner of ``planners`` (module docstring). ``index``: the
    offline grips, to check the plans' grips against the cell's obstacles when ``motion`` is
    None (the plan tool; ignored without obstacles)."""
    here = in_cell(cell, task.boxes) if task.boxes else cell
    gi, gg = partial_graphs(here.robot, cell.obj, [task.init, task.goal], cell.params)
    query = make_query(gi, gg)
    plans = [search_task(graphs, gi, gg, p, task.condition, query) for p in planners]
    timed_plan = search_task(graphs, gi, gg, "auto", None)
    n_paths = count_paths(graphs["auto"], query)
    rows, memo = [], MotionMemo()
    for tp in plans:
        if not tp.success:
            rows.append(Row(tp))
        elif motion is not None:
            rows.append(Row(tp, task_motion(here, graphs, gi, gg, tp, motion, seed, memo)))
        elif index is not None and here.robot.obstacles:
            rows.append(scene_checked(here, graphs, gi, gg, tp, index))
        else:
            rows.append(Row(tp))
    auto = search_task(graphs, gi, gg, "auto", task.condition)
    return Solved(task, gi, gg, rows, timed_plan, n_paths, stratum(auto.result))


def task_motion(
    cell: Cell,
    graphs: Mapping[str, SearchGraph],
    gi: PartialGraph,
    gg: PartialGraph,
    tp: TaskPlan,
    motion: MotionInputs,
    seed: int,
    memo: MotionMemo | None = None,
) -> TaskMotion:
    """Alg. 1 and the validator on a found plan, in the task's cell (``memo``: the task's
    segments and trajectories so far)."""
    return plan_task_motion(
        cell.robot,
        cell.obj,
        graphs[plan_graph(tp)],
        motion.index,
        gi,
        gg,
        tp.result,
        motion.params,
        motion.vertices,
        seed=seed,
        condition=tp.condition,
        object_faces=motion.faces,
        memo=memo,
    )


def scene_checked(
    cell: Cell,
    graphs: Mapping[str, SearchGraph],
    gi: PartialGraph,
    gg: PartialGraph,
    tp: TaskPlan,
    index: GripIndex,
) -> Row:
    """A found plan whose grips were checked against the cell's obstacles, searched again
    without the blocked ones (no motion)."""
    res, removed = search_in_scene(
        cell.robot, cell.obj, graphs[plan_graph(tp)], index, gi, gg, tp.result, tp.condition
    )
    reason = "" if res.success else f"every plan's grips hit the scene ({res.failure})"
    return Row(replace(tp, result=res, reason=reason), blocked=removed)
