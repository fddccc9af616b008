"""Tasks of the paper's experiments (pure): random task poses per condition, the rest check,
strata and the random boxes of the clutter runs.

A :class:`Task` is an initial and a goal pose of the object on the table, the condition it is a
task *of* (the paper's Table II: ``ir-gl`` = the right arm has a feasible grasp at the initial
pose and the left arm one at the goal pose; None: any arms) and the task's own obstacles.

:func:`sample_task` draws one from a :class:`numpy.random.Generator`: a pose is a uniformly
random placement, a uniform (x, y) on the table top inset by a margin and a uniform yaw in
[0, 2 pi) (:func:`sample_pose`); it is drawn again (at most ``max_tries`` times) until the
condition's arm has a feasible grasp there and the object clears the robot at rest, which every
plan starts and ends at (:func:`sample_feasible`; the initial pose first, then the goal). The
checks draw nothing, so the stream of poses is the same whichever check rejects a draw.

:func:`task_boxes` adds K random boxes standing on the table (:func:`random_boxes`), clear of
both poses' footprints (:func:`footprint_radius`), from a stream of their own: a task's poses are
the same with and without them. A task's *stratum* (:func:`stratum`) is the fewest regrasps +
hand-overs of the auto planner under its condition (None when G_i and G_g are not connected).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.feasibility.grips import rest_status
from pipeline.online.cell import Cell
from pipeline.regrasp.search import CONDITIONS, PlanResult
from pipeline.regrasp.task_graphs import PartialGraph, TaskPose, partial_graph
from pipeline.robot.collision_scene import TableSpec
from pipeline.robot.obstacles import Obstacle, disc_overlaps, pose
from pipeline.vocab import OK

BOX_SIZE_M = (0.03, 0.08)  # the random boxes' footprint edges
BOX_HEIGHT_M = (0.04, 0.15)
FINGER_ROOM_M = 0.03  # added to an object's footprint disc for the fingers around it


@dataclass(frozen=True)
class Task:
    """One task: the initial and goal pose, the condition (None: any arms), the task's boxes
    (world frame) and how many draws each pose took (0: given, not drawn)."""

    init: TaskPose
    goal: TaskPose
    condition: str | None = None
    boxes: tuple[Obstacle, ...] = ()
    init_tries: int = 0
    goal_tries: int = 0


def table_bounds(table: TableSpec, margin_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) xy corners of the table top inset by ``margin_m``: (2,) each, metres."""
    centre, half = np.asarray(table.center_xy_m), np.asarray(table.size_xy_m) / 2.0 - margin_m
    return centre - half, centre + half


def sample_pose(
    gen: np.random.Generator, n_placements: int, lo: np.ndarray, hi: np.ndarray
) -> TaskPose:
    """A random placement at a uniform (x, y) in [lo, hi] (2,) metres and a uniform yaw."""
    pid = int(gen.integers(n_placements))
    x, y = gen.uniform(lo, hi)
    return TaskPose(pid, float(x), float(y), float(gen.uniform(0.0, 2.0 * np.pi)))


def rest_clear(cell: Cell, g: PartialGraph) -> bool:
    """The object at ``g``'s pose clears the robot at rest
    (:func:`~pipeline.feasibility.grips.rest_status`)."""
    return bool(rest_status(cell.robot, cell.obj.name, g.world_T_obj)[0] == OK)


def sample_feasible(
    gen: np.random.Generator,
    cell: Cell,
    margin_m: float,
    max_tries: int,
    arms: tuple[int, ...] = (0, 1),
) -> tuple[PartialGraph, int]:
    """Draw poses on the cell's table until one of ``arms`` (codes) has a feasible grasp and the
    object there clears the robot at rest; (its partial graph, tries). After ``max_tries`` the
    last (infeasible) draw is returned."""
    assert cell.robot.table is not None
    lo, hi = table_bounds(cell.robot.table, margin_m)
    for tries in range(1, max_tries + 1):
        p = sample_pose(gen, cell.obj.n_placements, lo, hi)
        g = partial_graph(cell.robot, cell.obj, p, cell.params)
        if any(g.count(a) for a in arms) and rest_clear(cell, g):
            return g, tries
    return g, max_tries


def sample_task(
    gen: np.random.Generator, cell: Cell, condition: str, margin_m: float, max_tries: int
) -> Task:
    """A task of ``condition``: its initial pose, then its goal pose (:func:`sample_feasible`
    for the condition's start arm, then its goal arm)."""
    start, goal = CONDITIONS[condition]
    gi, ti = sample_feasible(gen, cell, margin_m, max_tries, start)
    gg, tg = sample_feasible(gen, cell, margin_m, max_tries, goal)
    return Task(gi.pose, gg.pose, condition, init_tries=ti, goal_tries=tg)


def footprint_radius(vertices: np.ndarray | None) -> float:
    """A disc that holds the object's footprint in any yaw, plus 3 cm for the fingers, metres
    (vertices: (k, 3) metres, object frame; 0.1 m when unknown)."""
    if vertices is None or not len(vertices):
        return 0.1
    xy = np.asarray(vertices)[:, :2]
    return float(np.linalg.norm(xy - xy.mean(axis=0), axis=1).max()) + FINGER_ROOM_M


def task_boxes(
    gen: np.random.Generator, table: TableSpec, k: int, task: Task, radius_m: float
) -> tuple[Obstacle, ...]:
    """``k`` random boxes on ``table`` clear of the discs of ``radius_m`` around the task's
    initial and goal (x, y)."""
    keep = [(np.array([p.x, p.y]), radius_m) for p in (task.init, task.goal)]
    centre = (table.center_xy_m[0], table.center_xy_m[1])
    size = (table.size_xy_m[0], table.size_xy_m[1])
    return tuple(random_boxes(gen, centre, size, table.height_m, k, keep))


def random_boxes(
    rng: np.random.Generator,
    table_center_xy: tuple[float, float],
    table_size_xy: tuple[float, float],
    table_height_m: float,
    k: int,
    keep_clear: list[tuple[np.ndarray, float]],
    size_range_m: tuple[float, float] = BOX_SIZE_M,
    height_range_m: tuple[float, float] = BOX_HEIGHT_M,
    max_tries: int = 200,
) -> list[Obstacle]:
    """``k`` boxes standing on the table top (random size, position and yaw), each clear of the
    discs ``keep_clear`` [(xy (2,), radius m)] and of the other boxes' bounds. Fewer than ``k``
    when the table is too full (after ``max_tries`` draws per box)."""
    out: list[Obstacle] = []
    cx, cy = table_center_xy
    sx, sy = table_size_xy
    for i in range(k):
        for _ in range(max_tries):
            size = (*rng.uniform(*size_range_m, 2), rng.uniform(*height_range_m))
            xy = rng.uniform([cx - sx / 2, cy - sy / 2], [cx + sx / 2, cy + sy / 2])
            yaw = rng.uniform(-np.pi, np.pi)
            T = pose((xy[0], xy[1], table_height_m + size[2] / 2.0), (0.0, 0.0, yaw))
            box = Obstacle(f"box{i}", "box", T, (float(size[0]), float(size[1]), float(size[2])))
            lo, hi = box.bounds()
            inside = lo[0] >= cx - sx / 2 and hi[0] <= cx + sx / 2
            inside &= lo[1] >= cy - sy / 2 and hi[1] <= cy + sy / 2
            if not inside:
                continue
            if any(disc_overlaps(box, c, r, np.inf) for c, r in keep_clear):
                continue
            if any(_bounds_overlap(box.bounds(), o.bounds()) for o in out):
                continue
            out.append(box)
            break
    return out


def _bounds_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all(a[0] <= b[1]) and np.all(b[0] <= a[1]))


def stratum(result: PlanResult) -> int | None:
    """A task's stratum from the auto planner's search under its condition: the fewest regrasps
    + hand-overs (None: no plan)."""
    return int(result.n_regrasp + result.n_handover) if result.success else None
