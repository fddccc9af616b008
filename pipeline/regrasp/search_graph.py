"""The search graph: the super graph with its grip and hgrip nodes contracted away.

At the paper's scale the compact super graph has ~3 * 10^5 nodes and ~10^6 arcs (most of them
hand-over grips); stacking a query onto it and running Dijkstra takes ~0.1 s + ~0.08 s
(``benchmarks/graph.py``), while its hubs are ~10^3 nodes. A grip(a, p, g) has exactly two
neighbours, rest(a, p) and hold(a, g), so it becomes one arc hold(a, g)—rest(a, p) of cost
``0.5 + ties`` (exact). A hand-over pair becomes an arc hold(left, g)—hold(right, g') of cost
``1 + ties``; pairs of equal (g, g') at different hand-over poses collapse to their cheapest one.
Base counts are exact; ties are exact except for two hand-overs in a row at one hand-over pose,
which the contracted graph prices with two extra hold legs.

Per-query nodes have reserved slots (start/goal per (arm, grasp), rest hubs at the initial and
goal poses) and their arcs are built once with cost ``BIG``; a query writes its costs into a copy
of the (small) data array, so the CSR structure is never copied or rebuilt per query.

Every contracted edge keeps its *witness*: the compact edge ids (1 to 3) it stands for, so a path
expands back to super-graph nodes and edges, and a blocked compact edge
(:meth:`SearchGraph.without_edges`) disables exactly the contracted arcs that use it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from pipeline.regrasp.kinds import pair_chunks
from pipeline.regrasp.super_graph import (
    FloatArray,
    IntArray,
    QueryEdge,
    SuperGraph,
    query_edge_id,
)

# hand-over groups are ranked over a presence table of hold x hold cells up to this many cells
# (or this many per pair), else sorted (np.unique); both give the same groups
DENSE_CELLS = 1 << 22
DENSE_PER_PAIR = 4
BIG = 1e9  # cost of a disabled arc; search stops at LIMIT, so such arcs are never taken
LIMIT = BIG / 2


@dataclass(frozen=True)
class SearchGraph:
    """Contracted CSR over hubs and query slots (contracted id = compact id - ``graph.hub0``).

    Contracted edges (K,): ``cedge_u``, ``cedge_v`` int64 contracted ids, ``cedge_cost`` float64
    (offline cost; BIG for query slots and blocked edges), ``cedge_witness`` (K, 3) int64 compact
    edge ids from u to v (-1 padded). Arcs (2K,) in CSR order: ``indptr``, ``indices``,
    ``arc_cedge``. ``qedge_cedge`` (Q,): contracted edge of each per-query edge id - E, or -1.
    ``pair_group`` (n_pairs,): contracted hand-over edge of each pair (minus the grip edges).
    ``blocked``: (E + Q,) bool, removed compact and per-query edges.
    """

    graph: SuperGraph
    cedge_u: IntArray
    cedge_v: IntArray
    cedge_cost: FloatArray
    cedge_witness: IntArray
    indptr: IntArray
    indices: IntArray
    arc_cedge: IntArray
    qedge_cedge: IntArray
    pair_group: IntArray
    n_offline_cedges: int
    blocked: NDArray[np.bool_]

    @property
    def n_nodes(self) -> int:
        """Contracted nodes: the hubs (rests, holds) and the query slots."""
        return self.graph.n_rest + self.graph.n_hold + self.graph.n_slots

    @property
    def n_arcs(self) -> int:
        """2K: the CSR's arcs (both directions of every contracted edge)."""
        return len(self.indices)

    def csr(self, cedge_cost: FloatArray | None = None) -> sp.csr_array:
        """The CSR with per-edge costs ``cedge_cost`` (K,) (default: offline costs).

        Shares ``indices`` and ``indptr``; only the (2K,) data array is new.
        """
        cost = self.cedge_cost if cedge_cost is None else cedge_cost
        n = self.n_nodes
        return sp.csr_array((cost[self.arc_cedge], self.indices, self.indptr), shape=(n, n))

    def arc_of(self, u: int, v: int) -> int:
        """Contracted edge of the arc u -> v."""
        lo, hi = self.indptr[u], self.indptr[u + 1]
        pos = lo + int(np.searchsorted(self.indices[lo:hi], v))
        if pos >= hi or self.indices[pos] != v:
            raise KeyError(f"no arc {u} -> {v} in the search graph")
        return int(self.arc_cedge[pos])

    def witness(self, u: int, v: int) -> list[int]:
        """Compact edge ids of the arc u -> v, in walking order."""
        c = self.arc_of(u, v)
        w = [int(e) for e in self.cedge_witness[c] if e >= 0]
        return w if self.cedge_u[c] == u else w[::-1]

    def without_edges(self, edge_ids: IntArray | list[int]) -> SearchGraph:
        """A copy with compact (or per-query) edges removed, e.g. after a blocked motion.

        Contracted edges using a removed edge are disabled; hand-over groups fall back to their
        next cheapest pair. Cost O(K + pairs); the CSR structure is shared. Exact w.r.t. the
        compact graph except one case: blocking an hgrip's hold leg disables every pair of that
        hgrip, so it also forbids two hand-overs in a row through it at its pose (the compact
        graph could still pass through it), i.e. it removes the hand-over grip.
        """
        blocked = self.blocked.copy()
        blocked[np.asarray(edge_ids, dtype=np.int64)] = True
        cost, witness = _offline_costs(self.graph, self.pair_group, blocked)
        k = self.n_offline_cedges
        return replace(
            self,
            cedge_cost=np.concatenate([cost, self.cedge_cost[k:]]),
            cedge_witness=np.concatenate([witness, self.cedge_witness[k:]]),
            blocked=blocked,
        )


def contract(graph: SuperGraph) -> SearchGraph:
    """Build the search graph of ``graph``: grip arcs, hand-over arcs and query-slot arcs."""
    grip_u, grip_v = _grip_cedges(graph)
    pair_group, hand_u, hand_v = _handover_groups(graph)
    slot_u, slot_v, slot_q = _slot_cedges(graph)
    u = np.concatenate([grip_u, hand_u, slot_u])
    v = np.concatenate([grip_v, hand_v, slot_v])
    n_grip, n_hand = len(grip_u), len(hand_u)
    qedge_cedge = -np.ones(graph.n_query_edges, dtype=np.int64)
    qedge_cedge[slot_q - graph.n_edges] = n_grip + n_hand + np.arange(len(slot_q))
    blocked = np.zeros(graph.n_edges + graph.n_query_edges, dtype=bool)
    n = graph.n_rest + graph.n_hold + graph.n_slots
    indptr, indices, arc_cedge = _csr_structure(u, v, n)
    cost, witness = _offline_costs(graph, pair_group, blocked)
    witness = np.concatenate([witness, np.zeros((len(slot_q), 3), np.int64) - 1])
    witness[n_grip + n_hand :, 0] = slot_q
    cost = np.concatenate([cost, np.full(len(slot_q), BIG)])
    return SearchGraph(
        graph=graph,
        cedge_u=u,
        cedge_v=v,
        cedge_cost=cost,
        cedge_witness=witness,
        indptr=indptr,
        indices=indices,
        arc_cedge=arc_cedge,
        qedge_cedge=qedge_cedge,
        pair_group=pair_group,
        n_offline_cedges=n_grip + n_hand,
        blocked=blocked,
    )


def _grip_edges(graph: SuperGraph) -> tuple[IntArray, IntArray]:
    """TABLE and TRANSFER edge ids of the grips that have a rest hub (none for dual)."""
    e_table = np.arange(graph.n_table_edges)
    return e_table, graph.n_table_edges + e_table


def _grip_cedges(graph: SuperGraph) -> tuple[IntArray, IntArray]:
    """Contracted (hold, rest) of every grip with a rest hub: (n_table_edges,) int64 each."""
    e_table, e_tr = _grip_edges(graph)
    return graph.edge_dst[e_tr] - graph.hub0, graph.edge_dst[e_table] - graph.hub0


def _n_pairs(graph: SuperGraph) -> int:
    return graph.n_edges - graph.e_handover0


def _pair_legs(
    graph: SuperGraph, rows: slice | IntArray | None = None
) -> tuple[IntArray, IntArray, IntArray]:
    """For the hand-over edges ``rows`` (a slice or indices, default all; row i is the i-th
    hand-over edge): their ids and the TRANSFER edge ids of their left and right hgrip."""
    tr_h, hand0 = graph.e_transfer_hgrip0, graph.e_handover0
    if rows is None:
        rows = slice(0, _n_pairs(graph))
    if isinstance(rows, slice):
        e_hand = hand0 + np.arange(rows.start, rows.stop, dtype=np.int64)
    else:
        e_hand = hand0 + np.asarray(rows, dtype=np.int64)
    first_hgrip = graph.n_grip  # hgrip node i's TRANSFER edge is tr_h + (i - first_hgrip)
    e_l = tr_h + graph.edge_src[e_hand] - first_hgrip
    return e_hand, e_l, tr_h + graph.edge_dst[e_hand] - first_hgrip


def _pair_holds(graph: SuperGraph, rows: slice) -> tuple[IntArray, IntArray]:
    """Contracted hold hubs (left, right) of the hand-over edges ``rows``."""
    _, e_l, e_r = _pair_legs(graph, rows)
    return graph.edge_dst[e_l] - graph.hub0, graph.edge_dst[e_r] - graph.hub0


def _handover_groups(graph: SuperGraph) -> tuple[IntArray, IntArray, IntArray]:
    """Group hand-over pairs by (hold_left, hold_right): group of each pair, groups' u and v.

    Groups are numbered in (hold_left, hold_right) order. Every hgrip's hub is a hold hub
    (contracted ids ``n_rest ..``), so with H holds a group is one of H^2 cells: a presence
    table over the cells ranks them without sorting the pairs (np.unique's order, its
    temporaries per chunk); a table larger than the pairs falls back to np.unique."""
    n, lo, h = _n_pairs(graph), graph.n_rest, graph.n_hold
    width = max(graph.n_rest + graph.n_hold, 1)
    if h * h > max(DENSE_PER_PAIR * n, DENSE_CELLS):
        hold_l, hold_r = _pair_holds(graph, slice(0, n))
        keys, group = np.unique(hold_l * width + hold_r, return_inverse=True)
        return group.astype(np.int64), keys // width, keys % width
    seen = np.zeros(h * h, dtype=bool)
    for rows in pair_chunks(n):
        hold_l, hold_r = _pair_holds(graph, rows)
        seen[(hold_l - lo) * h + (hold_r - lo)] = True
    rank = np.cumsum(seen, dtype=np.int64) - 1
    group = np.empty(n, dtype=np.int64)
    for rows in pair_chunks(n):
        hold_l, hold_r = _pair_holds(graph, rows)
        group[rows] = rank[(hold_l - lo) * h + (hold_r - lo)]
    cells = np.flatnonzero(seen)
    return group, cells // h + lo, cells % h + lo


def _slot_cedges(graph: SuperGraph) -> tuple[IntArray, IntArray, IntArray]:
    """Query-slot contracted edges (u, v, per-query edge id) for every (arm, grasp) of the graph."""
    g = graph.n_grasps
    arm = np.repeat(np.asarray(graph.config.arms, dtype=np.int64), g)
    grasp = np.tile(np.arange(g), len(graph.config.arms))
    hold = graph.hold_of[arm, grasp]
    has_hold = hold >= 0
    s, t = graph.start_node(arm, grasp), graph.goal_node(arm, grasp)
    parts = [
        (s[has_hold], hold[has_hold], arm[has_hold], grasp[has_hold], QueryEdge.START_HOLD),
        (t[has_hold], hold[has_hold], arm[has_hold], grasp[has_hold], QueryEdge.GOAL_HOLD),
        (s, t, arm, grasp, QueryEdge.DIRECT),
        (s, graph.rest_init_node(arm), arm, grasp, QueryEdge.START_REST),
        (t, graph.rest_goal_node(arm), arm, grasp, QueryEdge.GOAL_REST),
    ]
    u = np.concatenate([p[0] for p in parts]) - graph.hub0
    v = np.concatenate([p[1] for p in parts]) - graph.hub0
    q = np.concatenate([query_edge_id(graph, p[2], p[3], p[4]) for p in parts])
    return u.astype(np.int64), v.astype(np.int64), q.astype(np.int64)


def _offline_costs(
    graph: SuperGraph, pair_group: IntArray, blocked: NDArray[np.bool_]
) -> tuple[FloatArray, IntArray]:
    """Costs and witnesses of the grip and hand-over contracted edges under ``blocked``."""
    cost, tie = graph.edge_cost, graph.edge_tie
    e_table, e_tr = _grip_edges(graph)
    grip_cost = cost[e_tr] + cost[e_table]
    grip_cost[blocked[e_tr] | blocked[e_table]] = BIG
    grip_w = np.stack([e_tr, e_table, -np.ones(len(e_tr), np.int64)], axis=1)

    n = _n_pairs(graph)
    pair_cost = np.empty(n)
    for rows in pair_chunks(n):
        e_hand, e_l, e_r = _pair_legs(graph, rows)
        c = cost[e_hand] + tie[e_l] + tie[e_r]
        c[blocked[e_hand] | blocked[e_l] | blocked[e_r]] = BIG
        pair_cost[rows] = c
    best = _first_min(pair_group, pair_cost)
    hand_cost = pair_cost[best]
    hand_w = np.stack(_pair_legs(graph, best), axis=1)[:, [1, 0, 2]]
    return np.concatenate([grip_cost, hand_cost]), np.concatenate([grip_w, hand_w]).astype(np.int64)


def _first_min(group: IntArray, cost: FloatArray) -> IntArray:
    """Per group 0..k-1 (each non-empty), the first row of least cost: the first row of each
    group in ``np.lexsort((cost, group))`` (stable), without sorting millions of pairs."""
    k = int(group.max()) + 1 if len(group) else 0
    least = np.full(k, np.inf)
    np.minimum.at(least, group, cost)
    first = np.full(k, len(group), dtype=np.int64)
    for rows in pair_chunks(len(group)):
        g = group[rows]
        hit = np.flatnonzero(cost[rows] == least[g])
        np.minimum.at(first, g[hit], rows.start + hit)
    return first


def _csr_structure(u: IntArray, v: IntArray, n: int) -> tuple[IntArray, IntArray, IntArray]:
    """CSR structure of both arcs of each edge: indptr (n+1,), indices (2K,), arc_cedge (2K,).
    Edges must be unique unordered pairs."""
    k = len(u)
    rows, cols = np.concatenate([u, v]), np.concatenate([v, u])
    cedge = np.concatenate([np.arange(k), np.arange(k)])
    order = np.lexsort((cols, rows))
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
    return indptr, cols[order].astype(np.int64), cedge[order]
