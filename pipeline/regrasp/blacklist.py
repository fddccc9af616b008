"""Alg. 1's blacklist: the exact transitions a failed motion removes, applied during the search.

The paper's Alg. 1 removes the edge whose motion failed and searches again. In the paper's
literal graph an edge joins two grips (a transit edge at one pose, a transfer edge between two
poses, a hand-over edge between two hand-over grips). In the compact graph
(:mod:`pipeline.regrasp.super_graph`) most of those edges are two legs through a hub
(``grip(a, p, g1) — rest(a, p) — grip(a, p, g2)``), so removing one leg would remove every
transition through it. A :class:`Transition` is therefore stated in the graph's own terms:

=========== ===============================================================================
sources     start slots that may not begin a plan (the pick at the initial pose failed)
targets     goal slots that may not end a plan (the place, or the return home, failed)
exits       ``(node, e)``: a path may not leave contracted-graph node ``node`` over compact
            edge ``e`` -- a hand-over pair from the giver's hold hub, or a start—goal DIRECT
            edge from the start slot (each is itself one literal edge, in that direction); a
            grip's leg from its hold hub: every transfer into that grip (:func:`arrivals`)
turns       ``(hub, e_in, e_out)``: a path that reaches ``hub`` over compact edge ``e_in``
            may not leave it over ``e_out`` -- the literal edge from ``e_in``'s grip to
            ``e_out``'s grip, in that direction. ``e_out`` may be a HANDOVER edge beyond the
            hub: "from this predecessor, not to this hand-over pair" (the dual-arm carry to a
            hand-over depends on where the giver comes from)
entries     ``(hub, e_in)``: a path may not reach ``hub`` over compact edge ``e_in`` at all --
            every transfer out of ``e_in``'s grip, to any successor (:func:`departures`)
removed     compact edges removed outright, with :meth:`SearchGraph.without_edges` (every edge
            of a grip whose stored configuration the scene's obstacles block)
=========== ===============================================================================

Everything is directed: the failed motion went one way. The search honours a blacklist exactly
by node splitting on the contracted CSR (:func:`restricted_csr`): each restricted ``(hub, e_in)``
gets a clone of the hub that is entered only over ``e_in`` and leaves over every arc of the hub
except the forbidden ones (a hand-over group arc falls back to its next cheapest pair); a node
with forbidden exits has those arcs rebuilt without them; an arc that would reach a forbidden
entry is dropped. Every other arc is the search graph's
own, so an empty blacklist leaves the search unchanged.
"""

from __future__ import annotations

import weakref
from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from pipeline.regrasp.kinds import N_QUERY_EDGE_TYPES
from pipeline.regrasp.search_graph import BIG, SearchGraph
from pipeline.regrasp.super_graph import (
    EdgeKind,
    IntArray,
    NodeKind,
    QueryEdge,
    SuperGraph,
    edge_endpoints,
    query_edge_id,
)

Turn = tuple[int, int, int]  # (hub compact node id, e_in, e_out compact edge ids)
Exit = tuple[int, int]  # (compact node id, compact edge id)


@dataclass(frozen=True)
class Transition:
    """What one failed plan step (or segment) blacklists; see the module docstring."""

    sources: tuple[int, ...] = ()
    targets: tuple[int, ...] = ()
    exits: tuple[Exit, ...] = ()
    turns: tuple[Turn, ...] = ()
    removed: tuple[int, ...] = ()  # compact edges removed outright (a grip the scene blocks)
    entries: tuple[Exit, ...] = ()  # (hub, e_in): no path reaches hub over e_in

    def __bool__(self) -> bool:
        return bool(
            self.sources or self.targets or self.exits or self.turns or self.removed or self.entries
        )

    def describe(self) -> str:
        """The transition in words, e.g. ``source 3, exit 5->7`` (``nothing`` when empty)."""
        parts = [
            *(f"source {s}" for s in self.sources),
            *(f"target {t}" for t in self.targets),
            *(f"exit {n}->{e}" for n, e in self.exits),
            *(f"turn {a}->{h}->{b}" for h, a, b in self.turns),
            *(f"entry {e}->{h}" for h, e in self.entries),
            *(f"edge {e}" for e in self.removed),
        ]
        return ", ".join(parts) or "nothing"


@dataclass(frozen=True)
class Blacklist:
    """The union of a query's blacklisted transitions (Alg. 1 keeps adding to it)."""

    sources: frozenset[int] = field(default_factory=frozenset)
    targets: frozenset[int] = field(default_factory=frozenset)
    exits: frozenset[Exit] = field(default_factory=frozenset)
    turns: frozenset[Turn] = field(default_factory=frozenset)
    removed: frozenset[int] = field(default_factory=frozenset)
    entries: frozenset[Exit] = field(default_factory=frozenset)

    def add(self, t: Transition) -> Blacklist:
        """This blacklist with the transition ``t`` added."""
        return Blacklist(
            self.sources | set(t.sources),
            self.targets | set(t.targets),
            self.exits | set(t.exits),
            self.turns | set(t.turns),
            self.removed | set(t.removed),
            self.entries | set(t.entries),
        )

    def __bool__(self) -> bool:
        return bool(
            self.sources or self.targets or self.exits or self.turns or self.removed or self.entries
        )


def grip_edges(sg: SearchGraph, nodes: IntArray) -> tuple[int, ...]:
    """Every compact edge of grip and hgrip ``nodes``: removing them removes the grips."""
    g = sg.graph
    out: list[int] = []
    for n in np.asarray(nodes, dtype=np.int64).tolist():
        if n < g.n_grip:
            out += ([n] if g.n_table_edges else []) + [g.n_table_edges + n]
        elif n < g.hub0:
            out.append(g.e_transfer_hgrip0 + n - g.n_grip)
    return tuple(out)


def step_transitions(
    search_graph: SearchGraph, nodes: IntArray, edges: IntArray
) -> list[Transition]:
    """One :class:`Transition` per plan step of the path ``nodes`` (k,), ``edges`` (k-1,).

    The steps are those of :func:`pipeline.regrasp.steps.path_steps`: the pick (the start slot
    as a source), one step per pair of consecutive grip-like nodes (grip, hgrip, start, goal),
    the place (the goal slot as a target). A one-edge step is an exit (a hand-over pair leaves
    the giver's hold hub, which precedes it on every expanded path; a DIRECT edge leaves its
    start slot), a two-edge step a turn at its hub. A start(a, g) -> goal(a, g) step is one
    literal edge with two realisations (DIRECT, or through hold(a, g)); it blacklists both.
    """
    graph = search_graph.graph
    info = graph.node_info(nodes)
    grip_like = np.isin(
        info["kind"], [NodeKind.GRIP, NodeKind.HGRIP, NodeKind.START, NodeKind.GOAL]
    )
    at = np.flatnonzero(grip_like)
    out = [Transition(sources=(int(nodes[0]),))]
    for i, j in zip(at[:-1].tolist(), at[1:].tolist(), strict=True):
        leg = [int(e) for e in edges[i:j]]
        if len(leg) == 2:
            t = Transition(turns=((int(nodes[i + 1]), leg[0], leg[1]),))
        elif len(leg) == 1 and int(info["kind"][i]) == NodeKind.HGRIP:
            if i == 0 or int(info["kind"][i - 1]) != NodeKind.HOLD:
                raise ValueError("a hand-over step is not preceded by the giver's hold hub")
            t = Transition(exits=((int(nodes[i - 1]), leg[0]),))
        elif len(leg) == 1:
            t = Transition(exits=((int(nodes[i]), leg[0]),))
        else:
            raise ValueError(f"a plan step spans {len(leg)} edges; expected 1 or 2")
        out.append(_with_other_realisation(graph, t, info, i, j))
    out.append(Transition(targets=(int(nodes[-1]),)))
    return out


def arrivals(search_graph: SearchGraph, t: Transition) -> Transition:
    """Every transfer into the grip that a transfer step's transition ``t`` ends at, from any
    predecessor: each turn ``(hold, e_in, e_out)`` becomes the exit ``(hold, e_out)``; into a
    goal slot also its DIRECT edge from the start slot of the same arm and grasp (and a
    DIRECT exit also its way through the hold hub). For a failed motion that the step's end
    grip alone decides (the descend onto it: its own lift and grasp configurations, the other
    arm at rest), so that Alg. 1 does not try the same grip again from each predecessor. In
    the literal graph: every directed transfer edge into that grip."""
    g = search_graph.graph
    exits = set(t.exits)
    for hub, _, e_out in t.turns:
        exits.add((hub, e_out))
    for _, e in list(exits):
        if e < g.n_edges:
            continue
        q = e - g.n_edges
        kind, ag = q % N_QUERY_EDGE_TYPES, q // N_QUERY_EDGE_TYPES
        a, gr = np.array([ag // g.n_grasps]), np.array([ag % g.n_grasps])
        if kind == QueryEdge.GOAL_HOLD:  # into goal(a, g) from hold(a, g): and from start(a, g)
            direct = int(query_edge_id(g, a, gr, QueryEdge.DIRECT)[0])
            exits.add((int(g.start_node(a, gr)[0]), direct))
        elif kind == QueryEdge.DIRECT and int(g.hold_of[a[0], gr[0]]) >= 0:  # and via hold
            into_goal = int(query_edge_id(g, a, gr, QueryEdge.GOAL_HOLD)[0])
            exits.add((int(g.hold_of[a[0], gr[0]]), into_goal))
    return Transition(exits=tuple(sorted(exits)))


def departures(search_graph: SearchGraph, t: Transition) -> Transition:
    """Every transfer out of the grip that a transfer step's transition ``t`` starts from, to
    any successor: each turn ``(hold, e_in, e_out)`` becomes the entry ``(hold, e_in)``; out of
    a start (goal) slot also its DIRECT edge to the goal (start) slot of the same arm and
    grasp. For a failed motion that the step's start grip alone decides (the lift out of it
    after a regrasp or a touch-down: its own grasp and lift configurations, the other arm at
    rest), so that Alg. 1 does not try the same grip again towards each successor. In the
    literal graph: every directed transfer edge out of that grip."""
    g = search_graph.graph
    entries = {(hub, e_in) for hub, e_in, _ in t.turns}
    exits = {(node, e) for node, e in t.exits if _query_kind(g, e) == QueryEdge.DIRECT}
    for _, e_in in entries:
        kind = _query_kind(g, e_in)
        if kind in (QueryEdge.START_HOLD, QueryEdge.GOAL_HOLD):
            q = e_in - g.n_edges
            ag = q // N_QUERY_EDGE_TYPES
            a, gr = np.array([ag // g.n_grasps]), np.array([ag % g.n_grasps])
            slot = g.start_node if kind == QueryEdge.START_HOLD else g.goal_node
            direct = int(query_edge_id(g, a, gr, QueryEdge.DIRECT)[0])
            exits.add((int(slot(a, gr)[0]), direct))
    return Transition(exits=tuple(sorted(exits)), entries=tuple(sorted(entries)))


def _query_kind(g: SuperGraph, e: int) -> int:
    """The :class:`QueryEdge` type of compact edge ``e`` (-1: an offline edge)."""
    return -1 if e < g.n_edges else (e - g.n_edges) % N_QUERY_EDGE_TYPES


def handover_carry(transfer: Transition, handover: Transition) -> Transition:
    """The giver's carry to a hand-over pose while the receiver moves to its pre-grasp: the
    transfer's turn with the hand-over pair as the forbidden exit (that pair, from that
    predecessor). Falls back to the hand-over step's own transition otherwise."""
    if len(transfer.turns) != 1 or len(handover.exits) != 1:
        return handover
    hub, e_in, _ = transfer.turns[0]
    return Transition(turns=((hub, e_in, handover.exits[0][1]),))


def _with_other_realisation(
    graph: SuperGraph, t: Transition, info: dict[str, IntArray], i: int, j: int
) -> Transition:
    """start(a, g) <-> goal(a, g): block the DIRECT edge and the turn through hold(a, g)."""
    ki, kj = int(info["kind"][i]), int(info["kind"][j])
    if {ki, kj} != {NodeKind.START, NodeKind.GOAL}:
        return t
    a, g = info["arm"][i : i + 1], info["grasp"][i : i + 1]
    direct = int(query_edge_id(graph, a, g, QueryEdge.DIRECT)[0])
    side = {int(NodeKind.START): QueryEdge.START_HOLD, int(NodeKind.GOAL): QueryEdge.GOAL_HOLD}
    e_in, e_out = (int(query_edge_id(graph, a, g, side[k])[0]) for k in (ki, kj))
    node = int((graph.start_node if ki == NodeKind.START else graph.goal_node)(a, g)[0])
    hold = int(graph.hold_of[a[0], g[0]])
    exits = tuple(sorted(set(t.exits) | {(node, direct)}))
    turns = t.turns if hold < 0 else tuple(sorted(set(t.turns) | {(hold, e_in, e_out)}))
    return Transition(t.sources, t.targets, exits, turns)


# --- the restricted search graph ---------------------------------------------------------------


@dataclass(frozen=True)
class Restricted:
    """The contracted CSR with clones (ids ``n ..``): ``origin`` (n + c,) maps every node to
    its contracted id; ``witness`` holds the compact edges of every arc that is not the search
    graph's own (keyed by (u, v) in augmented ids)."""

    csr: sp.csr_array
    origin: IntArray
    witness: dict[tuple[int, int], tuple[int, ...]]


def restricted_csr(sg: SearchGraph, cedge_cost: np.ndarray, blacklist: Blacklist) -> Restricted:
    """The search graph's CSR (costs ``cedge_cost`` (K,)) with the blacklist's exits and turns
    enforced (sources and targets are the caller's)."""
    r = _Restriction(sg, cedge_cost, blacklist)
    r.redirect_entries()
    r.rebuild_exits()
    r.expand_clones()
    return r.result()


class _Restriction:
    """The state of one :func:`restricted_csr` build: the blacklist in contracted ids, the hub
    clones made so far, and which of the search graph's arcs are kept or replaced.

    ``forbid``: (hub, e_in) -> exits forbidden after entering over e_in (turns); ``no_exit``:
    node -> exits forbidden outright; ``dead``: (hub, e_in) entries forbidden outright. Clones
    get ids ``n ..`` in creation order; ``extra`` holds the cheapest explicit arc per (u, v).
    """

    def __init__(self, sg: SearchGraph, cedge_cost: np.ndarray, blacklist: Blacklist) -> None:
        self.sg, self.cedge_cost = sg, cedge_cost
        self.n = sg.n_nodes
        hub0 = sg.graph.hub0
        self.forbid: dict[tuple[int, int], set[int]] = defaultdict(set)
        for hub, e_in, e_out in blacklist.turns:
            self.forbid[(hub - hub0, e_in)].add(e_out)
        self.no_exit: dict[int, set[int]] = defaultdict(set)
        for node, e in blacklist.exits:
            self.no_exit[node - hub0].add(e)
        self.dead = {(hub - hub0, e_in) for hub, e_in in blacklist.entries}
        self.pairs = _Pairs(sg)
        self.clones: dict[tuple[int, frozenset[int]], int] = {}  # (hub, forbidden) -> node id
        self.todo: list[tuple[int, frozenset[int]]] = []
        self.rows, self.cols, self.data = _base_arcs(sg, cedge_cost)
        self.keep = np.ones(len(self.rows), dtype=bool)
        self.extra: dict[tuple[int, int], tuple[float, tuple[int, ...]]] = {}

    def clone_of(self, x: int, forbidden: frozenset[int]) -> int:
        """The clone of hub x that may not leave over ``forbidden`` (x itself if none); a new
        clone is queued for :meth:`expand_clones`."""
        if not forbidden:
            return x
        key = (x, forbidden)
        if key not in self.clones:
            self.clones[key] = self.n + len(self.clones)
            self.todo.append(key)
        return self.clones[key]

    def target(self, y: int, e_adj: int) -> int | None:
        """The node an arc reaching contracted node y over compact edge e_adj enters (None: a
        forbidden entry)."""
        if (y, e_adj) in self.dead:
            return None
        f = self.forbid.get((y, e_adj))
        return y if f is None else self.clone_of(y, frozenset(f))

    def add(self, u: int, v: int, cost: float, w: tuple[int, ...]) -> None:
        """Add the arc u -> v with compact edges ``w``, unless a cheaper one is there."""
        old = self.extra.get((u, v))
        if old is None or cost < old[0]:
            self.extra[(u, v)] = (cost, w)

    def arcs_from(self, src: int, x: int, c: int, excluded: set[int] | frozenset[int]) -> None:
        """The arcs of cedge c from augmented node ``src``, a copy of contracted node ``x``."""
        excluded = excluded | self.no_exit.get(x, set())
        for y, cost, w in _arc_exits(self.sg, self.pairs, self.cedge_cost, x, c, excluded):
            if (into := self.target(y, w[-1])) is not None:
                self.add(src, into, cost, w)

    def rebuild(self, u: int, c: int) -> None:
        """Replace u's own arc over cedge c by explicit arcs (redirected, exits removed)."""
        self.keep[_arc_position(self.sg, u, _other_end(self.sg, c, u))] = False
        self.arcs_from(u, u, c, set())

    def redirect_entries(self) -> None:
        """Arcs entering a restricted (x, e_in) go to its clone, or nowhere."""
        for x, e_in in [*self.forbid, *self.dead]:
            for c in _cedges_entering(self.sg, self.pairs, x, e_in):
                self.rebuild(_other_end(self.sg, c, x), c)

    def rebuild_exits(self) -> None:
        """Every arc of a node with forbidden exits is rebuilt without them."""
        for x in list(self.no_exit):
            for pos in range(self.sg.indptr[x], self.sg.indptr[x + 1]):
                self.rebuild(x, int(self.sg.arc_cedge[pos]))

    def expand_clones(self) -> None:
        """Give every clone (those it creates too) the arcs of its hub but the forbidden ones,
        and a hold hub's clone its touch-downs."""
        graph, sg = self.sg.graph, self.sg
        while self.todo:
            x, forbidden = self.todo.pop()
            cx = self.clones[(x, forbidden)]
            for pos in range(sg.indptr[x], sg.indptr[x + 1]):
                self.arcs_from(cx, x, int(sg.arc_cedge[pos]), forbidden)
            if x < graph.n_rest + graph.n_hold and graph.node_kind[x + graph.hub0] == NodeKind.HOLD:
                self.touch_down_arcs(x, forbidden, cx)

    def touch_down_arcs(self, x: int, forbidden: frozenset[int], cx: int) -> None:
        """The arcs clone ``cx`` of hold hub x -> (x entered over a grip w's leg) for the
        :func:`_touch_downs` of x."""
        for e_w, cost in _touch_downs(self.sg, x, forbidden | self.no_exit.get(x, set())):
            if (x, e_w) in self.dead:  # no transfer out of w (its lift failed)
                continue
            # at w, having come from this clone's predecessor: w's own restrictions, and
            # this clone's forbidden hand-over pairs that start at w
            carried = {e for e in forbidden if self.pairs.leg_at(e, x) == e_w}
            f = frozenset(self.forbid.get((x, e_w), set()) | carried)
            self.add(cx, self.clone_of(x, f), cost, (e_w, e_w))

    def result(self) -> Restricted:
        """The kept arcs of the search graph plus the explicit ones, over n + clones nodes."""
        keys = np.asarray(list(self.extra), dtype=np.int64).reshape(-1, 2)
        vals = np.asarray([v[0] for v in self.extra.values()], dtype=np.float64)
        rows = np.concatenate([self.rows[self.keep], keys[:, 0]])
        cols = np.concatenate([self.cols[self.keep], keys[:, 1]])
        data = np.concatenate([self.data[self.keep], vals])
        size = self.n + len(self.clones)
        csr = sp.csr_array(sp.coo_array((data, (rows, cols)), shape=(size, size)).tocsr())
        hubs = sorted(self.clones, key=self.clones.__getitem__)
        origin = np.concatenate(
            [np.arange(self.n), np.asarray([k[0] for k in hubs], dtype=np.int64)]
        )
        return Restricted(csr, origin.astype(np.int64), {k: v[1] for k, v in self.extra.items()})


def _touch_downs(
    sg: SearchGraph, x: int, excluded: set[int] | frozenset[int]
) -> list[tuple[int, float]]:
    """(leg, cost) of the members of hold hub ``x``'s transfer clique a walk may pass through:
    carry the object to that grip and on (the literal walk u -> w -> v, two transfer edges, no
    regrasp), as the arc clone -> (x entered over w's leg), cost twice the leg's.

    Without a blacklist such a walk never beats u -> v; with u -> v forbidden it may be the
    best way on. Grips and hgrips are contracted into arcs, so the search graph has no such
    walk of its own; start and goal slots are nodes and need none.
    """
    g = sg.graph
    legs = np.flatnonzero((g.edge_dst == x + g.hub0) & (g.edge_kind == EdgeKind.TRANSFER))
    legs = legs[~sg.blocked[legs] & ~np.isin(legs, list(excluded))]
    cost = g.edge_base[legs] + g.edge_tie[legs]  # edge_cost of the legs (it sums all edges)
    return [(int(e), 2.0 * float(c)) for e, c in zip(legs, cost, strict=True)]


def expand_restricted(
    sg: SearchGraph, r: Restricted, apath: list[int]
) -> tuple[IntArray, IntArray]:
    """Compact node ids (k,) and edge ids (k-1,) of an augmented path."""
    edges: list[int] = []
    for u, v in zip(apath[:-1], apath[1:], strict=True):
        w = r.witness.get((u, v))
        edges.extend(w if w is not None else sg.witness(int(r.origin[u]), int(r.origin[v])))
    return _walk_edges(sg, int(r.origin[apath[0]]), edges)


# --- helpers -----------------------------------------------------------------------------------


class _Pairs:
    """Hand-over pairs per contracted group arc: edge, legs and cost (under the blocked mask)."""

    def __init__(self, sg: SearchGraph):
        g = sg.graph
        self.n_grip_cedges = g.n_table_edges
        self.n_offline = sg.n_offline_cedges
        self.e_hand, self.e_l, self.e_r, self.order, self.start, cost = _pair_index(sg)
        self.cost = cost.copy()
        self.hold = g.edge_dst - g.hub0  # contracted hold hub of a TRANSFER leg
        b = sg.blocked
        self.cost[b[self.e_hand] | b[self.e_l] | b[self.e_r]] = BIG

    def of_group(self, c: int) -> np.ndarray:
        k = c - self.n_grip_cedges
        return self.order[self.start[k] : self.start[k + 1]]

    def with_leg(self, e: int) -> np.ndarray:
        return np.flatnonzero((self.e_l == e) | (self.e_r == e))

    def leg_at(self, e_hand: int, x: int) -> int:
        """The leg at contracted hold hub ``x`` of hand-over edge ``e_hand`` (-1: not one)."""
        i = e_hand - int(self.e_hand[0]) if len(self.e_hand) else -1
        if i < 0 or i >= len(self.e_hand):
            return -1
        for leg in (int(self.e_l[i]), int(self.e_r[i])):
            if self.hold[leg] == x:
                return leg
        return -1


_PAIR_INDEX: dict[int, tuple[weakref.ref, tuple[np.ndarray, ...]]] = {}


def _pair_index(sg: SearchGraph) -> tuple[np.ndarray, ...]:
    """(e_hand, e_l, e_r, order, start, cost) of the hand-over pairs: their edge and legs, the
    pairs sorted by group with each group's start, and each pair's cost with nothing blocked.
    They depend on the graph only, and the sort and gathers of millions of pairs cost ~1 s a
    replan: built once per graph (the search graphs of one query, blocked edges aside, share
    their ``pair_group`` array)."""
    key = id(sg.pair_group)
    hit = _PAIR_INDEX.get(key)
    if hit is not None and hit[0]() is sg.pair_group:
        return hit[1]
    g = sg.graph
    hand0 = g.e_handover0
    e_hand = hand0 + np.arange(g.n_edges - hand0)
    first_hgrip = g.n_grip
    tr_h = g.e_transfer_hgrip0
    e_l = tr_h + g.edge_src[e_hand] - first_hgrip
    e_r = tr_h + g.edge_dst[e_hand] - first_hgrip
    order = np.argsort(sg.pair_group, kind="stable")
    start = np.searchsorted(sg.pair_group[order], np.arange(sg.n_offline_cedges + 1))
    cost = g.edge_cost[e_hand] + g.edge_tie[e_l] + g.edge_tie[e_r]
    out = (e_hand, e_l, e_r, order, start, cost)
    for k in [k for k, (ref, _) in _PAIR_INDEX.items() if ref() is None]:
        del _PAIR_INDEX[k]
    _PAIR_INDEX[key] = (weakref.ref(sg.pair_group), out)
    return out


def _is_group(sg: SearchGraph, c: int) -> bool:
    return sg.graph.n_table_edges <= c < sg.n_offline_cedges


def _other_end(sg: SearchGraph, c: int, x: int) -> int:
    return int(sg.cedge_v[c] if sg.cedge_u[c] == x else sg.cedge_u[c])


def _arc_position(sg: SearchGraph, u: int, v: int) -> int:
    lo, hi = sg.indptr[u], sg.indptr[u + 1]
    return int(lo + np.searchsorted(sg.indices[lo:hi], v))


def _base_arcs(sg: SearchGraph, cedge_cost: np.ndarray) -> tuple[IntArray, IntArray, np.ndarray]:
    rows = np.repeat(np.arange(sg.n_nodes, dtype=np.int64), np.diff(sg.indptr))
    return rows, sg.indices.astype(np.int64), cedge_cost[sg.arc_cedge]


def _cedges_entering(sg: SearchGraph, pairs: _Pairs, x: int, e_in: int) -> list[int]:
    """Contracted edges whose leg at contracted node ``x`` is compact edge ``e_in``."""
    g = sg.graph
    if e_in >= g.n_edges:
        c = int(sg.qedge_cedge[e_in - g.n_edges])
        return [c] if c >= 0 else []
    if e_in < 2 * g.n_table_edges:
        return [e_in % g.n_table_edges] if g.n_table_edges else []
    if g.edge_kind[e_in] == EdgeKind.TRANSFER:  # an hgrip's hold leg: the groups of its pairs
        groups = np.unique(sg.pair_group[pairs.with_leg(e_in)])
        return [int(pairs.n_grip_cedges + k) for k in groups]
    return []


def _arc_exits(
    sg: SearchGraph,
    pairs: _Pairs,
    cedge_cost: np.ndarray,
    x: int,
    c: int,
    excluded: set[int] | frozenset[int],
) -> list[tuple[int, float, tuple[int, ...]]]:
    """(other end y, cost, witness from x to y) of the ways to leave x over cedge c, without
    the compact edges ``excluded``; a hand-over group gives its best pair per leg at y."""
    y = _other_end(sg, c, x)
    forward = int(sg.cedge_u[c]) == x
    if not _is_group(sg, c):
        w = [int(e) for e in sg.cedge_witness[c] if e >= 0]
        w = w if forward else w[::-1]
        if excluded & set(w) or cedge_cost[c] >= BIG:
            return []
        return [(y, float(cedge_cost[c]), tuple(w))]
    members = pairs.of_group(c)
    legs_x = pairs.e_l[members] if forward else pairs.e_r[members]
    legs_y = pairs.e_r[members] if forward else pairs.e_l[members]
    hand = pairs.e_hand[members]
    ok = ~np.isin(legs_x, list(excluded)) & ~np.isin(hand, list(excluded))
    out: dict[int, tuple[float, tuple[int, ...]]] = {}
    ok &= pairs.cost[members] < BIG
    for m in np.flatnonzero(ok):
        cost = float(pairs.cost[members[m]])
        ly = int(legs_y[m])
        if ly not in out or cost < out[ly][0]:
            out[ly] = (cost, (int(legs_x[m]), int(hand[m]), ly))
    return [(y, cost, w) for cost, w in out.values()]


def _walk_edges(sg: SearchGraph, start: int, edges: list[int]) -> tuple[IntArray, IntArray]:
    graph = sg.graph
    e = np.asarray(edges, dtype=np.int64)
    src, dst, _ = edge_endpoints(graph, e)
    nodes = [start + graph.hub0]
    for s, d in zip(src, dst, strict=True):
        nodes.append(int(d) if s == nodes[-1] else int(s))
    return np.asarray(nodes, dtype=np.int64), e
