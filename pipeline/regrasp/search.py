"""Online search: connect G_i and G_g to the super graph and find the fewest regrasps + hand-overs.

Per query (the paper's five connections, for every arm of the graph):

- ``start(a, g) — goal(a, g)`` (DIRECT): the same arm and grasp are feasible at both poses;
- ``start(a, g) — hold(a, g)`` and ``hold(a, g) — goal(a, g)`` (TRANSFER, cost 0): G_i and G_g
  joined to the arms' graphs;
- ``start(a, g) — rest_init — start(a, g')`` and the same at the goal (TABLE, 0.5 + 0.5): G_i's and
  G_g's own transit cliques, a regrasp at the initial or goal pose. On by default for ``single``
  and ``auto``, off for ``dual`` (see :mod:`pipeline.regrasp.super_graph`).

A condition (``ir-gr``, ``il-gl``, ``ir-gl``, ``il-gr``) restricts the arm of the first pick (the
search's sources) and of the final place (its targets); every start/goal node stays in the graph
as a possible waypoint (the object may be put down at the initial or goal pose mid-plan).
``single`` supports only ``ir-gr`` (right graph) and ``il-gl`` (left graph).

The search is a multi-source Dijkstra (``scipy.sparse.csgraph``) on the contracted search graph
(:mod:`pipeline.regrasp.search_graph`); query costs are written into a copy of its data array only.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from pipeline.regrasp.blacklist import (
    Blacklist,
    arrivals,
    departures,
    expand_restricted,
    restricted_csr,
    step_transitions,
)
from pipeline.regrasp.kinds import Prepared, input_selection, prepare_inputs
from pipeline.regrasp.search_graph import LIMIT, SearchGraph, contract
from pipeline.regrasp.steps import Step, path_steps
from pipeline.regrasp.super_graph import (
    ARMS,
    LEFT,
    REST_KINDS,
    RIGHT,
    EdgeKind,
    FloatArray,
    GraphConfig,
    Grips,
    HandoverPairs,
    IntArray,
    NodeKind,
    QueryEdge,
    SuperGraph,
    build_from_prepared,
    edge_endpoints,
    normalised_tie,
    query_edge_id,
)
from pipeline.vocab import DISCONNECTED, NO_GOAL_GRASP, NO_START_GRASP, NOT_APPLICABLE

# the start and goal arm codes of each condition (pipeline.vocab.CONDITIONS)
CONDITIONS: dict[str, tuple[tuple[int, ...], tuple[int, ...]]] = {
    "ir-gr": ((RIGHT,), (RIGHT,)),
    "il-gl": ((LEFT,), (LEFT,)),
    "ir-gl": ((RIGHT,), (LEFT,)),
    "il-gr": ((LEFT,), (RIGHT,)),
}


@dataclass(frozen=True)
class Query:
    """One task's partial graphs: grips feasible at the initial pose (G_i) and at the goal (G_g).

    start_arm, start_grasp: (n,) int; goal_arm, goal_grasp: (m,) int; start_q (n, dof) and
    goal_q (m, dof) float64 radians, optional (tie-break only). Duplicates keep the first row.
    """

    start_arm: IntArray
    start_grasp: IntArray
    goal_arm: IntArray
    goal_grasp: IntArray
    start_q: FloatArray | None = None
    goal_q: FloatArray | None = None

    def __post_init__(self) -> None:
        for name in ("start_arm", "start_grasp", "goal_arm", "goal_grasp"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=np.int64))
        for side in ("start", "goal"):
            arm, grasp = getattr(self, f"{side}_arm"), getattr(self, f"{side}_grasp")
            if arm.shape != grasp.shape or arm.ndim != 1:
                raise ValueError(f"Query: {side}_arm and {side}_grasp must be (n,) of one length")
            if len(arm) and (arm.min() < 0 or arm.max() > 1 or grasp.min() < 0):
                raise ValueError(f"Query: {side} arms must be 0 or 1 and grasps >= 0")
            q = getattr(self, f"{side}_q")
            if q is not None:
                object.__setattr__(self, f"{side}_q", np.asarray(q, dtype=np.float64))


@dataclass(frozen=True)
class QueryEdges:
    """Per-query edges in compact ids: edge_id (>= E), src, dst, kind, cost: (k,) each."""

    edge_id: IntArray
    src: IntArray
    dst: IntArray
    kind: IntArray
    cost: FloatArray


@dataclass(frozen=True)
class PlanResult:
    """A plan, or why there is none (``success`` False, ``failure`` one of the constants above).

    nodes: (k,) int64 compact node ids of the path (query slots included), edges: (k-1,) int64
    compact edge ids (per-query ones >= E) -- what :meth:`SearchGraph.without_edges` takes.
    timings: wall seconds, ``connect_s`` (the five connections and their costs: the paper's SG)
    and ``search_s`` (Dijkstra and path expansion).
    """

    success: bool
    failure: str | None = None
    path_cost: float = float("inf")
    n_regrasp: int = 0
    n_handover: int = 0
    arms_used: tuple[int, ...] = ()
    steps: tuple[Step, ...] = ()
    nodes: IntArray = field(default_factory=lambda: np.zeros(0, np.int64))
    edges: IntArray = field(default_factory=lambda: np.zeros(0, np.int64))
    timings: dict[str, float] = field(default_factory=dict)


def condition_arms(
    condition: str | None, graph: SuperGraph
) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
    """(start arms, goal arms) of a condition, or None if the graph cannot serve it."""
    if condition is None:
        return graph.config.arms, graph.config.arms
    if condition not in CONDITIONS:
        raise ValueError(f"unknown condition '{condition}'; conditions are: {list(CONDITIONS)}")
    arms = CONDITIONS[condition]
    if not set(arms[0] + arms[1]) <= set(graph.config.arms):
        return None
    return arms


def query_edges(graph: SuperGraph, query: Query, partial_regrasp: bool | None = None) -> QueryEdges:
    """The five connections of ``query`` for the arms of ``graph`` (compact ids, costs).

    partial_regrasp: make G_i's and G_g's transit cliques (None: off for dual, on otherwise).
    """
    if partial_regrasp is None:
        partial_regrasp = graph.config.planner != "dual"
    s_arm, s_g, s_q = _side(graph, query.start_arm, query.start_grasp, query.start_q)
    t_arm, t_g, t_q = _side(graph, query.goal_arm, query.goal_grasp, query.goal_q)
    parts = [
        _hold_edges(graph, s_arm, s_g, s_q, QueryEdge.START_HOLD),
        _hold_edges(graph, t_arm, t_g, t_q, QueryEdge.GOAL_HOLD),
        _direct_edges(graph, (s_arm, s_g, s_q), (t_arm, t_g, t_q)),
    ]
    if partial_regrasp:
        parts.append(_rest_edges(graph, s_arm, s_g, s_q, QueryEdge.START_REST))
        parts.append(_rest_edges(graph, t_arm, t_g, t_q, QueryEdge.GOAL_REST))
    eid = np.concatenate([p[0] for p in parts]).astype(np.int64)
    dist = np.concatenate([p[1] for p in parts])
    src, dst, kind = edge_endpoints(graph, eid)
    cost = graph.config.base_cost[kind] + normalised_tie(dist, graph)
    return QueryEdges(eid, src, dst, kind, cost)


def query_csr(
    search_graph: SearchGraph, query: Query, partial_regrasp: bool | None = None
) -> sp.csr_array:
    """The search graph's CSR (contracted ids) with ``query``'s connections written in, as
    :func:`plan` searches it; for callers that run their own searches (e.g. counting paths)."""
    qe = query_edges(search_graph.graph, query, partial_regrasp)
    return search_graph.csr(_query_costs(search_graph, qe))


def plan(
    search_graph: SearchGraph,
    query: Query,
    condition: str | None = None,
    partial_regrasp: bool | None = None,
    blacklist: Blacklist | None = None,
) -> PlanResult:
    """Fewest regrasps + hand-overs from G_i to G_g (ties: joint travel); never raises for an
    infeasible task, returns ``PlanResult(success=False, failure=...)`` instead.

    blacklist: Alg. 1's blacklisted transitions (:mod:`pipeline.regrasp.blacklist`), honoured
    exactly during the search; a task whose every start (goal) grip is blacklisted is
    ``disconnected``.
    """
    graph = search_graph.graph
    arms = condition_arms(condition, graph)
    if arms is None:
        return PlanResult(False, NOT_APPLICABLE)
    sources = _endpoint_nodes(graph, query.start_arm, query.start_grasp, arms[0], graph.start_node)
    targets = _endpoint_nodes(graph, query.goal_arm, query.goal_grasp, arms[1], graph.goal_node)
    if not len(sources):
        return PlanResult(False, NO_START_GRASP)
    if not len(targets):
        return PlanResult(False, NO_GOAL_GRASP)
    t0 = time.perf_counter()
    if blacklist and blacklist.removed:
        search_graph = search_graph.without_edges(sorted(blacklist.removed))
    if blacklist:
        sources = sources[~np.isin(sources, list(blacklist.sources))]
        targets = targets[~np.isin(targets, list(blacklist.targets))]
        if not len(sources) or not len(targets):
            return PlanResult(False, DISCONNECTED, timings={"connect_s": 0.0, "search_s": 0.0})
    cost_k = _query_costs(search_graph, query_edges(graph, query, partial_regrasp))
    restricted = None
    if blacklist and (blacklist.turns or blacklist.exits or blacklist.entries):
        restricted = restricted_csr(search_graph, cost_k, blacklist)
        csr = restricted.csr
    else:
        csr = search_graph.csr(cost_k)
    t1 = time.perf_counter()
    hub0 = graph.hub0
    dist, pred, _ = dijkstra(
        csr, indices=sources - hub0, return_predecessors=True, min_only=True, limit=LIMIT
    )
    best = int(np.argmin(dist[targets - hub0]))
    cost = float(dist[targets[best] - hub0])
    if not np.isfinite(cost):
        timings = {"connect_s": t1 - t0, "search_s": time.perf_counter() - t1}
        return PlanResult(False, DISCONNECTED, timings=timings)
    path = _walk(pred, int(targets[best] - hub0))
    if restricted is None:
        nodes, edges = _expand(search_graph, path)
    else:
        nodes, edges = expand_restricted(search_graph, restricted, path)
    timings = {"connect_s": t1 - t0, "search_s": time.perf_counter() - t1}
    return replace(_result(search_graph, nodes, edges, cost), timings=timings)


def replan(
    search_graph: SearchGraph,
    query: Query,
    blacklist: Blacklist,
    condition: str | None = None,
    partial_regrasp: bool | None = None,
) -> PlanResult:
    """Alg. 1's inner step: search again with the query's blacklisted transitions."""
    return plan(search_graph, query, condition, partial_regrasp, blacklist)


def build_search_graphs(
    table: Grips,
    handover: Grips | None = None,
    pairs: HandoverPairs | None = None,
    allow_cross_arm_table_regrasp: bool = False,
    n_grasps: int | None = None,
    kind_cost: tuple[float, float, float, float] | None = None,
) -> dict[str, SearchGraph]:
    """Search graphs of all planners: ``single-right``, ``single-left``, ``dual``, ``auto``
    (``kind_cost``: the edge kinds' costs, :attr:`GraphConfig.kind_cost`; None: the paper's)."""
    cross = allow_cross_arm_table_regrasp
    c = {} if kind_cost is None else {"kind_cost": tuple(kind_cost)}
    configs = {
        "single-right": GraphConfig("single", RIGHT, cross, **c),  # type: ignore[arg-type]
        "single-left": GraphConfig("single", LEFT, cross, **c),  # type: ignore[arg-type]
        "dual": GraphConfig("dual", allow_cross_arm_table_regrasp=cross, **c),  # type: ignore[arg-type]
        "auto": GraphConfig("auto", allow_cross_arm_table_regrasp=cross, **c),  # type: ignore[arg-type]
    }
    # dual and auto clean the same inputs (their pair lookup is most of a build): once, kept
    # until the last planner that uses them is built
    key = {name: input_selection(cfg) for name, cfg in configs.items()}
    last = {k: name for name, k in key.items()}
    prepared: dict[int | None, Prepared] = {}
    out = {}
    for name, cfg in configs.items():
        k = key[name]
        if k not in prepared:
            prepared[k] = prepare_inputs(table, handover, pairs, cfg, n_grasps)
        prep = prepared.pop(k) if last[k] == name else prepared[k]
        graph = build_from_prepared(prep, cfg)
        del prep
        out[name] = contract(graph)
    return out


def graph_key(planner: str, condition: str | None) -> str:
    """The search graph a planner of Table II uses under a condition (``single`` under ir-gl
    and il-gr has none: :data:`NOT_APPLICABLE`, and this names the start arm's graph)."""
    if planner != "single":
        return planner
    if condition is None:
        raise ValueError("the single planner needs a condition (its arm)")
    start, _ = CONDITIONS[condition]
    return f"single-{'right' if start == (RIGHT,) else 'left'}"


def plan_with(
    graphs: Mapping[str, SearchGraph],
    planner: str,
    condition: str,
    query: Query,
    partial_regrasp: bool | None = None,
) -> PlanResult:
    """Plan with a planner of Table II (``single``, ``dual``, ``auto``) under a condition."""
    if planner == "single":
        start, goal = CONDITIONS[condition]
        if start != goal:
            return PlanResult(False, NOT_APPLICABLE)
    return plan(graphs[graph_key(planner, condition)], query, condition, partial_regrasp)


def augmented_csr(graph: SuperGraph, qe: QueryEdges) -> sp.csr_array:
    """(N + M, N + M) CSR of the whole compact graph plus one query, by block stacking.

    A reference implementation (it copies the big CSR): tests compare it with :func:`plan`,
    benchmarks time it.
    """
    n, m = graph.n_nodes, graph.n_slots
    to_hub = qe.dst < n  # start/goal -- hold; the rest join two query slots
    b = sp.csr_array((qe.cost[to_hub], (qe.dst[to_hub], qe.src[to_hub] - n)), shape=(n, m))
    s, d, c = qe.src[~to_hub] - n, qe.dst[~to_hub] - n, qe.cost[~to_hub]
    dd = sp.csr_array((np.r_[c, c], (np.r_[s, d], np.r_[d, s])), shape=(m, m))
    return sp.csr_array(sp.block_array([[graph.csr(), b], [b.T, dd]], format="csr"))


def compact_cost(
    graph: SuperGraph,
    query: Query,
    condition: str | None = None,
    partial_regrasp: bool | None = None,
) -> float:
    """Best path cost on the uncontracted graph (:func:`augmented_csr`); inf if none."""
    arms = condition_arms(condition, graph)
    if arms is None:
        return float("inf")
    src = _endpoint_nodes(graph, query.start_arm, query.start_grasp, arms[0], graph.start_node)
    dst = _endpoint_nodes(graph, query.goal_arm, query.goal_grasp, arms[1], graph.goal_node)
    if not len(src) or not len(dst):
        return float("inf")
    csr = augmented_csr(graph, query_edges(graph, query, partial_regrasp))
    dist = dijkstra(csr, indices=src, min_only=True)
    return float(dist[dst].min())


# --- helpers ---------------------------------------------------------------------------------


def _side(
    graph: SuperGraph, arm: IntArray, grasp: IntArray, q: FloatArray | None
) -> tuple[IntArray, IntArray, FloatArray | None]:
    """Unique (arm, grasp) rows of one side that belong to the graph's arms (first row kept)."""
    if len(grasp) and grasp.max() >= graph.n_grasps:
        raise ValueError(
            f"query grasp id {int(grasp.max())} >= n_grasps = {graph.n_grasps}; "
            "build the graph with n_grasps = the grasp table's size"
        )
    keep = np.isin(arm, graph.config.arms)
    _, first = np.unique(arm[keep] * graph.n_grasps + grasp[keep], return_index=True)
    idx = np.flatnonzero(keep)[first]
    return arm[idx], grasp[idx], None if q is None else q[idx]


def _hold_edges(
    graph: SuperGraph, arm: IntArray, grasp: IntArray, q: FloatArray | None, kind: int
) -> tuple[IntArray, FloatArray]:
    """start/goal -- hold edges: ids and joint travel to the hold hub's mean q (NaN: no data)."""
    hold = graph.hold_of[arm, grasp]
    ok = hold >= 0
    dist = np.full(int(ok.sum()), np.nan)
    if q is not None and graph.hold_q is not None and q.shape[1] == graph.hold_q.shape[1]:
        hub_q = graph.hold_q[hold[ok] - (graph.hub0 + graph.n_rest)]
        dist = np.linalg.norm(q[ok] - hub_q, axis=1)
    return query_edge_id(graph, arm[ok], grasp[ok], kind), dist


def _direct_edges(
    graph: SuperGraph,
    start: tuple[IntArray, IntArray, FloatArray | None],
    goal: tuple[IntArray, IntArray, FloatArray | None],
) -> tuple[IntArray, FloatArray]:
    """start(a, g) -- goal(a, g) for every (a, g) feasible at both poses."""
    g = graph.n_grasps
    _, i, j = np.intersect1d(start[0] * g + start[1], goal[0] * g + goal[1], return_indices=True)
    sq, gq = start[2], goal[2]
    dist = np.full(len(i), np.nan)
    if sq is not None and gq is not None:
        dist = np.linalg.norm(sq[i] - gq[j], axis=1)
    return query_edge_id(graph, start[0][i], start[1][i], QueryEdge.DIRECT), dist


def _rest_edges(
    graph: SuperGraph, arm: IntArray, grasp: IntArray, q: FloatArray | None, kind: int
) -> tuple[IntArray, FloatArray]:
    """start/goal -- rest hub of that pose: travel to the arm's mean q at the pose."""
    dist = np.full(len(arm), np.nan)
    if q is not None and len(arm):
        mean = np.stack([q[arm == a].mean(axis=0) if np.any(arm == a) else q[0] for a in ARMS])
        dist = np.linalg.norm(q - mean[arm], axis=1)
    return query_edge_id(graph, arm, grasp, kind), dist


def _endpoint_nodes(
    graph: SuperGraph,
    arm: IntArray,
    grasp: IntArray,
    arms: tuple[int, ...],
    node_of: Callable[[IntArray, IntArray], IntArray],
) -> IntArray:
    """Compact slot ids of the start (or goal) grips whose arm is in ``arms``: (k,) int64."""
    a, g, _ = _side(graph, arm, grasp, None)
    keep = np.isin(a, arms)
    return np.asarray(node_of(a[keep], g[keep]), dtype=np.int64)


def _query_costs(search_graph: SearchGraph, qe: QueryEdges) -> FloatArray:
    """Contracted edge costs (K,) with this query's edges written in (blocked ones stay BIG)."""
    cost = search_graph.cedge_cost.copy()
    cedge = search_graph.qedge_cedge[qe.edge_id - search_graph.graph.n_edges]
    ok = (cedge >= 0) & ~search_graph.blocked[qe.edge_id]
    cost[cedge[ok]] = qe.cost[ok]
    return cost


def _walk(pred: IntArray, target: int) -> list[int]:
    """Contracted node path ending at ``target`` from Dijkstra predecessors."""
    path = [target]
    while pred[path[-1]] >= 0:
        path.append(int(pred[path[-1]]))
    return path[::-1]


def _expand(search_graph: SearchGraph, cpath: list[int]) -> tuple[IntArray, IntArray]:
    """Compact node ids (k,) and edge ids (k-1,) of a contracted path."""
    graph = search_graph.graph
    edges = [
        e for u, v in zip(cpath[:-1], cpath[1:], strict=True) for e in search_graph.witness(u, v)
    ]
    src, dst, _ = edge_endpoints(graph, np.asarray(edges, dtype=np.int64))
    nodes = [cpath[0] + graph.hub0]
    for s, d in zip(src, dst, strict=True):
        nodes.append(int(d) if s == nodes[-1] else int(s))
    if nodes[-1] != cpath[-1] + graph.hub0:
        raise AssertionError("path expansion did not end at the target")
    return np.asarray(nodes, dtype=np.int64), np.asarray(edges, dtype=np.int64)


def _result(search_graph: SearchGraph, nodes: IntArray, edges: IntArray, cost: float) -> PlanResult:
    graph = search_graph.graph
    info = graph.node_info(nodes)
    _, _, kind = edge_endpoints(graph, edges)
    config = np.isin(info["kind"], [NodeKind.GRIP, NodeKind.HGRIP, NodeKind.START, NodeKind.GOAL])
    blocks = step_transitions(search_graph, nodes, edges)
    return PlanResult(
        success=True,
        path_cost=cost,
        n_regrasp=int(np.isin(info["kind"], REST_KINDS).sum()),
        n_handover=int(np.sum(kind == EdgeKind.HANDOVER)),
        arms_used=tuple(int(a) for a in np.unique(info["arm"][config])),
        steps=_with_arrivals(search_graph, path_steps(info, edges, kind, blocks)),
        nodes=nodes,
        edges=edges,
    )


def _with_arrivals(search_graph: SearchGraph, steps: list[Step]) -> tuple[Step, ...]:
    """The steps, each transfer with its ``departure`` transition, and onto a table or goal
    grip with its ``arrival`` transition."""
    out = []
    for s in steps:
        if s.kind == "transfer":
            s = replace(s, departure=departures(search_graph, s.block))
            if s.at in ("table", "goal"):
                s = replace(s, arrival=arrivals(search_graph, s.block))
        out.append(s)
    return tuple(out)
