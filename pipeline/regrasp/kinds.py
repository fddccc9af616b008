"""Kinds, inputs and configuration of the super regrasp graph (:mod:`pipeline.regrasp.super_graph`).

Node kinds (:class:`NodeKind`) and edge kinds (:class:`EdgeKind`) are the integer codes stored in
the node and edge arrays (and the ``nodes``/``edges`` tables); :class:`QueryEdge` numbers the five
per-query connections of one (arm, grasp).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pipeline.vocab import ARM_CODES as ARMS
from pipeline.vocab import ARM_NAMES, LEFT, PLANNERS, RIGHT, Planner

__all__ = ["ARMS", "ARM_NAMES", "LEFT", "PLANNERS", "RIGHT", "Planner"]

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]


class NodeKind(enum.IntEnum):
    GRIP = 0
    HGRIP = 1
    REST = 2
    HOLD = 3
    START = 4
    GOAL = 5
    REST_INIT = 6
    REST_GOAL = 7


class EdgeKind(enum.IntEnum):
    TABLE = 0
    TRANSFER = 1
    HANDOVER = 2
    DIRECT = 3


class QueryEdge(enum.IntEnum):
    """The five per-query connections of one (arm, grasp); see :func:`query_edge_id`."""

    START_HOLD = 0  # G_i -- G_arm
    GOAL_HOLD = 1  # G_g -- G_arm
    DIRECT = 2  # G_i -- G_g, same arm and grasp
    START_REST = 3  # G_i's own transit clique (regrasp at the initial pose)
    GOAL_REST = 4  # G_g's own transit clique (regrasp at the goal pose)


N_QUERY_EDGE_TYPES = len(QueryEdge)
BASE_COST = np.array([0.5, 0.0, 1.0, 0.0])  # indexed by EdgeKind
QUERY_EDGE_KIND = np.array(
    [EdgeKind.TRANSFER, EdgeKind.TRANSFER, EdgeKind.DIRECT, EdgeKind.TABLE, EdgeKind.TABLE],
    dtype=np.int8,
)
REST_KINDS = (NodeKind.REST, NodeKind.REST_INIT, NodeKind.REST_GOAL)


COST_STEP = 0.05  # edge kind costs are multiples of it (GraphConfig.tie_scale)


def time_costs(regrasp_s: float, handover_s: float) -> tuple[float, float, float, float]:
    """Edge kind costs by estimated execution time, in units of a table regrasp's time
    (``regrasp_s``): a table regrasp still costs 1 (0.5 to put the object down, 0.5 to pick it
    up again), a hand-over ``handover_s / regrasp_s`` rounded to a multiple of COST_STEP (at
    least one)."""
    if not (regrasp_s > 0 and handover_s > 0):
        raise ValueError(
            f"regrasp_s = {regrasp_s}, handover_s = {handover_s}: execution times must be > 0"
        )
    h = max(1, round(float(handover_s) / float(regrasp_s) / COST_STEP))
    return (0.5, 0.0, round(h * COST_STEP, 10), 0.0)


@dataclass(frozen=True)
class Grips:
    """Feasible grips (rows of ``ikcd`` or ``handover_grasps`` with status ok).

    arm: (n,) int, 0 = right, 1 = left. pose_id: (n,) int, the table ``pose_id`` for table grips,
    the ``handover_id`` for hand-over grips. grasp_id: (n,) int. q: (n, dof) float64 radians, the
    arm configuration at the grasp (optional; used only for tie-break costs). rest_group: (n,)
    int >= 0 (optional, table grips only): grips of one arm and pose regrasp into each other
    only within a group (:func:`pipeline.regrasp.super_graph.rest_groups`); None: all 0.
    """

    arm: IntArray
    pose_id: IntArray
    grasp_id: IntArray
    q: FloatArray | None = None
    rest_group: IntArray | None = None

    def __post_init__(self) -> None:
        for name in ("arm", "pose_id", "grasp_id"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=np.int64))
        n = len(self.arm)
        if self.pose_id.shape != (n,) or self.grasp_id.shape != (n,):
            raise ValueError("Grips: arm, pose_id and grasp_id must be (n,) arrays of one length")
        if n and (self.arm.min() < 0 or self.arm.max() > 1):
            raise ValueError("Grips: arm must be 0 (right) or 1 (left)")
        if n and (self.pose_id.min() < 0 or self.grasp_id.min() < 0):
            raise ValueError("Grips: pose_id and grasp_id must be >= 0")
        if self.q is not None:
            q = np.asarray(self.q, dtype=np.float64)
            if q.ndim != 2 or len(q) != n:
                raise ValueError(f"Grips: q must be (n, dof) with n = {n}, got {q.shape}")
            object.__setattr__(self, "q", q)
        if self.rest_group is not None:
            group = np.asarray(self.rest_group, dtype=np.int64)
            if group.shape != (n,) or (n and group.min() < 0):
                raise ValueError(f"Grips: rest_group must be (n,) ints >= 0 with n = {n}")
            object.__setattr__(self, "rest_group", group)

    def __len__(self) -> int:
        return len(self.arm)

    def take(self, idx: IntArray | NDArray[np.bool_]) -> Grips:
        """The rows ``idx`` (indices or a mask)."""
        q = None if self.q is None else self.q[idx]
        group = None if self.rest_group is None else self.rest_group[idx]
        return Grips(self.arm[idx], self.pose_id[idx], self.grasp_id[idx], q, group)

    @staticmethod
    def empty() -> Grips:
        z = np.zeros(0, dtype=np.int64)
        return Grips(z, z, z)


@dataclass(frozen=True)
class HandoverPairs:
    """Collision-free hand-over pairs: (n,) int arrays ``handover_id``, ``grasp_left``,
    ``grasp_right`` (the left hand's and right hand's grasp at that hand-over pose). int32
    columns stay int32 (the tables' ids: half the memory of 10^8 pairs); others become int64.
    Readers widen them to int64 per chunk (:func:`_paired_hgrips`)."""

    handover_id: IntArray
    grasp_left: IntArray
    grasp_right: IntArray

    def __post_init__(self) -> None:
        for name in ("handover_id", "grasp_left", "grasp_right"):
            a = np.asarray(getattr(self, name))
            object.__setattr__(self, name, a if a.dtype == np.int32 else a.astype(np.int64))
        n = len(self.handover_id)
        if self.grasp_left.shape != (n,) or self.grasp_right.shape != (n,):
            raise ValueError("HandoverPairs: the three columns must be (n,) arrays of one length")

    def __len__(self) -> int:
        return len(self.handover_id)

    @staticmethod
    def empty() -> HandoverPairs:
        z = np.zeros(0, dtype=np.int64)
        return HandoverPairs(z, z, z)


@dataclass(frozen=True)
class GraphConfig:
    """Which graph to build. ``single_arm`` is the arm the ``single`` planner keeps.
    ``travel_scale`` (radians) normalises joint travel; None = the largest travel of the build."""

    planner: Planner = "auto"
    single_arm: int = RIGHT
    allow_cross_arm_table_regrasp: bool = False
    min_tie: float = 0.01
    travel_scale: float | None = None
    # the base cost of each edge kind (TABLE, TRANSFER, HANDOVER, DIRECT): BASE_COST, one per
    # regrasp or hand-over (the paper's); :func:`time_costs` weighs them by execution time
    kind_cost: tuple[float, float, float, float] = (0.5, 0.0, 1.0, 0.0)

    def __post_init__(self) -> None:
        c = self.kind_cost
        steps = np.asarray(c, dtype=np.float64) / COST_STEP
        if (
            len(c) != 4
            or not np.all(np.isfinite(steps))
            or min(c) < 0
            or c[0] <= 0
            or c[2] <= 0
            or np.abs(steps - np.round(steps)).max() > 1e-9
        ):
            raise ValueError(
                f"kind_cost {tuple(c)}: four costs >= 0 (TABLE, TRANSFER, HANDOVER, DIRECT), "
                f"multiples of {COST_STEP}, a table regrasp's and a hand-over's > 0"
            )
        if self.planner not in PLANNERS:
            raise ValueError(f"unknown planner '{self.planner}'; planners are: {PLANNERS}")
        if self.single_arm not in ARMS:
            raise ValueError(f"single_arm must be 0 (right) or 1 (left), got {self.single_arm}")
        if not 0.0 < self.min_tie <= 1.0:
            raise ValueError(f"min_tie must be in (0, 1], got {self.min_tie}")

    @property
    def base_cost(self) -> FloatArray:
        """(4,) the base cost of each :class:`EdgeKind`."""
        return np.asarray(self.kind_cost, dtype=np.float64)

    @property
    def tie_scale(self) -> float:
        """The tie-breaks' scale: 1 with the default costs (their sum stays below 1/2, a count
        apart); ``2 COST_STEP`` otherwise, so that it stays below ``COST_STEP``, the least
        difference of two paths' base costs, and ties still never change the best base cost."""
        return 1.0 if self.counts else 2.0 * COST_STEP

    @property
    def counts(self) -> bool:
        """Whether a path's cost counts its regrasps + hand-overs (the default costs), so that
        ``floor(path_cost)`` is that count (:mod:`pipeline.regrasp.super_graph`)."""
        return tuple(self.kind_cost) == tuple(BASE_COST.tolist())

    @property
    def arms(self) -> tuple[int, ...]:
        """The arms whose nodes the graph holds."""
        return (self.single_arm,) if self.planner == "single" else ARMS


def arm_codes(names: object) -> IntArray:
    """(n,) int64 arm codes (0 right, 1 left) of the ``arm`` column of ``ikcd`` /
    ``handover_grasps`` ("right" / "left" strings)."""
    arr = np.asarray(names, dtype=object).astype(str)
    bad = sorted(set(arr.tolist()) - set(ARM_NAMES))
    if bad:
        raise ValueError(f"unknown arm name(s) {bad}; arms are: {list(ARM_NAMES)}")
    return (arr == ARM_NAMES[LEFT]).astype(np.int64)


# prepare_inputs' result: (table, handover, pair_left, pair_right, G)
Prepared = tuple[Grips, Grips, IntArray, IntArray, int]


def prepare_inputs(
    table: Grips,
    handover: Grips | None,
    pairs: HandoverPairs | None,
    config: GraphConfig,
    n_grasps: int | None,
) -> Prepared:
    """Clean the inputs for :func:`pipeline.regrasp.super_graph.build_super_graph`.

    Keeps what the planner uses (single: one arm, no hand-overs), sorts grips by
    (arm, pose, grasp) dropping duplicates (first row kept), drops pairs naming an infeasible grip
    and hand-over grips in no pair. Returns (table, handover, pair_left, pair_right, G) with
    pair_left/right (n_pairs,) int64 row indices into the returned hand-over grips.
    """
    handover = handover if handover is not None else Grips.empty()
    pairs = pairs if pairs is not None else HandoverPairs.empty()
    g = _n_grasps(table, handover, pairs, n_grasps)
    table, handover, pairs = _select_planner(table, handover, pairs, config)
    table, handover = _unique_grips(table, g), _unique_grips(handover, g)
    handover, pair_l, pair_r = _paired_hgrips(handover, pairs, g)
    return table, handover, pair_l, pair_r, g


def _n_grasps(table: Grips, handover: Grips, pairs: HandoverPairs, n_grasps: int | None) -> int:
    cols = [table.grasp_id, handover.grasp_id, pairs.grasp_left, pairs.grasp_right]
    seen = max((int(c.max()) + 1 for c in cols if len(c)), default=1)
    if n_grasps is None:
        return seen
    if n_grasps < seen:
        raise ValueError(f"n_grasps = {n_grasps} but grasp id {seen - 1} occurs in the inputs")
    return int(n_grasps)


def input_selection(config: GraphConfig) -> int | None:
    """What of the inputs a planner keeps: the single planner its arm, the others (None) both
    arms and the hand-overs; planners with the same selection have the same
    :func:`prepare_inputs`."""
    return config.single_arm if config.planner == "single" else None


def _select_planner(
    table: Grips, handover: Grips, pairs: HandoverPairs, config: GraphConfig
) -> tuple[Grips, Grips, HandoverPairs]:
    """Drop what the planner does not use (the other arm and hand-overs for single)."""
    arm = input_selection(config)
    if arm is not None:
        return table.take(table.arm == arm), Grips.empty(), HandoverPairs.empty()
    return table, handover, pairs


def _grip_key(arm: IntArray, pose: IntArray, grasp: IntArray, g: int) -> IntArray:
    """Packed (arm, pose, grasp) int64 key, sorted like the tuple."""
    return ((arm << 31) + pose) * g + grasp


def _unique_grips(grips: Grips, g: int) -> Grips:
    """Rows sorted by (arm, pose, grasp), duplicates dropped (the first row is kept)."""
    key = _grip_key(grips.arm, grips.pose_id, grips.grasp_id, g)
    _, first = np.unique(key, return_index=True)
    return grips.take(first)


# hand-over pairs are processed in chunks of this many rows: a pair's temporaries (keys, legs,
# holds, costs: each an int64 or float64) are per chunk, not per graph (10^8 pairs at the
# paper's scale); the results do not depend on it
PAIR_CHUNK = 1 << 22


def pair_chunks(n: int) -> list[slice]:
    """Slices of ``0 .. n`` of at most :data:`PAIR_CHUNK` rows."""
    return [slice(i, min(i + PAIR_CHUNK, n)) for i in range(0, n, PAIR_CHUNK)]


def _paired_hgrips(
    handover: Grips, pairs: HandoverPairs, g: int
) -> tuple[Grips, IntArray, IntArray]:
    """Keep hand-over grips in at least one valid pair; return them and each pair's (left, right)
    row index into the kept grips, pairs unique and sorted by (handover_id, left, right)."""
    keys = _grip_key(handover.arm, handover.pose_id, handover.grasp_id, g)  # sorted (unique)
    m = max(len(keys), 1)
    pair_key, k = np.empty(len(pairs), dtype=np.int64), 0
    for rows in pair_chunks(len(pairs)):
        n = rows.stop - rows.start
        h = pairs.handover_id[rows].astype(np.int64)
        kl = _grip_key(np.full(n, LEFT), h, pairs.grasp_left[rows].astype(np.int64), g)
        kr = _grip_key(np.full(n, RIGHT), h, pairs.grasp_right[rows].astype(np.int64), g)
        il, ir = _lookup(keys, kl), _lookup(keys, kr)
        ok = (il >= 0) & (ir >= 0)
        got = il[ok] * m + ir[ok]
        pair_key[k : k + len(got)] = got
        k += len(got)
    pair_key = pair_key[:k]
    if not _increasing(pair_key):  # the handover stage writes them sorted and unique
        pair_key = np.unique(pair_key)
    il, ir = np.divmod(pair_key, m)
    del pair_key
    used = np.zeros(len(keys), dtype=bool)
    used[il] = used[ir] = True
    new_index = np.cumsum(used) - 1
    for rows in pair_chunks(len(il)):
        il[rows], ir[rows] = new_index[il[rows]], new_index[ir[rows]]
    # sorted by il (so by its pose: keys are sorted by (arm, pose, grasp)), then ir: the order
    # of (pose, left, right) already, which lexsort (stable) would leave as it is
    return handover.take(used), il, ir


def _increasing(a: IntArray) -> bool:
    """Strictly increasing (then np.unique would return ``a`` itself)."""
    return bool(np.all(a[1:] > a[:-1]))


def _lookup(sorted_keys: IntArray, keys: IntArray) -> IntArray:
    """Index of each key in ``sorted_keys`` or -1: (k,) int64."""
    if not len(sorted_keys):
        return -np.ones(len(keys), dtype=np.int64)
    pos = np.clip(np.searchsorted(sorted_keys, keys), 0, len(sorted_keys) - 1)
    return np.where(sorted_keys[pos] == keys, pos, -1)
