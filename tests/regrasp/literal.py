"""The paper's literal regrasp graph (networkx), as a test oracle for the compact super graph.

A node per feasible (arm, pose, grasp) at table poses (``("g", arm, pose, grasp)``) and hand-over
poses (``("h", arm, h, grasp)``), plus the query's G_i (``("s", arm, grasp)``) and G_g
(``("t", arm, grasp)``). Edges, weights in regrasp + hand-over units:

- transit clique (weight 1): all grips at one table pose, per arm (across both arms when
  cross-arm table regrasp is allowed); not for ``dual``;
- G_i's and G_g's own transit cliques (weight 1), when ``partial_regrasp``;
- transfer clique (weight 0): all grips, hand-over grips, start and goal nodes sharing
  (arm, grasp) -- this holds the connections G_i--G_x, G_g--G_x and G_i--G_g;
- hand-over edges (weight 1): collision-free pairs at one hand-over pose; a hand-over grip is a
  node only if it has a pair (the paper's G(G_l, G_o, G_r)).

(With unit weights on every edge, as a literal reading of the paper's "path length", a regrasp at
the initial pose would cost 1 and one elsewhere 2; the weights above count regrasps and hand-overs
exactly, which is what the paper means by the fewest regrasps.)
"""

from __future__ import annotations

import heapq
import itertools
from collections import defaultdict
from collections.abc import Callable, Hashable, Iterable, Sequence

import networkx as nx
import numpy as np

from pipeline.regrasp.search import CONDITIONS, Query
from pipeline.regrasp.super_graph import (
    EdgeKind,
    Grips,
    HandoverPairs,
    NodeKind,
    SuperGraph,
    edge_endpoints,
)


def literal_graph(
    table: Grips,
    handover: Grips,
    pairs: HandoverPairs,
    query: Query,
    planner: str,
    single_arm: int = 0,
    cross_arm: bool = False,
    partial_regrasp: bool | None = None,
    blocked: frozenset[int] = frozenset(),
    opening: Sequence[float] = (),
    handover_weight: float = 1.0,
) -> nx.Graph:
    """``blocked``: table poses where the object touches the robot at rest; there a transit
    clique joins only the grips of one arm with one opening (``opening`` by grasp).
    ``handover_weight``: a hand-over edge's weight (a transit clique's is 1)."""
    if partial_regrasp is None:
        partial_regrasp = planner != "dual"
    arms = {single_arm} if planner == "single" else {0, 1}
    graph = nx.Graph()
    grips = [("g", a, p, g) for a, p, g in _rows(table) if a in arms]
    feasible = set(_rows(handover))
    paired = {
        n
        for h, gl, gr in zip(
            pairs.handover_id.tolist(),
            pairs.grasp_left.tolist(),
            pairs.grasp_right.tolist(),
            strict=True,
        )
        if (1, h, gl) in feasible and (0, h, gr) in feasible
        for n in (("h", 1, h, gl), ("h", 0, h, gr))
    }
    hgrips = (
        []
        if planner == "single"
        else [n for n in (("h", a, h, g) for a, h, g in _rows(handover)) if n in paired]
    )
    starts = [
        ("s", a, g)
        for a, g in zip(query.start_arm.tolist(), query.start_grasp.tolist(), strict=True)
        if a in arms
    ]
    goals = [
        ("t", a, g)
        for a, g in zip(query.goal_arm.tolist(), query.goal_grasp.tolist(), strict=True)
        if a in arms
    ]
    graph.add_nodes_from(grips + hgrips + starts + goals)
    if planner != "dual":

        def transit(n: tuple) -> Hashable:
            if n[2] in blocked:
                return ("blocked", n[1], n[2], opening[n[3]])
            return n[2] if cross_arm else (n[1], n[2])

        _cliques(graph, _group(grips, transit), 1.0)
    if partial_regrasp:
        for side in (starts, goals):
            _cliques(graph, _group(side, lambda n: 0 if cross_arm else n[1]), 1.0)
    members = grips + hgrips + starts + goals
    _cliques(graph, _group(members, lambda n: (n[1], n[-1])), 0.0)
    for h, gl, gr in zip(
        pairs.handover_id.tolist(),
        pairs.grasp_left.tolist(),
        pairs.grasp_right.tolist(),
        strict=True,
    ):
        left, right = ("h", 1, h, gl), ("h", 0, h, gr)
        if left in graph and right in graph:
            graph.add_edge(left, right, weight=handover_weight)
    return graph


def literal_cost(graph: nx.Graph, query: Query, condition: str | None) -> float:
    """Fewest regrasps + hand-overs from the condition's start nodes to its goal nodes."""
    start_arms, goal_arms = CONDITIONS[condition] if condition else ((0, 1), (0, 1))
    sources = [n for n in graph if n[0] == "s" and n[1] in start_arms]
    targets = [n for n in graph if n[0] == "t" and n[1] in goal_arms]
    if not sources or not targets:
        return float("inf")
    dist = nx.multi_source_dijkstra_path_length(graph, sources)
    return min((dist[t] for t in targets if t in dist), default=float("inf"))


def _rows(grips: Grips) -> Iterable[tuple[int, int, int]]:
    return zip(grips.arm.tolist(), grips.pose_id.tolist(), grips.grasp_id.tolist(), strict=True)


def _group(nodes: list[tuple], key: Callable[[tuple], Hashable]) -> dict[Hashable, list[tuple]]:
    groups: dict[Hashable, list[tuple]] = defaultdict(list)
    for n in nodes:
        groups[key(n)].append(n)
    return groups


def _cliques(graph: nx.Graph, groups: dict[Hashable, list[tuple]], weight: float) -> None:
    for members in groups.values():
        for u, v in itertools.combinations(members, 2):
            old = graph.get_edge_data(u, v)
            if old is None or old["weight"] > weight:
                graph.add_edge(u, v, weight=weight)


def random_instance(
    rng: np.random.Generator,
    n_poses: int = 5,
    n_grasps: int = 8,
    n_handover: int = 3,
    p_table: float = 0.3,
    p_hand: float = 0.3,
    p_pair: float = 0.3,
    dof: int = 3,
) -> tuple[Grips, Grips, HandoverPairs, Query]:
    """A random small instance: feasible grips, pairs (a few invalid ones too) and one query."""
    table = _random_grips(rng, n_poses, n_grasps, p_table, dof)
    hand = _random_grips(rng, n_handover, n_grasps, p_hand, dof)
    feasible = set(_rows(hand))
    triples = itertools.product(range(n_handover), range(n_grasps), range(n_grasps))
    picked = [
        (h, gl, gr)
        for h, gl, gr in triples
        if ((1, h, gl) in feasible and (0, h, gr) in feasible and rng.random() < p_pair)
        or rng.random() < 0.02  # a pair naming an infeasible grip: the build drops it
    ]
    cols = np.asarray(picked, dtype=np.int64).reshape(-1, 3).T
    pairs = HandoverPairs(cols[0], cols[1], cols[2])
    s = _random_grips(rng, 1, n_grasps, 0.25, dof)
    t = _random_grips(rng, 1, n_grasps, 0.25, dof)
    query = Query(s.arm, s.grasp_id, t.arm, t.grasp_id, s.q, t.q)
    return table, hand, pairs, query


def _random_grips(
    rng: np.random.Generator, n_poses: int, n_grasps: int, p: float, dof: int
) -> Grips:
    a, pose, g = np.meshgrid(np.arange(2), np.arange(n_poses), np.arange(n_grasps), indexing="ij")
    keep = rng.random(a.shape) < p
    n = int(keep.sum())
    return Grips(a[keep], pose[keep], g[keep], rng.uniform(-np.pi, np.pi, (n, dof)))


def literal_remove(graph: nx.Graph, compact: SuperGraph, edge_id: int) -> None:
    """Remove from the literal graph what removing compact edge ``edge_id`` removes.

    A compact edge grip--rest stands for the grip's transit-clique edges, grip--hold for its
    transfer-clique edges, start--hold for the start's edges into the arm's graph, start--rest for
    its G_i-clique edges, start--goal for the direct edge; a hand-over edge is itself. Blocking an
    hgrip's hold leg removes the hand-over grip (the search graph has no hgrip nodes to pass
    through for two hand-overs in a row at one pose).
    """
    src, dst, kind = (int(x[0]) for x in edge_endpoints(compact, np.array([edge_id])))
    info = compact.node_info(np.array([src, dst]))
    a, g = int(info["arm"][0]), int(info["grasp"][0])
    k = int(info["kind"][0])
    node = {
        NodeKind.GRIP: ("g", a, int(info["pose"][0]), g),
        NodeKind.HGRIP: ("h", a, int(info["handover"][0]), g),
        NodeKind.START: ("s", a, g),
        NodeKind.GOAL: ("t", a, g),
    }[NodeKind(k)]
    if kind == EdgeKind.HANDOVER:
        other = ("h", int(info["arm"][1]), int(info["handover"][1]), int(info["grasp"][1]))
        graph.remove_edge(node, other)
        return
    if k == NodeKind.HGRIP:
        graph.remove_node(node)
        return
    if kind == EdgeKind.DIRECT:
        graph.remove_edge(node, ("t", a, g))
        return
    weight = 1.0 if kind == EdgeKind.TABLE else 0.0
    keep_direct = k in (NodeKind.START, NodeKind.GOAL)
    drop = [
        n
        for n, d in graph[node].items()
        if d["weight"] == weight and not (keep_direct and n[0] in ("s", "t") and weight == 0.0)
    ]
    graph.remove_edges_from((node, n) for n in drop)


# --- Alg. 1 on the literal graph: remove exactly one directed transition ----------------------


def step_nodes(steps) -> list[tuple]:  # noqa: ANN001 - steps: Sequence[Step]
    """The literal node each plan step ends at (the pick: its start node)."""

    def node(arm: int, grasp: int, s) -> tuple:  # noqa: ANN001
        if s.at == "table":
            return ("g", arm, s.pose_id, grasp)
        if s.at == "handover":
            return ("h", arm, s.handover_id, grasp)
        return ("s" if s.at == "initial" else "t", arm, grasp)

    out = []
    for s in steps:
        if s.kind in ("regrasp-on-table", "hand-over"):
            out.append(node(s.next_arm, s.next_grasp_id, s))
        else:
            out.append(node(s.arm, s.grasp_id, s))
    return out


def literal_cost_restricted(
    graph: nx.Graph,
    query: Query,
    condition: str | None,
    removed: set[tuple[tuple, tuple]],
    forbidden: set[tuple[tuple, tuple, tuple]],
    no_sources: set[tuple],
    no_targets: set[tuple],
) -> float:
    """:func:`literal_cost` with directed literal edges ``removed`` (u, v), walks ``forbidden``
    (p, u, v) and some start and goal nodes excluded: a Dijkstra over (previous, node) states,
    so it needs no graph surgery."""
    start_arms, goal_arms = CONDITIONS[condition] if condition else ((0, 1), (0, 1))
    sources = [n for n in graph if n[0] == "s" and n[1] in start_arms and n not in no_sources]
    targets = {n for n in graph if n[0] == "t" and n[1] in goal_arms and n not in no_targets}
    heap: list[tuple[float, int, tuple | None, tuple]] = []
    tick = itertools.count()
    for s in sources:
        heapq.heappush(heap, (0.0, next(tick), None, s))
    done: set[tuple[tuple | None, tuple]] = set()
    while heap:
        d, _, p, u = heapq.heappop(heap)
        if (p, u) in done:
            continue
        done.add((p, u))
        if u in targets:
            return d
        for v, data in graph[u].items():
            if (u, v) in removed or (p, u, v) in forbidden or (u, v) in done:
                continue
            heapq.heappush(heap, (d + data["weight"], next(tick), u, v))
    return float("inf")
