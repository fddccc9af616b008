"""Collision-free motion for the segments of a plan, and the paper's Alg. 1 (pure).

* :class:`SegmentChecker`: validity of a segment's moving-arm joints, on the batched
  ``robot.check`` (the other arm fixed; the object resting at its pose, or attached to its
  holding TCP). A motion is checked at a resolution (max joint step, rad); all its states go
  into one ``check`` call.
* :func:`plan_segment`: joint-space segments with OMPL ``RRTConnect`` (``planner="rrtconnect"``,
  a batched motion validator) or our dynamic-domain RRT-Connect (``"ddrrt"``), both in
  :mod:`pipeline.motion.ddrrt`, then :func:`shortcut` and a dense verification; Cartesian
  segments as straight TCP lines (IK along the line, collision and joint-continuity checks);
  events (grasp / release / preshape) as a check of the jaw moving.
* :func:`plan_motion`: every segment of a plan (:func:`pipeline.motion.segments.expand`) and
  the :class:`~pipeline.motion.validator.trajectory.Trajectory`, or the first blocked segment
  and the transition to blacklist. :func:`plan_with_replanning`: Alg. 1 around it.

Deterministic for a seed: each segment reseeds OMPL's RNG and a numpy generator from
``(seed, the segment's content)`` (:func:`segment_key`), so a segment's result depends neither
on the ones before it nor on the plan it is part of, and a :class:`MotionMemo` can hand the
same segment's result to every plan of a task that needs it.
"""

from __future__ import annotations

import functools
import hashlib
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from pipeline.motion.ddrrt import DDRRTParams, ddrrt_connect, rrt_connect
from pipeline.motion.params import MotionParams
from pipeline.motion.proxy import SegmentProxy, certified
from pipeline.motion.segments import KeyStep, Segment, build_trajectory, expand
from pipeline.motion.validator.trajectory import Trajectory
from pipeline.regrasp.blacklist import Transition
from pipeline.robot.collision import OK, STATUS_DTYPE
from pipeline.robot.ik import IKParams
from pipeline.robot.robot import Robot
from pipeline.vocab import MOTION_PLANNERS


class SegmentChecker:
    """Validity of the moving arms' joints ``x`` (n, d) for one segment (d: their dofs, in the
    segment's arm order); every other joint stays at ``seg.q_start``."""

    def __init__(
        self,
        robot: Robot,
        obj: str | None,
        seg: Segment,
        resolution_rad: float,
        step_m: float = 0.0,
        use_proxy: bool = True,
    ):
        self.robot, self.seg, self.res = robot, seg, resolution_rad
        self.step_m = step_m  # > 0: also bound every point's displacement between states
        idx = [np.asarray(robot.arm(a).q_idx) for a in seg.arms]
        self.idx = np.concatenate(idx) if idx else np.zeros(0, dtype=np.int64)
        self.lower = np.concatenate([robot.arm(a).lower for a in seg.arms]) if idx else self.idx
        self.upper = np.concatenate([robot.arm(a).upper for a in seg.arms]) if idx else self.idx
        names = robot.arm_names
        self.kw: dict[str, Any] = {"jaw_m": dict(zip(names, seg.jaw_m, strict=True))}
        holders = seg.holders(names)
        if obj is not None and holders:
            h = holders[0]
            self.kw.update(
                obj=obj,
                held_by=h,
                tcp_T_obj=seg.tcp_T_obj[names.index(h)],
                object_vs_table=seg.object_vs_table,
            )
        elif obj is not None:
            self.kw.update(obj=obj, world_T_obj=seg.world_T_obj)
        self.n_checked = 0  # states decided (by the proxy, a clearance or coal)
        self.n_exact = 0  # ... of them sent to coal
        self.n_hard = 0  # ... of them whose hard pairs alone went to coal
        self._hard: tuple[np.ndarray, list[tuple[int, int]]] | None = None
        self._lever: np.ndarray | None = None
        self._obj = obj
        self.use_proxy = use_proxy and len(self.idx) > 0
        self._proxy: SegmentProxy | None = None

    @property
    def proxy(self) -> SegmentProxy | None:
        """The segment's conservative sphere proxy (built on first use; None: off)."""
        if self.use_proxy and self._proxy is None:
            self._proxy = SegmentProxy(self.robot, self.seg.arms, self.seg.q_start, self.kw)
        return self._proxy

    @property
    def lever(self) -> np.ndarray:
        """(d,) per moving joint: a bound on any moving point's displacement per joint unit
        (:meth:`Robot.levers`; a held object's points add its offset and radius)."""
        if self._lever is None:
            names = self.robot.arm_names
            holders = self.seg.holders(names) if self._obj is not None else []
            parts = []
            for a in self.seg.arms:
                lev = self.robot.levers(a)
                if a in holders and self._obj is not None:
                    t = np.asarray(self.seg.tcp_T_obj[names.index(a)])[:3, 3]
                    extra = float(np.linalg.norm(t)) + self.robot.object_radius(self._obj)
                    lev = np.where(self.robot.arm(a).chain.kind == 0, lev + extra, lev)
                parts.append(lev)
            self._lever = np.concatenate(parts) if parts else np.zeros(0)
        return self._lever

    def full(self, x: np.ndarray) -> np.ndarray:
        """(n, nq) robot configurations for moving-arm joints x (n, d)."""
        x = np.asarray(x, dtype=np.float64)
        x = x.reshape(len(x) if x.ndim == 2 else -1, len(self.idx))
        q = np.repeat(self.seg.q_start[None], len(x), axis=0)
        q[:, self.idx] = x
        return q

    def status(self, x: np.ndarray, skip: np.ndarray | None = None) -> np.ndarray:
        """(n,) 'ok' or the collision category of states x (n, d), as ``robot.check`` says:
        states the proxy proves free (or ``skip``: proven free already) are 'ok' without coal.
        """
        q = self.full(x)
        self.n_checked += len(q)
        out = np.full(len(q), OK, dtype=STATUS_DTYPE)
        todo = np.ones(len(q), dtype=bool) if skip is None else ~skip
        px = self.proxy
        if px is not None and todo.any():
            xs = np.asarray(x, dtype=np.float64).reshape(len(q), -1)
            mask, hard = self.hard
            at = np.flatnonzero(todo)
            free = px.free(xs[at], mask if hard else None)
            if hard:
                free[free] = ~self._hard_hits(xs[at[free]])
            todo[at[free]] = False
        if todo.any():
            self.n_exact += int(todo.sum())
            out[todo] = self.robot.check(q[todo], **self.kw)
        return out

    def valid(self, x: np.ndarray) -> np.ndarray:
        """(n,) bool: the states x (n, d) are collision-free."""
        return self.status(x) == "ok"

    def first_bad(self, x: np.ndarray, skip: np.ndarray | None = None) -> tuple[int, str]:
        """The first colliding state of x (n, d), in order, and its category ((-1, 'ok'):
        none), as :meth:`status` says (``skip``: proven free already)."""
        x = np.asarray(x, dtype=np.float64).reshape(-1, len(self.idx))
        rows = np.arange(len(x)) if skip is None else np.flatnonzero(~skip)
        return self._first_bad(x, rows)

    def all_free(self, x: np.ndarray) -> bool:
        """Whether every state of x (n, d), the states of one motion, is collision-free; they
        are taken in bisection order (:func:`bisection_order`), which meets an obstacle
        across the motion sooner than walking it. Only the answer is used, so the order
        changes the cost, never the result."""
        x = np.asarray(x, dtype=np.float64).reshape(-1, len(self.idx))
        return self._first_bad(x, bisection_order(len(x)))[0] < 0

    def _first_bad(self, x: np.ndarray, rows: np.ndarray) -> tuple[int, str]:
        """The first colliding state of x among ``rows``, in their order: the proxy walks the
        rows until it has found a chunk of states it cannot prove free (8, then twice as many
        each time), coal checks the chunk, and both stop at the first colliding state. The
        segment's hard pairs (:meth:`hard`) are left out of the proxy: coal checks them alone
        on the states the proxy proves free otherwise, and a state where one collides goes to
        the whole check with the chunk (for its category)."""
        self.n_checked += len(x)
        px = self.proxy
        mask, hard = self.hard
        lo, size = 0, 8
        while lo < len(rows):
            if px is None:
                r, lo = rows[lo : lo + size], lo + size
            else:
                start = lo
                r, lo = px.scan(x, rows, lo, size, mask if hard else None)
                if hard:
                    seg = rows[start:lo]
                    todo = np.isin(seg, r)
                    rest = np.flatnonzero(~todo)
                    todo[rest[self._hard_hits(x[seg[rest]])]] = True
                    r = seg[todo]
            if len(r):
                self.n_exact += len(r)
                st = self.robot.check(self.full(x[r]), **self.kw)
                bad = np.flatnonzero(st != OK)
                if len(bad):
                    return int(r[bad[0]]), str(st[bad[0]])
            size *= 2
        return -1, OK

    @property
    def hard(self) -> tuple[np.ndarray, list[tuple[int, int]]]:
        """The proxy's mask of the segment's hard pairs and their scene geometry pairs
        (:meth:`~pipeline.motion.proxy.SegmentProxy.hard_pairs`: near at its start and goal)."""
        if self._hard is None:
            px = self.proxy
            if px is None:
                self._hard = (np.zeros(0, dtype=bool), [])
            else:
                ends = np.stack([self.seg.q_start[self.idx], self.seg.q_goal[self.idx]])
                self._hard = px.hard_pairs(ends)
        return self._hard

    def _hard_hits(self, x: np.ndarray) -> np.ndarray:
        """(n,) bool: states x (n, d) where coal finds one of the hard pairs in collision."""
        hit = np.zeros(len(x), dtype=bool)
        if len(x) == 0:
            return hit
        self.n_hard += len(x)
        scene = self.robot.scene
        Q = scene.extended_q(self.full(x), self.kw["jaw_m"])
        for i, j in self.hard[1]:
            todo = np.flatnonzero(~hit)
            if len(todo) == 0:
                break
            hit[todo[scene._run(scene._pair_pool(i, j), Q[todo])]] = True
        return hit

    def states(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(k, d) states after a up to b on the straight line: max joint step <= resolution and,
        with ``step_m``, no point of the moving arms (gripper, held object) moves farther than
        ``step_m`` between two states (by the levers' bound)."""
        d = np.abs(b - a)
        k = max(1, int(np.ceil(np.max(d, initial=0.0) / self.res)))
        if self.step_m > 0.0 and len(d):
            k = max(k, int(np.ceil(float(d @ self.lever) / self.step_m)))
        t = np.arange(1, k + 1)[:, None] / k
        return a + t * (b - a)

    def free_until(self, a: np.ndarray, b: np.ndarray) -> float:
        """Largest checked fraction t of a -> b whose states are all valid (1.0: b reached);
        checks in growing chunks to stop early at an obstacle."""
        s = self.states(a, b)
        lo, size = 0, 8
        while lo < len(s):
            ok = self.valid(s[lo : lo + size])
            if not ok.all():
                return (lo + int(np.argmin(ok))) / len(s)
            lo, size = lo + size, size * 2
        return 1.0

    def motion_ok(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether every state of the straight line a -> b (a excluded) is valid."""
        return self.all_free(self.states(a, b))

    def path_status(self, path: np.ndarray) -> str:
        """'ok' or the first collision category along a polyline (m, d), in one batch: the
        states of :meth:`states` on each edge, those within a proven clearance of a checked
        one (:func:`~pipeline.motion.proxy.certified`) taken as free."""
        lines = [self.states(a, b) for a, b in zip(path[:-1], path[1:], strict=True)]
        parts = [path[:1], *lines]
        skip = None
        px = self.proxy
        if px is not None and lines:
            step = [
                np.abs(b - a) * self.lever / len(s)
                for a, b, s in zip(path[:-1], path[1:], lines, strict=True)
            ]
            skip = np.concatenate(
                [[False], *(certified(px, s, d) for s, d in zip(lines, step, strict=True))]
            )
        return self.first_bad(np.concatenate(parts), skip)[1]


@functools.lru_cache(maxsize=1024)
def bisection_order(n: int) -> np.ndarray:
    """0..n-1 coarse to fine: the middle, then the middles of both halves, and so on (breadth
    first); the same array for every call (read-only)."""
    out, lo, hi = [], np.zeros(1, dtype=np.int64), np.full(1, n, dtype=np.int64)
    while len(lo):
        keep = lo < hi
        lo, hi = lo[keep], hi[keep]
        mid = (lo + hi) // 2
        out.append(mid)
        lo, hi = np.column_stack([lo, mid + 1]).ravel(), np.column_stack([mid, hi]).ravel()
    order = np.concatenate(out) if out else np.zeros(0, dtype=np.int64)
    order.setflags(write=False)
    return order


@dataclass
class SegmentResult:
    """path: (m, nq) rad waypoints from q_start to q_goal (None on failure)."""

    ok: bool
    path: np.ndarray | None
    planner: str
    time_s: float
    cause: str | None = None
    n_checked: int = 0


def segment_seed(seed: int, k: int) -> int:
    """A positive 31-bit seed for segment k (OMPL treats 0 as 'no seed')."""
    return int(np.random.SeedSequence([seed, k]).generate_state(1)[0] % (2**31 - 1)) + 1


def segment_key(seg: Segment, before: Segment | None = None) -> bytes:
    """What :func:`plan_segment` reads of a segment, as a digest: its kind, moving arms, start
    and goal, jaws, grasps, held and resting object poses (an event: and the state before it).
    Two segments with one key get one result for one seed (not the plan step or the
    transition Alg. 1 would blacklist: they do not change the motion)."""
    h = hashlib.blake2b(digest_size=16)
    h.update(f"{seg.kind}|{','.join(seg.arms)}|{seg.grasp}|{seg.object_vs_table}|".encode())
    for a in (seg.q_start, seg.q_goal, seg.jaw_m, seg.world_T_obj):
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    for t in seg.tcp_T_obj:
        h.update(b"-" if t is None else np.ascontiguousarray(t, dtype=np.float64).tobytes())
    if seg.event and before is not None:
        h.update(b"after" + segment_key(before))
    return h.digest()


@dataclass
class MotionMemo:
    """One task's planned segments and validated trajectories, by content: the planners of a
    task, and Alg. 1's replans, often plan the same segments (a replan keeps the path up to
    the blocked transition; auto and dual agree on 69 % of the default dataset's plans). A
    segment's seed derives from its content (:func:`plan_motion`), so planning it again would
    give the same result: the memo only saves the time. Valid within one cell (one robot with
    its obstacles, one object, one set of motion parameters)."""

    segments: dict[bytes, SegmentResult] = field(default_factory=dict)
    validations: dict[tuple[bytes, ...], Any] = field(default_factory=dict)
    hits: int = 0


def plan_segment(
    robot: Robot,
    obj: str | None,
    seg: Segment,
    params: MotionParams,
    seed: int = 1,
    before: Segment | None = None,
) -> SegmentResult:
    """Plan one segment. ``before``: the previous segment (events check the state between).

    Joint-space paths are searched with motions checked at ``resolution_rad``, shortcut, then
    verified at ``verify_resolution_rad`` and ``verify_step_m`` (no moving point travels
    farther between two checked states; a shortcut's cut points fall between the states
    checked before); a path failing verification is searched again with the next seed, the
    last attempt at the verification resolution.
    """
    t0 = time.perf_counter()
    if seg.event:
        return _event(robot, obj, seg, before, params, t0)
    check = SegmentChecker(
        robot, obj, seg, params.verify_resolution_rad, params.verify_step_m, params.proxy
    )
    a, b = seg.q_start[check.idx], seg.q_goal[check.idx]
    for name, x in (("start", a), ("goal", b)):
        if np.any(x < check.lower - 1e-9) or np.any(x > check.upper + 1e-9):
            return SegmentResult(False, None, "-", time.perf_counter() - t0, f"{name}_limits")
        st = str(check.status(x[None])[0])
        if st != "ok":
            return _fail(check, t0, f"{name}_collision:{st}")
    if seg.cartesian:
        x, cause = cartesian_path(robot, seg, check, params)
        return _done(check, t0, x, "cartesian", cause)
    cause = "no_path"
    for attempt in range(params.verify_retries + 1):
        last = attempt == params.verify_retries
        check.res = params.verify_resolution_rad if last else params.resolution_rad
        check.step_m = params.verify_step_m if last else 0.0
        if check.motion_ok(a, b):
            x, name = np.stack([a, b]), "direct"
        else:
            rng = np.random.default_rng([seed, attempt])
            x, name = _joint_path(check, a, b, params, seed + attempt, rng), params.planner
            if x is None:
                return _fail(check, t0, "no_path", name)
            if params.shortcut:
                x = shortcut(x, check, rng, params.shortcut_iters)
        check.res, check.step_m = params.verify_resolution_rad, params.verify_step_m
        st = check.path_status(x)
        if st == "ok":
            return _done(check, t0, x, name, None)
        cause = f"verify_collision:{st}"
    return _fail(check, t0, cause, params.planner)


def _done(
    check: SegmentChecker, t0: float, x: np.ndarray | None, name: str, cause: str | None
) -> SegmentResult:
    if x is None:
        return _fail(check, t0, cause or "no_path", name)
    return SegmentResult(True, check.full(x), name, time.perf_counter() - t0, None, check.n_checked)


def _event(
    robot: Robot,
    obj: str | None,
    seg: Segment,
    before: Segment | None,
    params: MotionParams,
    t0: float,
) -> SegmentResult:
    """A grasp / release / preshape: the jaw moves from its width before to after (states
    every ``jaw_step_m``) with the object held by the arms holding in both states."""
    check = SegmentChecker(robot, obj, _event_state(seg, before), params.verify_resolution_rad)
    j0 = np.asarray(before.jaw_m if before is not None else seg.jaw_m, dtype=np.float64)
    j1 = np.asarray(seg.jaw_m, dtype=np.float64)
    k = max(1, int(np.ceil(np.max(np.abs(j1 - j0)) / params.jaw_step_m)))
    jaws = j0 + (np.arange(1, k + 1)[:, None] / k) * (j1 - j0)
    check.kw["jaw_m"] = {a: jaws[:, i] for i, a in enumerate(robot.arm_names)}
    st = check.status(np.zeros((k, 0)))
    bad = np.flatnonzero(st != "ok")
    path = np.stack([seg.q_start, seg.q_goal])
    cause = None if not len(bad) else f"event_collision:{st[bad[0]]}"
    return SegmentResult(not len(bad), path, "event", time.perf_counter() - t0, cause, k)


def _fail(check: SegmentChecker, t0: float, cause: str, name: str = "-") -> SegmentResult:
    return SegmentResult(False, None, name, time.perf_counter() - t0, cause, check.n_checked)


def _event_state(seg: Segment, before: Segment | None) -> Segment:
    """The event's new jaw with the holders both states share (fewer holders: the stricter
    object check), at the event configuration."""
    prev = before.grasp if before is not None else seg.grasp
    grasp = tuple(g if p >= 0 else -1 for g, p in zip(seg.grasp, prev, strict=True))
    prev_tcp = before.tcp_T_obj if before is not None else seg.tcp_T_obj
    tcp = tuple(t if g >= 0 else None for t, g in zip(prev_tcp, grasp, strict=True))
    return replace(seg, arms=(), grasp=grasp, tcp_T_obj=tcp)


def _joint_path(
    check: SegmentChecker,
    a: np.ndarray,
    b: np.ndarray,
    params: MotionParams,
    seed: int,
    rng: np.random.Generator,
) -> np.ndarray | None:
    if params.planner == "ddrrt":
        step = params.ddrrt_step_dual_deg if len(check.seg.arms) > 1 else params.ddrrt_step_deg
        p = DDRRTParams(step_rad=float(np.deg2rad(step)), max_iter=params.ddrrt_max_iter)
        path, _ = ddrrt_connect(
            a, b, check.lower, check.upper, check.free_until, rng, p, params.time_limit_s
        )
        return path
    if params.planner == "rrtconnect":
        return rrt_connect(
            a,
            b,
            check.lower,
            check.upper,
            check.valid,
            check.motion_ok,
            params.time_limit_s,
            params.range_rad,
            seed,
            params.max_motion_checks,
        )
    raise ValueError(f"unknown motion planner '{params.planner}'; planners are: {MOTION_PLANNERS}")


def shortcut(
    path: np.ndarray, check: SegmentChecker, rng: np.random.Generator, iters: int
) -> np.ndarray:
    """Random shortcuts of a valid path (m, d): alternately between two random vertices and
    between two random points along the path; each tried line is checked in one batch."""
    path = np.asarray(path, dtype=np.float64)
    for it in range(iters):
        if len(path) <= 2:
            break
        if it % 2 == 0:
            i, j = np.sort(rng.choice(len(path), 2, replace=False))
            if j - i > 1 and check.motion_ok(path[i], path[j]):
                path = np.vstack([path[: i + 1], path[j:]])
            continue
        cum = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]
        s1, s2 = np.sort(rng.uniform(0.0, cum[-1], 2))
        i1, i2 = (int(np.searchsorted(cum, s, side="right")) - 1 for s in (s1, s2))
        i2 = min(i2, len(path) - 2)
        if i1 >= i2:
            continue
        p1, p2 = (_along(path, cum, i, s) for i, s in ((i1, s1), (i2, s2)))
        parts = [check.states(path[i1], p1), check.states(p1, p2), check.states(p2, path[i2 + 1])]
        if check.all_free(np.vstack(parts)):  # the cut motions are checked as new ones
            path = np.vstack([path[: i1 + 1], p1, p2, path[i2 + 1 :]])
    return path


def _along(path: np.ndarray, cum: np.ndarray, i: int, s: float) -> np.ndarray:
    seg = max(cum[i + 1] - cum[i], 1e-12)
    return path[i] + (s - cum[i]) / seg * (path[i + 1] - path[i])


def cartesian_path(
    robot: Robot, seg: Segment, check: SegmentChecker, params: MotionParams
) -> tuple[np.ndarray | None, str | None]:
    """Joint path (m, dof) of a straight TCP line from FK(q_start) to FK(q_goal) (position
    linear, orientation slerp) for the segment's one moving arm; (None, cause) on failure.

    IK of all points at once, seeded on the joint-space line; where that fails or jumps, again
    point by point seeded from the previous one; both with :func:`tracking_ik`, so a redundant
    arm's solutions follow the seeds between the two ends' configurations. Then the whole path
    is collision-checked.
    """
    (arm,) = seg.arms
    idx = check.idx
    qa, qb = seg.q_start[idx], seg.q_goal[idx]
    Ta, Tb = robot.fk(arm, qa), robot.fk(arm, qb)
    dist = float(np.linalg.norm(Tb[:3, 3] - Ta[:3, 3]))
    n = max(1, int(np.ceil(dist / params.cartesian_step_m)))
    t = np.linspace(0.0, 1.0, n + 1)
    rots = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([Ta[:3, :3], Tb[:3, :3]])))(t)
    T = np.repeat(np.eye(4)[None], n + 1, axis=0)
    T[:, :3, :3] = rots.as_matrix()
    T[:, :3, 3] = Ta[:3, 3] + t[:, None] * (Tb[:3, 3] - Ta[:3, 3])
    q = np.empty((n + 1, len(idx)))
    q[0], q[-1] = qa, qb
    ik = tracking_ik(robot.ik_params)
    if n > 1:
        q[1:-1], st = robot.ik(arm, T[1:-1], seed=qa + t[1:-1, None] * (qb - qa), params=ik)
        if np.any(st != "ok") or _jump(q) > params.max_joint_step_rad:
            for i in range(1, n):
                q[i : i + 1], st1 = robot.ik(arm, T[i : i + 1], seed=q[i - 1], params=ik)
                if st1[0] != "ok":
                    return None, "cartesian_ik_fail"
    if _jump(q) > params.max_joint_step_rad:
        return None, "cartesian_discontinuity"
    st_path = check.path_status(q)
    return (q, None) if st_path == "ok" else (None, f"cartesian_collision:{st_path}")


def tracking_ik(params: IKParams) -> IKParams:
    """Solver settings that follow a path of seeds: no null-space pull towards home (it moves a
    redundant arm's solution away from its seed: on hrp2kai's 5 cm approaches, the grasp and
    pre-grasp configurations of one grip differ by 0.4-0.97 rad in the null space, and
    solutions pulled home jumped > ``max_joint_step_rad`` on the way) and no restarts from the
    seed table (they land on other branches: a jump anyway)."""
    return replace(params, iters_null=0, n_table_seeds=0)


def _jump(q: np.ndarray) -> float:
    return float(np.abs(np.diff(q, axis=0)).max(initial=0.0))


@dataclass
class SegmentReport:
    """How one segment of a plan went: its kind, step and moving arms, the planner, success,
    wall time (s), failure cause and number of waypoints (0 on failure)."""

    segment: int
    kind: str
    step: int
    arms: tuple[str, ...]
    planner: str
    ok: bool
    time_s: float
    cause: str | None
    n_waypoints: int


@dataclass
class MotionResult:
    """A whole plan's motion: the trajectory, or the first blocked segment and its transition."""

    success: bool
    trajectory: Trajectory | None
    segments: list[Segment]
    reports: list[SegmentReport] = field(default_factory=list)
    blocked: int = -1  # index of the blocked segment
    blocked_by: Transition = field(default_factory=Transition)  # what Alg. 1 blacklists
    cause: str | None = None
    time_s: float = 0.0
    keys: tuple[bytes, ...] = ()  # the segments' keys (segment_key), those planned


def plan_motion(
    robot: Robot,
    obj: str | None,
    steps: Sequence[KeyStep],
    params: MotionParams,
    q_start: np.ndarray | None = None,
    seed: int = 0,
    memo: MotionMemo | None = None,
) -> MotionResult:
    """Expand a plan into segments and plan them in order; stops at the first blocked one.

    robot: ``obj`` registered (add_object). q_start: (nq,) rad (default home). Each segment
    is seeded from ``seed`` and its content (:func:`segment_key`), so a segment's motion does
    not depend on where in which plan it comes; ``memo``: segments this task planned already
    are taken from it (the same results; ``time_s`` counts their planning time as if planned
    again, so that a row's motion time is its own).
    """
    t0, saved = time.perf_counter(), 0.0
    segs = expand(robot, steps, q_start, None, params.return_home, params.dual_arm_handover)
    paths, reports, keys = [], [], []
    for k, seg in enumerate(segs):
        before = segs[k - 1] if k else None
        key = segment_key(seg, before)
        keys.append(key)
        res = memo.segments.get(key) if memo is not None else None
        if res is None:
            seed_k = int.from_bytes(key[:8], "little")
            res = plan_segment(robot, obj, seg, params, segment_seed(seed, seed_k), before)
            if memo is not None:
                memo.segments[key] = res
        else:
            assert memo is not None
            memo.hits += 1
            saved += res.time_s
        n = 0 if res.path is None else len(res.path)
        reports.append(
            SegmentReport(
                k, seg.kind, seg.step, seg.arms, res.planner, res.ok, res.time_s, res.cause, n
            )
        )
        if not res.ok:
            elapsed = time.perf_counter() - t0 + saved
            return MotionResult(
                False, None, segs, reports, k, seg.block, res.cause, elapsed, tuple(keys)
            )
        assert res.path is not None
        paths.append(res.path)
    traj = build_trajectory(robot, segs, paths)
    elapsed = time.perf_counter() - t0 + saved
    return MotionResult(True, traj, segs, reports, time_s=elapsed, keys=tuple(keys))
