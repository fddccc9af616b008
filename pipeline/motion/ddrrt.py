"""Joint-space planners on validity callbacks: dynamic-domain RRT-Connect and OMPL RRTConnect.

:func:`ddrrt_connect` is ours (numpy), after Yershova et al. 2005, as the paper plans arm motion.
:func:`rrt_connect` wraps OMPL's RRTConnect (``ompl`` 2.x nanobind bindings).

DD-RRT-Connect:

Two trees grow from the start and the goal. Each iteration samples a configuration uniformly in
the joint limits and keeps it only if it lies within the *dynamic domain* of its nearest node
(radius ``inf`` until an extension from that node collides, then ``radius``); the tree EXTENDs
one ``step`` towards it, and the other tree CONNECTs greedily (a straight line cut into
``step`` pieces) towards the new node. The trees swap roles every iteration. A solution is the
tree path start -> meeting node -> goal; no smoothing here (see the motion module's shortcut).

The defaults follow the original authors' planner: step 5 deg (L2 in joint space), radius
``3 * sqrt(step**2 * dof)``, 5000 iterations.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

log = logging.getLogger(__name__)

FreeUntil = Callable[[np.ndarray, np.ndarray], float]
"""``free_until(a, b) -> t``: the largest t in [0, 1] such that the straight motion from a to
``a + t (b - a)`` is collision-free (a itself valid); 1.0 means b is reachable."""


@dataclass(frozen=True)
class DDRRTParams:
    """Settings of :func:`ddrrt_connect`: step and dynamic-domain radius (rad, L2 in joint
    space) and iteration limits."""

    step_rad: float = np.deg2rad(5.0)  # extension length (L2, joint space)
    radius_rad: float | None = None  # dynamic-domain radius on collision; None: 3 sqrt(step² dof)
    max_iter: int = 5000
    max_resample: int = 100  # samples drawn per iteration to find one inside a domain


class _Tree:
    def __init__(self, root: np.ndarray) -> None:
        self.x = np.empty((256, len(root)))
        self.x[0] = root
        self.parent = np.full(256, -1, dtype=np.int64)
        self.radius = np.full(256, np.inf)
        self.n = 1

    def add(self, x: np.ndarray, parent: int) -> int:
        if self.n == len(self.x):
            self.x = np.concatenate([self.x, np.empty_like(self.x)])
            self.parent = np.concatenate([self.parent, np.full(len(self.parent), -1)])
            self.radius = np.concatenate([self.radius, np.full(len(self.radius), np.inf)])
        i = self.n
        self.x[i], self.parent[i] = x, parent
        self.n += 1
        return i

    def nearest(self, x: np.ndarray) -> tuple[int, float]:
        d = np.sum((self.x[: self.n] - x) ** 2, axis=1)
        i = int(np.argmin(d))
        return i, float(np.sqrt(d[i]))

    def branch(self, i: int) -> np.ndarray:
        """(k, d) nodes from the root to node i."""
        out = []
        while i >= 0:
            out.append(self.x[i])
            i = int(self.parent[i])
        return np.array(out[::-1])


def ddrrt_connect(
    start: np.ndarray,
    goal: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    free_until: FreeUntil,
    rng: np.random.Generator,
    params: DDRRTParams | None = None,
    time_limit_s: float = np.inf,
) -> tuple[np.ndarray | None, dict[str, float]]:
    """A collision-free path (k, d) from start to goal (both (d,) and valid), or None.

    lower, upper: (d,) joint limits, rad. Returns (path, info) with info ``iterations``,
    ``nodes`` and ``rejected`` (samples outside every dynamic domain).
    """
    p = params or DDRRTParams()
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    d = len(start)
    radius = p.radius_rad if p.radius_rad is not None else 3.0 * np.sqrt(p.step_rad**2 * d)
    info = {"iterations": 0.0, "nodes": 2.0, "rejected": 0.0}
    if free_until(start, goal) >= 1.0:
        return np.array([start, goal]), info
    trees = (_Tree(start), _Tree(goal))
    t_end = time.perf_counter() + time_limit_s
    a, b = trees
    for it in range(p.max_iter):
        info["iterations"] = it + 1
        if time.perf_counter() > t_end:
            break
        near, q_rand = _sample(a, lower, upper, rng, p.max_resample, info)
        new = _extend(a, near, q_rand, p.step_rad, radius, free_until)
        if new >= 0:
            hit = _connect(b, a.x[new], p.step_rad, radius, free_until)
            if hit >= 0:
                path_a, path_b = a.branch(new), b.branch(hit)
                path = np.vstack([path_a, path_b[::-1][1:]])
                if a is trees[1]:
                    path = path[::-1]
                info["nodes"] = float(a.n + b.n)
                return path, info
        a, b = b, a
    info["nodes"] = float(a.n + b.n)
    return None, info


def _sample(
    tree: _Tree,
    lower: np.ndarray,
    upper: np.ndarray,
    rng: np.random.Generator,
    max_resample: int,
    info: dict[str, float],
) -> tuple[int, np.ndarray]:
    """A uniform sample inside the dynamic domain of its nearest node (after max_resample
    tries, the last sample), and that node."""
    for _ in range(max_resample):
        q = rng.uniform(lower, upper)
        i, dist = tree.nearest(q)
        if dist <= tree.radius[i]:
            return i, q
        info["rejected"] += 1
    return i, q


def _extend(
    tree: _Tree, near: int, target: np.ndarray, step: float, radius: float, free: FreeUntil
) -> int:
    """One step from node ``near`` towards target; the new node, or -1 (collision / no move)."""
    x = tree.x[near]
    dist = float(np.linalg.norm(target - x))
    if dist < 1e-12:
        return -1
    new = x + (target - x) * min(1.0, step / dist)
    if free(x, new) < 1.0:
        tree.radius[near] = min(tree.radius[near], radius)
        return -1
    return tree.add(new, near)


def _connect(tree: _Tree, target: np.ndarray, step: float, radius: float, free: FreeUntil) -> int:
    """Grow ``tree`` along the straight line to target in pieces of ``step``; the node at the
    target if reached, else -1 (nodes up to the obstacle are kept)."""
    near, dist = tree.nearest(target)
    x = tree.x[near]
    t = free(x, target)
    n_free = int(np.floor(t * dist / step + 1e-9)) if t < 1.0 else int(np.ceil(dist / step))
    last = near
    for k in range(1, n_free + 1):
        frac = min(1.0, k * step / dist)
        last = tree.add(x + (target - x) * frac, last)
    if t >= 1.0:
        return last
    tree.radius[last] = min(tree.radius[last], radius)
    return -1


def rrt_connect(
    start: np.ndarray,
    goal: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    valid: Callable[[np.ndarray], np.ndarray],
    motion_ok: Callable[[np.ndarray, np.ndarray], bool],
    time_limit_s: float,
    range_rad: float = 0.0,
    seed: int = 1,
    max_checks: int = 0,
) -> np.ndarray | None:
    """OMPL RRTConnect from start to goal ((d,) rad) in the box [lower, upper]; (m, d) or None.

    valid(x (n, d)) -> (n,) bool checks states (OMPL's ``isValid``, one at a time);
    motion_ok(a, b) checks a whole motion in one batch (a custom OMPL MotionValidator).
    OMPL's RNG is reseeded first. The search stops after ``max_checks`` motion checks (0: no
    budget) or ``time_limit_s``, whichever comes first: with a budget that is reached first, the
    result depends only on the inputs and ``seed``, not on how busy the machine is.
    """
    from ompl import base as ob
    from ompl import geometric as og

    _seed_ompl(seed)
    d = len(start)
    space = ob.RealVectorStateSpace(d)
    bounds = ob.RealVectorBounds(d)
    for i in range(d):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: bool(valid(_vec(s, d))[0]))
    checks = [0]

    def counted(a: np.ndarray, b: np.ndarray) -> bool:
        checks[0] += 1
        return motion_ok(a, b)

    mv = _motion_validator(si, counted, d)
    si.setMotionValidator(mv)
    si.setup()
    s0, s1 = si.allocState(), si.allocState()
    for i in range(d):
        s0[i], s1[i] = float(start[i]), float(goal[i])
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(s0, s1)
    planner = og.RRTConnect(si)
    if range_rad > 0:
        planner.setRange(range_rad)
    planner.setProblemDefinition(pdef)
    planner.setup()
    stop = ob.timedPlannerTerminationCondition(float(time_limit_s))
    if max_checks > 0:
        budget = ob.PlannerTerminationCondition(lambda: checks[0] >= max_checks)
        stop = ob.plannerOrTerminationCondition(stop, budget)
    t0 = time.perf_counter()
    planner.solve(stop)
    if not pdef.hasExactSolution():
        log.debug(
            "RRTConnect: no path after %d motion checks in %.2f s",
            checks[0],
            time.perf_counter() - t0,
        )
        return None
    path = np.array([_vec(s, d)[0] for s in pdef.getSolutionPath().getStates()])
    path[0], path[-1] = start, goal
    return path


def _vec(state: Any, d: int) -> np.ndarray:
    return np.array([[state[i] for i in range(d)]], dtype=np.float64)


def _motion_validator(si: Any, motion_ok: Callable[[np.ndarray, np.ndarray], bool], d: int) -> Any:
    """An OMPL MotionValidator whose checkMotion checks all states of a motion in one batch."""
    from ompl import base as ob

    class _BatchMotionValidator(ob.MotionValidator):  # type: ignore[misc]
        def checkMotion(self, s1: Any, s2: Any) -> bool:  # noqa: N802 (OMPL's name)
            return motion_ok(_vec(s1, d)[0], _vec(s2, d)[0])

    return _BatchMotionValidator(si)


_OMPL_QUIET = [False]


def _seed_ompl(seed: int) -> None:
    """Reseed OMPL's global seed generator (every RNG made after this one derives from it);
    OMPL logs an error when sampling already started, which is expected here."""
    from ompl import util as ou

    if not _OMPL_QUIET[0]:
        ou.setLogLevel(ou.LogLevel.LOG_WARN)
        _OMPL_QUIET[0] = True
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(int(seed))
    ou.setLogLevel(level)
