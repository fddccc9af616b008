"""The compact super regrasp graph (DESIGN.md, "The regrasp graph, compactly").

The paper's graph has a node per feasible (arm, pose, grasp), a *transit* clique between all grasps
at one pose (put down, grasp again; the paper's E_tf inside C(P^i)) and a *transfer* clique between
all poses sharing one grasp (carry the object). This module builds the equivalent hub graph:

========  ======================  ========================================================
kind      node                    meaning
========  ======================  ========================================================
0 GRIP    grip(arm, pose, grasp)  a feasible grasp configuration at a table pose
1 HGRIP   hgrip(arm, h, grasp)    a feasible grasp at hand-over pose ``h`` (only if paired)
2 REST    rest(arm, pose)         the object released at a table pose (``rest(pose)``,
                                  ``arm = -1``, when cross-arm table regrasp is allowed)
3 HOLD    hold(arm, grasp)        the object in the air, in that arm, with that grasp
4 START   start(arm, grasp)       per query: a grasp at the initial pose (G_i)
5 GOAL    goal(arm, grasp)        per query: a grasp at the goal pose (G_g)
6 R_INIT  rest at initial pose    per query: hub of G_i's own transit clique
7 R_GOAL  rest at goal pose       per query: hub of G_g's own transit clique
========  ======================  ========================================================

Edges are undirected (the paper's graph is); :meth:`SuperGraph.csr` stores both arcs with the same
cost. Kinds and base costs: ``0 TABLE`` grip—rest 0.5 (place one way, pick the other: a regrasp
through a rest hub costs 1), ``1 TRANSFER`` grip/hgrip/start/goal—hold 0, ``2 HANDOVER``
hgrip(left, h, g)—hgrip(right, h, g') 1, ``3 DIRECT`` start(a, g)—goal(a, g) 0.

Planners (the paper's Table II):

- ``single``: one arm's grips, rest and hold hubs; no hand-over poses, no nodes of the other arm.
- ``dual``: hand-overs only. No rest hubs, hence no table regrasp anywhere; the table grips stay
  as transfer-clique members (TRANSFER edges only), as in the paper's dual-arm graph
  G(G_l, G_o, G_r), so ``hold`` hubs are the same as in ``auto``. Per query the transfer
  connections of G_i and G_g
  (start—hold, hold—goal, start—goal) are made, but by default not G_i's and G_g's own transit
  cliques (putting the object down at the initial or goal pose and grasping it again is a table
  regrasp, which Table II marks × for the dual planner); ``partial_regrasp=True`` at query time
  turns them on.
- ``auto``: everything (the super graph).

``allow_cross_arm_table_regrasp``: off (the paper) makes rest hubs per arm, so only the arm that
put the object down picks it up again; on makes ``rest(pose)`` (and the initial/goal rest hubs)
shared by both arms.

Rest groups split a rest hub. The jaw changes only at rest, so an arm that puts the object down
and takes it again at another opening goes home in between; at a table pose where the object
touches the robot at rest (the ``ikcd`` stage's ``table_rest``) it cannot. There the hub is one
per opening (:func:`rest_groups`), and a regrasp keeps the opening. Elsewhere every group is 0
and the graph is the one without groups.

Tie-break. Every edge cost is ``base + tie`` with ``tie = w * d``, ``d`` the estimated joint travel
of the edge normalised by ``travel_scale`` and clipped to ``[min_tie, 1]`` (so ``tie > 0``: no
zero-weight edges; with no joint data ``d = min_tie``, i.e. fewer edges win ties). A hub has no
configuration of its own: the travel of an edge grip—hub is the distance from the grip's ``q`` to
the mean ``q`` of the hub's grips of that arm (a star estimate of the clique's pairwise travel).
The weight is ``w = 1 / (6 (N + M))`` with ``N`` offline nodes and ``M = 4 G + 4`` query slots.

*Proof that ties never change a count.* Rest-like hubs are never path endpoints and each visit adds
0.5 + 0.5, so the base part of every start-to-goal path is an integer, its count ``c`` (regrasps +
hand-overs). Let ``c*`` be the fewest count and ``P`` a simple path achieving it (removing a cycle
never raises ``c``). ``P`` has fewer than ``N + M`` edges, so ``tie(P) < w (N + M) = 1/6``. The
search graph (:mod:`pipeline.regrasp.search_graph`) has at most ``N + M`` nodes and an arc carries
at most three compact ties, so there ``tie < 3 w (N + M) = 1/2``. Any path of count ``>= c* + 1``
costs ``>= c* + 1 > c* + 1/2 > cost(P)``: the optimum has count ``c*`` and
``count == floor(path_cost)``.

Other base costs (:attr:`GraphConfig.kind_cost`, ``search.cost=time``: a hand-over weighed by its
execution time against a table regrasp's) are multiples of ``COST_STEP``, so two paths' base
costs differ by 0 or at least ``COST_STEP``; the ties are then scaled by ``2 COST_STEP``
(:attr:`GraphConfig.tie_scale`), stay below ``COST_STEP`` by the same argument, and never change
the best base cost either (the count is then the path's own, not ``floor(path_cost)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from pipeline.regrasp.kinds import (
    ARM_NAMES,
    ARMS,
    BASE_COST,
    LEFT,
    N_QUERY_EDGE_TYPES,
    PLANNERS,
    QUERY_EDGE_KIND,
    REST_KINDS,
    RIGHT,
    EdgeKind,
    FloatArray,
    GraphConfig,
    Grips,
    HandoverPairs,
    IntArray,
    NodeKind,
    Planner,
    Prepared,
    QueryEdge,
    arm_codes,
    prepare_inputs,
)

__all__ = [
    "arm_codes",
    "ARM_NAMES",
    "ARMS",
    "BASE_COST",
    "LEFT",
    "N_QUERY_EDGE_TYPES",
    "PLANNERS",
    "QUERY_EDGE_KIND",
    "REST_KINDS",
    "RIGHT",
    "EdgeKind",
    "FloatArray",
    "GraphConfig",
    "Grips",
    "HandoverPairs",
    "IntArray",
    "NodeKind",
    "Planner",
    "QueryEdge",
    "SuperGraph",
    "build_super_graph",
    "edge_endpoints",
    "normalised_tie",
    "query_edge_id",
    "tie_weight",
]


@dataclass(frozen=True)
class SuperGraph:
    """The compact super graph: node and edge arrays, plus what per-query connections need.

    Nodes (N,): ``node_kind`` int32 (:class:`NodeKind`), ``node_arm`` int32 (-1: shared rest),
    ``node_pose`` int32 (table pose_id or -1), ``node_handover`` int32 (handover_id or -1),
    ``node_grasp`` int32 (-1 for rest hubs), ``node_rest_group`` int32 (grips and rest hubs:
    :func:`rest_groups`, 0 unless split; -1 otherwise). Node ids are the indices, laid out as
    ``[grips | hgrips | rests | holds]``; ids ``N .. N + M - 1`` are the per-query slots
    (:meth:`start_node`, ...). Edges (E,), undirected: ``edge_src``, ``edge_dst`` int64,
    ``edge_kind`` int8 (:class:`EdgeKind`), ``edge_base``, ``edge_tie`` float64, laid out as
    ``[TABLE grip | TRANSFER grip | TRANSFER hgrip | HANDOVER]`` (no TABLE edges for ``dual``:
    ``n_table_edges`` is 0 or ``n_grip``, grip i's edges are i and ``n_table_edges + i``, hgrip
    j's is :attr:`e_transfer_hgrip0` + j); ids ``E ..`` are per-query edges
    (:func:`query_edge_id`). ``hold_of``: (2, G) int64 hold node of (arm, grasp) or -1;
    ``hold_q``: (n_hold, dof) mean configuration of each hold hub (None without joint data).
    """

    config: GraphConfig
    n_grasps: int
    n_grip: int
    n_hgrip: int
    n_rest: int
    n_hold: int
    n_table_edges: int
    node_kind: NDArray[np.int32]
    node_arm: NDArray[np.int32]
    node_pose: NDArray[np.int32]
    node_handover: NDArray[np.int32]
    node_grasp: NDArray[np.int32]
    node_rest_group: NDArray[np.int32]
    edge_src: IntArray
    edge_dst: IntArray
    edge_kind: NDArray[np.int8]
    edge_base: FloatArray
    edge_tie: FloatArray
    hold_of: IntArray
    hold_q: FloatArray | None
    weight: float
    travel_scale: float

    @property
    def n_nodes(self) -> int:
        """N: offline nodes (grips, hgrips, rests, holds); query slots excluded."""
        return len(self.node_kind)

    @property
    def n_edges(self) -> int:
        """E: offline edges."""
        return len(self.edge_src)

    @property
    def e_transfer_hgrip0(self) -> int:
        """Id of the first hgrip TRANSFER edge."""
        return self.n_table_edges + self.n_grip

    @property
    def e_handover0(self) -> int:
        """Id of the first HANDOVER edge."""
        return self.e_transfer_hgrip0 + self.n_hgrip

    @property
    def n_slots(self) -> int:
        """M: per-query node slots (start, goal per (arm, grasp); 2 + 2 rest hubs)."""
        return 4 * self.n_grasps + 4

    @property
    def n_query_edges(self) -> int:
        """Q: per-query edge ids ``E .. E + Q - 1`` (five per (arm, grasp))."""
        return 2 * self.n_grasps * N_QUERY_EDGE_TYPES

    @property
    def hub0(self) -> int:
        """First hub node id (rests, then holds, then query slots)."""
        return self.n_grip + self.n_hgrip

    @property
    def shared_rest(self) -> bool:
        """Whether both arms share the rest hubs (``allow_cross_arm_table_regrasp``)."""
        return self.config.allow_cross_arm_table_regrasp

    @property
    def edge_cost(self) -> FloatArray:
        """(E,) float64: base + tie."""
        return self.edge_base + self.edge_tie

    def start_node(self, arm: IntArray | int, grasp: IntArray | int) -> IntArray:
        """Node id (query slot) of start(arm, grasp)."""
        return self.n_nodes + np.asarray(arm) * self.n_grasps + np.asarray(grasp)

    def goal_node(self, arm: IntArray | int, grasp: IntArray | int) -> IntArray:
        """Node id (query slot) of goal(arm, grasp)."""
        return self.n_nodes + (2 + np.asarray(arm)) * self.n_grasps + np.asarray(grasp)

    def rest_init_node(self, arm: IntArray | int) -> IntArray:
        """Node id (query slot) of the initial pose's rest hub of ``arm`` (the same for both arms
        when shared)."""
        a = np.zeros_like(np.asarray(arm)) if self.shared_rest else np.asarray(arm)
        return self.n_nodes + 4 * self.n_grasps + a

    def rest_goal_node(self, arm: IntArray | int) -> IntArray:
        """Node id (query slot) of the goal pose's rest hub of ``arm``."""
        return self.rest_init_node(arm) + 2

    def csr(self) -> sp.csr_array:
        """(N, N) symmetric CSR of the offline graph, weights ``edge_cost`` (both arcs)."""
        return _symmetric_csr(self.edge_src, self.edge_dst, self.edge_cost, self.n_nodes)

    def node_info(self, ids: IntArray) -> dict[str, IntArray]:
        """kind, arm, pose, handover, grasp of node ids, query slots included: (k,) int64 each."""
        ids = np.asarray(ids, dtype=np.int64)
        n, g = self.n_nodes, self.n_grasps
        off = ids < n
        safe = np.where(off, ids, 0)
        slot = np.where(off, 0, ids - n)
        is_sg = slot < 4 * g
        kind_q = np.where(
            is_sg,
            np.where(slot < 2 * g, NodeKind.START, NodeKind.GOAL),
            np.where(slot - 4 * g < 2, NodeKind.REST_INIT, NodeKind.REST_GOAL),
        )
        arm = np.where(is_sg, (slot // g) % 2, (slot - 4 * g) % 2)
        if self.shared_rest:
            arm = np.where(is_sg, arm, -1)
        grasp = np.where(is_sg, slot % g, -1)
        return {
            "kind": np.where(off, _gather(self.node_kind, safe), kind_q),
            "arm": np.where(off, _gather(self.node_arm, safe), arm),
            "pose": np.where(off, _gather(self.node_pose, safe), -1),
            "handover": np.where(off, _gather(self.node_handover, safe), -1),
            "grasp": np.where(off, _gather(self.node_grasp, safe), grasp),
        }

    def node_columns(self) -> dict[str, NDArray[np.int32]]:
        """The node table: node_id, kind, arm, pose_id, handover_id, grasp_id, rest_group, (N,)
        int32 each."""
        return {
            "node_id": np.arange(self.n_nodes, dtype=np.int32),
            "kind": self.node_kind,
            "arm": self.node_arm,
            "pose_id": self.node_pose,
            "handover_id": self.node_handover,
            "grasp_id": self.node_grasp,
            "rest_group": self.node_rest_group,
        }

    def edge_columns(self) -> dict[str, NDArray[np.int32] | NDArray[np.int8] | FloatArray]:
        """The edge table (one row per undirected edge): edge_id, src, dst (int32), kind (int8),
        base, tie, cost (float64); (E,) each."""
        return {
            "edge_id": np.arange(self.n_edges, dtype=np.int32),
            "src": self.edge_src.astype(np.int32),
            "dst": self.edge_dst.astype(np.int32),
            "kind": self.edge_kind,
            "base": self.edge_base,
            "tie": self.edge_tie,
            "cost": self.edge_cost,
        }

    def stats(self) -> dict[str, int]:
        """Node and edge counts by kind, for logs."""
        out = {f"nodes_{k.name.lower()}": int(np.sum(self.node_kind == k)) for k in NodeKind}
        out.update({f"edges_{k.name.lower()}": int(np.sum(self.edge_kind == k)) for k in EdgeKind})
        out.update(nodes=self.n_nodes, edges=self.n_edges)
        return {k: v for k, v in out.items() if v or k in ("nodes", "edges")}


def query_edge_id(graph: SuperGraph, arm: IntArray, grasp: IntArray, kind: int) -> IntArray:
    """Stable id (>= E) of the per-query edge ``kind`` (:class:`QueryEdge`) of (arm, grasp)."""
    slot = (np.asarray(arm) * graph.n_grasps + np.asarray(grasp)) * N_QUERY_EDGE_TYPES + kind
    return graph.n_edges + slot


def edge_endpoints(graph: SuperGraph, ids: IntArray) -> tuple[IntArray, IntArray, IntArray]:
    """(src, dst, kind) of edge ids, per-query ids included: (k,) int64 each.

    A query edge's src is its start/goal slot; dst is the hold hub (-1 if none), the goal slot or
    the initial/goal rest hub.
    """
    ids = np.asarray(ids, dtype=np.int64)
    off = ids < graph.n_edges
    safe = np.where(off, ids, 0)
    q = np.where(off, 0, ids - graph.n_edges)
    t, ag = q % N_QUERY_EDGE_TYPES, q // N_QUERY_EDGE_TYPES
    arm, grasp = ag // graph.n_grasps, ag % graph.n_grasps
    is_goal_side = (t == QueryEdge.GOAL_HOLD) | (t == QueryEdge.GOAL_REST)
    src = np.where(is_goal_side, graph.goal_node(arm, grasp), graph.start_node(arm, grasp))
    hold = graph.hold_of[arm, grasp]
    dst = np.select(
        [t <= QueryEdge.GOAL_HOLD, t == QueryEdge.DIRECT, t == QueryEdge.START_REST],
        [hold, graph.goal_node(arm, grasp), graph.rest_init_node(arm)],
        graph.rest_goal_node(arm),
    )
    return (
        np.where(off, _gather(graph.edge_src, safe), src),
        np.where(off, _gather(graph.edge_dst, safe), dst),
        np.where(off, _gather(graph.edge_kind, safe), QUERY_EDGE_KIND[t]),
    )


def _gather(values: NDArray[np.integer], idx: IntArray) -> IntArray:
    """values[idx] as int64, or zeros if ``values`` is empty (idx are then masked out)."""
    if not len(values):
        return np.zeros(len(idx), dtype=np.int64)
    return values[idx].astype(np.int64)


def tie_weight(n_nodes: int, n_slots: int) -> float:
    """``w = 1 / (6 (N + M))``: keeps every simple path's tie-break below 1/2 (module docstring)."""
    return 1.0 / (6.0 * (n_nodes + n_slots))


def normalised_tie(dist: FloatArray, graph: SuperGraph) -> FloatArray:
    """(k,) tie-break costs ``w * clip(dist / travel_scale, min_tie, 1)``; NaN dist = no data."""
    d = np.nan_to_num(np.asarray(dist, dtype=np.float64) / graph.travel_scale, nan=0.0)
    return graph.weight * np.clip(d, graph.config.min_tie, 1.0)


def build_super_graph(
    table: Grips,
    handover: Grips | None = None,
    pairs: HandoverPairs | None = None,
    config: GraphConfig | None = None,
    n_grasps: int | None = None,
) -> SuperGraph:
    """Build the compact super graph for one planner.

    table: table grips of both arms (pose_id = table pose). handover: hand-over grips (pose_id =
    handover_id; left = arm 1). pairs: collision-free hand-over pairs; a pair whose left or right
    grip is not in ``handover`` is dropped, and hand-over grips in no pair are left out.
    n_grasps: G, grasp ids are ``0 .. G-1`` (default: the largest id seen + 1; pass the grasp
    table's size so that query grasps beyond it are accepted). Duplicate rows keep the first.
    """
    config = config or GraphConfig()
    return build_from_prepared(prepare_inputs(table, handover, pairs, config, n_grasps), config)


def build_from_prepared(prepared: Prepared, config: GraphConfig) -> SuperGraph:
    """:func:`build_super_graph` from its cleaned inputs (:func:`prepare_inputs` for this
    planner; the dual and auto planners share them)."""
    table, handover, pair_l, pair_r, g = prepared
    nt, nh, npair = len(table), len(handover), len(pair_l)

    shared = config.allow_cross_arm_table_regrasp
    with_rest = config.planner != "dual"
    rest_keys, rest_inv = np.unique(
        _rest_key(table, shared)[: nt if with_rest else 0], return_inverse=True
    )
    nte = len(rest_inv)
    grips = (table.arm, handover.arm), (table.grasp_id, handover.grasp_id)
    hold_keys, hold_inv = np.unique(
        np.concatenate(grips[0]) * g + np.concatenate(grips[1]), return_inverse=True
    )
    nr, nd = len(rest_keys), len(hold_keys)
    hub0 = nt + nh
    grip_ids, hgrip_ids = np.arange(nt), nt + np.arange(nh)
    # the hand-over edges' rows are filled in place (no temporaries of 10^8 pairs)
    n_edges = nte + nt + nh + npair
    src, dst = np.empty(n_edges, dtype=np.int64), np.empty(n_edges, dtype=np.int64)
    src[: -npair or None] = np.concatenate([grip_ids[:nte], grip_ids, hgrip_ids])
    dst[: -npair or None] = np.concatenate([hub0 + rest_inv, hub0 + nr + hold_inv])
    for part, pair in ((src, pair_l), (dst, pair_r)):
        if npair:
            hand = part[-npair:]
            hand[:] = pair
            hand += nt  # hgrip_ids[pair]
    kind = np.repeat(
        np.array([EdgeKind.TABLE, EdgeKind.TRANSFER, EdgeKind.HANDOVER], dtype=np.int8),
        [nte, nt + nh, npair],
    )
    dist, hold_q = _travel(table, handover, hold_inv, nd)
    dist = dist[nt - nte :]  # grip edges; a hand-over moves no arm (its travel is NaN: 0)
    scale = config.travel_scale or float(np.nanmax(dist, initial=0.0)) or 1.0
    weight = tie_weight(hub0 + nr + nd, 4 * g + 4) * config.tie_scale
    tie = np.empty(n_edges)
    tie[: len(dist)] = _tie(dist, scale, weight, config.min_tie)
    tie[len(dist) :] = _tie(np.full(1, np.nan), scale, weight, config.min_tie)
    hold_of = -np.ones((2, g), dtype=np.int64)
    hold_of[hold_keys // g, hold_keys % g] = hub0 + nr + np.arange(nd)
    return SuperGraph(
        config=config,
        n_grasps=g,
        n_grip=nt,
        n_hgrip=nh,
        n_rest=nr,
        n_hold=nd,
        n_table_edges=nte,
        **_node_arrays(table, handover, rest_inv, nr, hold_keys, shared, g),
        edge_src=src,
        edge_dst=dst,
        edge_kind=kind,
        edge_base=config.base_cost[kind],
        edge_tie=tie,
        hold_of=hold_of,
        hold_q=hold_q,
        weight=weight,
        travel_scale=scale,
    )


def _tie(dist: FloatArray, scale: float, weight: float, min_tie: float) -> FloatArray:
    """Tie-break of edges with joint travel ``dist`` (NaN: none; see the module docstring)."""
    return weight * np.clip(np.nan_to_num(dist / scale, nan=0.0), min_tie, 1.0)


def _node_arrays(
    table: Grips,
    handover: Grips,
    rest_inv: IntArray,
    nr: int,
    hold_keys: IntArray,
    shared: bool,
    g: int,
) -> dict[str, NDArray[np.int32]]:
    """node_kind, node_arm, node_pose, node_handover, node_grasp, node_rest_group in the layout
    ``[grips | hgrips | rests | holds]`` (``rest_inv``: each table grip's rest hub, ``nr`` hubs;
    a hub takes its pose, arm and group from its grips)."""
    nt, nh, nd = len(table), len(handover), len(hold_keys)
    none_t, none_h, none_r, none_d = (-np.ones(n, np.int64) for n in (nt, nh, nr, nd))
    member = np.zeros(nr, dtype=np.int64)
    member[rest_inv] = np.arange(len(rest_inv))
    group = _group_of(table)
    cols = {
        "node_arm": [
            table.arm,
            handover.arm,
            none_r if shared else table.arm[member],
            hold_keys // g,
        ],
        "node_pose": [table.pose_id, none_h, table.pose_id[member], none_d],
        "node_handover": [none_t, handover.pose_id, none_r, none_d],
        "node_grasp": [table.grasp_id, handover.grasp_id, none_r, hold_keys % g],
        "node_rest_group": [group, none_h, group[member], none_d],
    }
    out = {name: np.concatenate(parts).astype(np.int32) for name, parts in cols.items()}
    out["node_kind"] = np.repeat(np.arange(4, dtype=np.int32), [nt, nh, nr, nd])
    return out


def _rest_key(table: Grips, shared: bool) -> IntArray:
    """Rest hub key of each table grip: pose (shared) or pose * 2 + arm (per arm), and within
    it the grip's rest group."""
    return _grouped(table.pose_id if shared else table.pose_id * 2 + table.arm, table)


def _group_of(table: Grips) -> IntArray:
    """(n,) int64 rest group of each table grip (0 without groups)."""
    if table.rest_group is None:
        return np.zeros(len(table), dtype=np.int64)
    return table.rest_group


def _grouped(key: IntArray, table: Grips) -> IntArray:
    """``key`` refined by the grips' rest group (the key itself when every group is 0)."""
    group = _group_of(table)
    n_groups = int(group.max(initial=0)) + 1
    return key if n_groups == 1 else key * n_groups + group


def rest_groups(
    table: Grips, blocked_pose: NDArray[np.bool_], open_jaw_m: FloatArray, shared: bool
) -> IntArray:
    """(n,) rest group of each table grip: 0 where the object at its pose clears the robot at
    rest (``blocked_pose``, (n_poses,) by pose_id, False); where it does not, one group per
    opening (``open_jaw_m``, (n_grasps,) metres by grasp_id, equal to 1 µm): the jaw changes
    only at rest, so an arm that puts the object down there can take it again only at the
    opening it has. A regrasp by the other arm sends the first home, so with shared rest hubs
    the groups there are per arm as well."""
    n = len(table)
    at_blocked = np.asarray(blocked_pose, dtype=bool)[table.pose_id] if n else np.zeros(0, bool)
    if not at_blocked.any():
        return np.zeros(n, dtype=np.int64)
    microns = np.round(np.asarray(open_jaw_m, dtype=np.float64)[table.grasp_id] * 1e6)
    _, width = np.unique(microns, return_inverse=True)
    group = 1 + (2 * width + table.arm if shared else width)
    return np.where(at_blocked, group, 0).astype(np.int64)


def _travel(
    table: Grips, handover: Grips, hold_inv: IntArray, n_hold: int
) -> tuple[FloatArray, FloatArray | None]:
    """Estimated joint travel of every edge, edge order of :func:`build_super_graph`.

    Returns dist (E,) float64 (NaN: no joint data) and the hold hubs' mean q (n_hold, dof).
    """
    n_edges = 2 * len(table) + len(handover)
    qs = [x.q for x in (table, handover) if len(x)]
    if not qs or any(q is None for q in qs) or len({q.shape[1] for q in qs if q is not None}) > 1:
        return np.full(n_edges, np.nan), None
    dof = next(q.shape[1] for q in qs if q is not None)
    tq = table.q if table.q is not None else np.zeros((0, dof))
    hq = handover.q if handover.q is not None else np.zeros((0, dof))
    q = np.concatenate([tq, hq])
    hold_q = _group_mean(q, hold_inv, n_hold)
    _, rest_inv = np.unique(_grouped(table.pose_id * 2 + table.arm, table), return_inverse=True)
    rest_q = _group_mean(tq, rest_inv, int(rest_inv.max(initial=-1)) + 1)
    d_table = np.linalg.norm(tq - rest_q[rest_inv], axis=1)
    d_hold = np.linalg.norm(q - hold_q[hold_inv], axis=1)
    return np.concatenate([d_table, d_hold]), hold_q


def _group_mean(q: FloatArray, inv: IntArray, n: int) -> FloatArray:
    """(n, dof) mean of the rows of q (k, dof) per group ``inv`` (k,)."""
    sums = np.zeros((n, q.shape[1]))
    np.add.at(sums, inv, q)
    counts = np.bincount(inv, minlength=n).astype(np.float64)
    return sums / np.maximum(counts, 1.0)[:, None]


def _symmetric_csr(src: IntArray, dst: IntArray, cost: FloatArray, n: int) -> sp.csr_array:
    """(n, n) CSR with both arcs of every undirected edge (edges must be unique pairs)."""
    rows, cols = np.concatenate([src, dst]), np.concatenate([dst, src])
    return sp.csr_array((np.concatenate([cost, cost]), (rows, cols)), shape=(n, n))
