"""The compact super graph against the paper's literal clique graph, and hand-made tasks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.regrasp.blacklist import Blacklist, handover_carry
from pipeline.regrasp.search import (
    DISCONNECTED,
    NO_GOAL_GRASP,
    NOT_APPLICABLE,
    Query,
    build_search_graphs,
    compact_cost,
    plan,
    plan_with,
    replan,
)
from pipeline.regrasp.search_graph import contract
from pipeline.regrasp.super_graph import (
    EdgeKind,
    GraphConfig,
    Grips,
    HandoverPairs,
    NodeKind,
    build_super_graph,
    rest_groups,
)

from .literal import (
    literal_cost,
    literal_cost_restricted,
    literal_graph,
    literal_remove,
    random_instance,
    step_nodes,
)

GRAPHS = {"single-right": ("single", 0), "single-left": ("single", 1), "dual": ("dual", 0)}
GRAPHS["auto"] = ("auto", 0)
CONDITIONS = [None, "ir-gr", "il-gl", "ir-gl", "il-gr"]


def check_against_literal(seed: int, cross: bool, partial_regrasp: bool | None = None) -> list[int]:
    """Compare every planner and condition on one random instance; return the counts found."""
    rng = np.random.default_rng(seed)
    table, hand, pairs, query = random_instance(rng)
    counts = []
    for name, (planner, arm) in GRAPHS.items():
        cfg = GraphConfig(planner, arm, cross)
        graph = build_super_graph(table, hand, pairs, cfg, n_grasps=8)
        search = contract(graph)
        lit = literal_graph(table, hand, pairs, query, planner, arm, cross, partial_regrasp)
        for cond in CONDITIONS:
            expected = literal_cost(lit, query, cond)
            result = plan(search, query, cond, partial_regrasp)
            reference = compact_cost(graph, query, cond, partial_regrasp)
            where = f"seed {seed} {name} {cond} cross={cross}"
            if math.isinf(expected):
                assert not result.success, where
                assert math.isinf(reference), where
                continue
            assert result.success, where
            assert result.n_regrasp + result.n_handover == expected, where
            assert math.floor(result.path_cost) == expected, where
            assert math.floor(reference) == expected, where
            assert 0.0 < result.path_cost - expected < 0.5, where
            # contraction keeps ties exact but for two hand-overs in a row at one pose
            assert result.path_cost >= reference - 1e-12, where
            if result.n_handover < 2:
                assert result.path_cost == pytest.approx(reference, abs=1e-12), where
            counts.append(int(expected))
    return counts


@pytest.mark.parametrize("cross", [False, True])
def test_equal_costs_to_literal_graph(cross: bool) -> None:
    counts = [c for seed in range(40) for c in check_against_literal(seed, cross)]
    assert len(set(counts)) >= 3, f"instances too easy: counts {sorted(set(counts))}"


def test_dual_with_partial_regrasp_matches_literal() -> None:
    for seed in range(15):
        check_against_literal(seed, cross=False, partial_regrasp=True)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    n_poses=st.integers(1, 6),
    n_handover=st.integers(0, 4),
    p=st.floats(0.1, 0.6),
)
def test_equal_costs_property(seed: int, n_poses: int, n_handover: int, p: float) -> None:
    rng = np.random.default_rng(seed)
    table, hand, pairs, query = random_instance(rng, n_poses, 8, n_handover, p, p, p)
    for planner, arm in GRAPHS.values():
        graph = build_super_graph(table, hand, pairs, GraphConfig(planner, arm), n_grasps=8)
        lit = literal_graph(table, hand, pairs, query, planner, arm)
        for cond in CONDITIONS:
            expected = literal_cost(lit, query, cond)
            result = plan(contract(graph), query, cond)
            got = result.n_regrasp + result.n_handover if result.success else math.inf
            assert got == expected


def _count(result) -> float:  # noqa: ANN001 - a PlanResult
    return result.n_regrasp + result.n_handover if result.success else math.inf


def _blocked_instance(seed: int, cross: bool):  # noqa: ANN202 - a test helper's tuple
    """A random instance, half its table poses touching the robot at rest, three openings."""
    rng = np.random.default_rng(seed)
    table, hand, pairs, query = random_instance(rng, p_table=0.45)
    blocked = rng.random(5) < 0.5
    opening = rng.choice([0.04, 0.05, 0.06], size=8)
    group = rest_groups(table, blocked, opening, cross)
    grouped = Grips(table.arm, table.pose_id, table.grasp_id, table.q, group)
    literal = {"blocked": frozenset(np.flatnonzero(blocked).tolist()), "opening": opening}
    return table, grouped, hand, pairs, query, literal


@pytest.mark.parametrize("cross", [False, True])
def test_regrasps_where_the_object_touches_the_robot_at_rest_keep_their_opening(cross: bool):
    """At a table pose whose object touches the robot at rest, an arm cannot go home to change
    its opening, so its regrasps there keep the opening (and the other arm cannot take over):
    the grouped build equals the literal graph with those transit edges left out, and it
    differs from the build without groups on some tasks."""
    changed = 0
    for seed in range(40):
        table, grouped, hand, pairs, query, literal = _blocked_instance(seed, cross)
        for planner, arm in GRAPHS.values():
            cfg = GraphConfig(planner, arm, cross)
            search = contract(build_super_graph(grouped, hand, pairs, cfg, n_grasps=8))
            free = contract(build_super_graph(table, hand, pairs, cfg, n_grasps=8))
            lit = literal_graph(table, hand, pairs, query, planner, arm, cross, **literal)
            for cond in CONDITIONS:
                expected = literal_cost(lit, query, cond)
                got = _count(plan(search, query, cond))
                assert got == expected, f"seed {seed} {planner}-{arm} {cond}"
                changed += _count(plan(free, query, cond)) != got
    assert changed >= 5


def test_a_graph_with_every_rest_group_0_is_the_graph_without_groups() -> None:
    table, hand, pairs, _ = random_instance(np.random.default_rng(5))
    zeros = Grips(table.arm, table.pose_id, table.grasp_id, table.q, np.zeros(len(table)))
    a = build_super_graph(table, hand, pairs, n_grasps=8)
    b = build_super_graph(zeros, hand, pairs, n_grasps=8)
    for name in ("node_kind", "node_arm", "node_pose", "node_grasp", "edge_src", "edge_dst"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a.edge_cost, b.edge_cost)
    assert (a.node_rest_group[: a.n_grip + a.n_hgrip] <= 0).all()


def test_rest_groups_rebuild_from_the_node_table() -> None:
    from pipeline.inputs.online import search_graphs_from_tables
    from pipeline.regrasp.kinds import prepare_inputs
    from pipeline.stages.graph import edge_frame, node_frame

    table, grouped, hand, pairs, query, _ = _blocked_instance(2, cross=False)
    graph = build_super_graph(grouped, hand, pairs, n_grasps=8)
    t_clean, h_clean, *_ = prepare_inputs(grouped, hand, pairs, graph.config, 8)
    rebuilt = search_graphs_from_tables(
        node_frame(graph, t_clean, h_clean), edge_frame(graph), 8, cross_arm=False
    )["auto"].graph
    assert rebuilt.n_rest == graph.n_rest > build_super_graph(table, hand, pairs, n_grasps=8).n_rest
    assert np.array_equal(rebuilt.node_rest_group, graph.node_rest_group)
    assert np.array_equal(rebuilt.edge_cost, graph.edge_cost)


def _assert_same_arrays(a: object, b: object, where: str) -> None:
    """Every field of two (nested) graph dataclasses equal: arrays element-wise and in dtype."""
    for f in dataclasses.fields(a):  # type: ignore[arg-type]
        x, y, name = getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}"
        if dataclasses.is_dataclass(x):
            _assert_same_arrays(x, y, name)
        elif isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), name
        else:
            assert x == y, name


@pytest.mark.parametrize("cross", [False, True])
def test_all_planners_graphs_built_together_equal_each_built_alone(cross: bool) -> None:
    """build_search_graphs cleans the inputs once for dual and auto: every graph and its
    contraction is what building that planner's graph alone gives."""
    for seed in range(12):
        _, grouped, hand, pairs, _, _ = _blocked_instance(seed, cross)
        together = build_search_graphs(grouped, hand, pairs, cross, n_grasps=8)
        assert list(together) == list(GRAPHS)
        for name, (planner, arm) in GRAPHS.items():
            cfg = GraphConfig(planner, arm, cross)
            alone = contract(build_super_graph(grouped, hand, pairs, cfg, n_grasps=8))
            _assert_same_arrays(together[name], alone, f"seed {seed} {name}")


def test_tie_break_never_changes_counts() -> None:
    for seed in range(20):
        table, hand, pairs, query = random_instance(np.random.default_rng(seed))
        bare = [Grips(g.arm, g.pose_id, g.grasp_id) for g in (table, hand)]
        q_none = Query(query.start_arm, query.start_grasp, query.goal_arm, query.goal_grasp)
        with_q = contract(build_super_graph(table, hand, pairs, n_grasps=8))
        without = contract(build_super_graph(bare[0], bare[1], pairs, n_grasps=8))
        for cond in CONDITIONS:
            a, b = plan(with_q, query, cond), plan(without, q_none, cond)
            assert a.success == b.success
            assert (a.n_regrasp + a.n_handover) == (b.n_regrasp + b.n_handover)


@pytest.mark.parametrize("planner", ["single", "dual", "auto"])
def test_removed_edges_match_literal(planner: str) -> None:
    """Removing a compact edge (``without_edges``) equals removing what it stands for."""
    replans = 0
    for seed in range(30):
        rng = np.random.default_rng(seed)
        table, hand, pairs, query = random_instance(rng, p_table=0.5, p_hand=0.5, p_pair=0.5)
        graph = build_super_graph(table, hand, pairs, GraphConfig(planner), n_grasps=8)
        lit = literal_graph(table, hand, pairs, query, planner)
        search, result = contract(graph), plan(contract(graph), query)
        while result.success:
            edge = int(rng.choice(result.edges))
            literal_remove(lit, graph, edge)
            search = search.without_edges([edge])
            result = plan(search, query)
            assert edge not in result.edges.tolist()
            got = result.n_regrasp + result.n_handover if result.success else math.inf
            assert got == literal_cost(lit, query, None), f"seed {seed}"
            replans += 1
    assert replans > 30


# --- hand-made tasks --------------------------------------------------------------------------


def grips(rows: list[tuple[int, int, int]]) -> Grips:
    a = np.asarray(rows, dtype=np.int64).reshape(-1, 3)
    return Grips(a[:, 0], a[:, 1], a[:, 2])


def query(start: list[tuple[int, int]], goal: list[tuple[int, int]]) -> Query:
    s = np.asarray(start, dtype=np.int64).reshape(-1, 2)
    g = np.asarray(goal, dtype=np.int64).reshape(-1, 2)
    return Query(s[:, 0], s[:, 1], g[:, 0], g[:, 1])


TABLE = grips([(0, 0, 1), (0, 0, 2), (0, 1, 2), (0, 1, 3), (1, 0, 5), (1, 2, 5), (1, 2, 6)])
HAND = grips([(0, 0, 3), (1, 0, 6), (0, 1, 1), (1, 1, 9)])
PAIRS = HandoverPairs([0, 1], [6, 9], [3, 1])  # (h=1, left 9, right 1): left g9 is not feasible


@pytest.fixture(scope="module")
def graphs() -> dict:
    return build_search_graphs(TABLE, HAND, PAIRS, n_grasps=10)


def test_shared_grasp_needs_no_regrasp(graphs: dict) -> None:
    for planner in ("single", "dual", "auto"):
        r = plan_with(graphs, planner, "ir-gr", query([(0, 7)], [(0, 7)]))
        assert r.success and r.n_regrasp == 0 and r.n_handover == 0
        assert [s.kind for s in r.steps] == ["pick", "transfer", "place"]
        assert r.arms_used == (0,)


def test_one_table_regrasp(graphs: dict) -> None:
    q = query([(0, 1)], [(0, 2)])
    r = plan_with(graphs, "auto", "ir-gr", q)
    assert r.success and (r.n_regrasp, r.n_handover) == (1, 0)
    regrasp = [s for s in r.steps if s.kind == "regrasp-on-table"]
    assert len(regrasp) == 1 and regrasp[0].pose_id == 0
    assert (regrasp[0].grasp_id, regrasp[0].next_grasp_id) == (1, 2)
    assert plan_with(graphs, "single", "ir-gr", q).n_regrasp == 1
    assert plan_with(graphs, "dual", "ir-gr", q).failure == DISCONNECTED


def test_one_handover(graphs: dict) -> None:
    """Initial pose graspable by the right arm only, goal by the left only."""
    q = query([(0, 3)], [(1, 6)])
    r = plan_with(graphs, "auto", None or "ir-gl", q)
    assert r.success and (r.n_regrasp, r.n_handover) == (0, 1)
    assert r.arms_used == (0, 1)
    hand = [s for s in r.steps if s.kind == "hand-over"]
    assert len(hand) == 1 and hand[0].handover_id == 0
    assert (hand[0].arm, hand[0].grasp_id, hand[0].next_arm, hand[0].next_grasp_id) == (0, 3, 1, 6)
    assert plan(graphs["auto"], q).n_handover == 1  # no condition: same answer
    assert plan_with(graphs, "dual", "ir-gl", q).n_handover == 1
    assert plan_with(graphs, "single", "ir-gl", q).failure == NOT_APPLICABLE
    assert plan_with(graphs, "single", "ir-gr", q).failure == NO_GOAL_GRASP


def test_mixed_regrasp_then_handover(graphs: dict) -> None:
    r = plan_with(graphs, "auto", "ir-gl", query([(0, 1)], [(1, 6)]))  # 1 -> 2 -> 3 on the table
    assert r.success and (r.n_regrasp, r.n_handover) == (2, 1)
    kinds = [s.kind for s in r.steps]
    assert kinds.count("regrasp-on-table") == 2 and kinds.count("hand-over") == 1


def test_unreachable_reports_no_path(graphs: dict) -> None:
    for planner in ("single", "dual", "auto"):
        r = plan_with(graphs, planner, "ir-gr", query([(0, 1)], [(0, 8)]))
        assert not r.success and r.failure == DISCONNECTED and math.isinf(r.path_cost)
    r = plan(graphs["auto"], query([], [(0, 1)]))
    assert not r.success and r.failure == "no_start_grasp"


def test_cross_arm_table_regrasp_switch() -> None:
    table = grips([(0, 0, 1), (1, 0, 2)])
    q = query([(0, 1)], [(1, 2)])
    off = build_search_graphs(table, n_grasps=3)
    on = build_search_graphs(table, allow_cross_arm_table_regrasp=True, n_grasps=3)
    assert plan_with(off, "auto", "ir-gl", q).failure == DISCONNECTED
    r = plan_with(on, "auto", "ir-gl", q)
    assert r.success and (r.n_regrasp, r.n_handover) == (1, 0) and r.arms_used == (0, 1)
    step = next(s for s in r.steps if s.kind == "regrasp-on-table")
    assert (step.arm, step.next_arm) == (0, 1)


# --- structure ---------------------------------------------------------------------------------


def test_graph_structure() -> None:
    table, hand, pairs, _ = random_instance(np.random.default_rng(3))
    g = build_super_graph(table, hand, pairs, n_grasps=8)
    csr = g.csr()
    assert (csr != csr.T).nnz == 0
    assert csr.nnz == 2 * g.n_edges
    kinds = g.node_kind
    assert np.all(np.diff(kinds) >= 0)  # [grips | hgrips | rests | holds]
    src_kind, dst_kind = kinds[g.edge_src], kinds[g.edge_dst]
    table_e = g.edge_kind == EdgeKind.TABLE
    assert np.all(src_kind[table_e] == NodeKind.GRIP) and np.all(dst_kind[table_e] == NodeKind.REST)
    hand_e = g.edge_kind == EdgeKind.HANDOVER
    assert np.all(g.node_arm[g.edge_src[hand_e]] == 1) and np.all(
        g.node_arm[g.edge_dst[hand_e]] == 0
    )
    paired = np.isin(
        np.flatnonzero(kinds == NodeKind.HGRIP), np.r_[g.edge_src[hand_e], g.edge_dst[hand_e]]
    )
    assert paired.all()  # hand-over grips in no pair are left out
    assert np.all(g.edge_tie > 0) and g.edge_tie.max() <= g.weight
    assert set(g.edge_base[table_e]) == {0.5} and set(g.edge_base[hand_e]) == {1.0}


def test_single_graph_holds_one_arm_only() -> None:
    table, hand, pairs, _ = random_instance(np.random.default_rng(4))
    g = build_super_graph(table, hand, pairs, GraphConfig("single", 1), n_grasps=8)
    assert set(g.node_arm.tolist()) == {1}
    assert not np.any(g.node_kind == NodeKind.HGRIP) and not np.any(
        g.edge_kind == EdgeKind.HANDOVER
    )
    d = build_super_graph(table, hand, pairs, GraphConfig("dual"), n_grasps=8)
    assert not np.any(d.node_kind == NodeKind.REST) and not np.any(d.edge_kind == EdgeKind.TABLE)


def test_table_columns() -> None:
    table, hand, pairs, _ = random_instance(np.random.default_rng(5))
    g = build_super_graph(table, hand, pairs, n_grasps=8)
    nodes, edges = g.node_columns(), g.edge_columns()
    assert {len(v) for v in nodes.values()} == {g.n_nodes}
    assert {len(v) for v in edges.values()} == {g.n_edges}
    assert np.array_equal(edges["cost"], edges["base"] + edges["tie"])
    grips_ = nodes["kind"] == NodeKind.GRIP
    assert np.all(nodes["pose_id"][grips_] >= 0) and np.all(nodes["handover_id"][grips_] == -1)


def test_duplicates_and_invalid_pairs_are_dropped() -> None:
    table = grips([(0, 0, 1), (0, 0, 1), (0, 0, 2)])
    hand = grips([(0, 0, 3), (1, 0, 4), (1, 0, 5)])
    pairs = HandoverPairs([0, 0, 0], [4, 4, 7], [3, 3, 3])  # a duplicate; left g7 infeasible
    g = build_super_graph(table, hand, pairs, n_grasps=8)
    assert g.n_grip == 2 and g.n_hgrip == 2  # hgrip(left, 0, 5) is in no pair
    assert int(np.sum(g.edge_kind == EdgeKind.HANDOVER)) == 1
    with pytest.raises(ValueError, match="n_grasps"):
        plan(contract(g), query([(0, 9)], [(0, 1)]))


def test_arm_codes() -> None:
    from pipeline.regrasp.super_graph import arm_codes

    assert arm_codes(["right", "left", "right"]).tolist() == [0, 1, 0]
    with pytest.raises(ValueError, match="arms are"):
        arm_codes(["up"])


def replan_instance(seed: int, planner: str):  # noqa: ANN201 - (rng, query, cond, sg, lit)
    """A random instance for replanning tests: its generator (for the choices to come), query,
    condition, search graph and literal graph."""
    rng = np.random.default_rng(seed)
    table, hand, pairs, query = random_instance(rng, p_table=0.5, p_hand=0.5, p_pair=0.5)
    cond = CONDITIONS[seed % 5] if planner != "single" else None
    graph = build_super_graph(table, hand, pairs, GraphConfig(planner), n_grasps=8)
    return rng, query, cond, contract(graph), literal_graph(table, hand, pairs, query, planner)


@pytest.mark.parametrize("planner", ["single", "dual", "auto"])
def test_alg1_blacklists_exactly_the_failed_transition(planner: str) -> None:
    """Alg. 1 as the paper states it: a failed step removes exactly its literal (directed)
    edge -- the pick its start node, the place its goal node, a dual-arm carry to a hand-over
    that pair from that predecessor -- for the rest of the query; equal to the literal graph
    with that single edge removed, over a sequence of replans."""
    replans = 0
    seen: set[str] = set()
    for seed in range(40):
        rng, query, cond, sg, lit = replan_instance(seed, planner)
        no_src: set[tuple] = set()
        no_tgt: set[tuple] = set()
        removed: set[tuple[tuple, tuple]] = set()
        forbidden: set[tuple[tuple, tuple, tuple]] = set()
        bl = Blacklist()
        result = plan(sg, query, cond)
        for _ in range(8):
            if not result.success:
                break
            steps, nodes = result.steps, step_nodes(result.steps)
            # a transfer that ends where it starts is the search graph's way of pricing two
            # hand-overs in a row at one pose (hold hub U-turn): no literal edge of its own
            literal = [k for k in range(len(steps)) if k in (0, len(steps) - 1)]
            literal += [k for k in range(1, len(steps) - 1) if nodes[k] != nodes[k - 1]]
            k = int(rng.choice(literal))
            carry = 0 < k < len(steps) - 1 and steps[k + 1].kind == "hand-over"
            carry = carry and steps[k].at == "handover" and rng.random() < 0.5
            if carry:
                seen.add("carry")
                bl = bl.add(handover_carry(steps[k].block, steps[k + 1].block))
                forbidden.add((nodes[k - 1], nodes[k], nodes[k + 1]))
            else:
                seen.add(steps[k].kind)
                bl = bl.add(steps[k].block)
                if k == 0:
                    no_src.add(nodes[0])
                elif k == len(steps) - 1:
                    no_tgt.add(nodes[-1])
                else:
                    removed.add((nodes[k - 1], nodes[k]))
            result = replan(sg, query, bl, cond)
            got = result.n_regrasp + result.n_handover if result.success else math.inf
            want = literal_cost_restricted(lit, query, cond, removed, forbidden, no_src, no_tgt)
            assert got == want, f"seed {seed}"
            replans += 1
    assert replans > 60
    assert seen >= {"pick", "place", "transfer"} | (
        {"hand-over", "carry"} if planner != "single" else {"regrasp-on-table"}
    ), seen


def _transfers_into(lit, v: tuple) -> set[tuple[tuple, tuple]]:  # noqa: ANN001 - nx.Graph
    """Every directed literal transfer edge into ``v`` (from nodes of its arm and grasp)."""
    return {(u, v) for u in lit.neighbors(v) if u[1] == v[1] and u[-1] == v[-1]}


def _transfers_out_of(lit, u: tuple) -> set[tuple[tuple, tuple]]:  # noqa: ANN001 - nx.Graph
    """Every directed literal transfer edge out of ``u`` (to nodes of its arm and grasp)."""
    return {(u, v) for v in lit.neighbors(u) if v[1] == u[1] and v[-1] == u[-1]}


def _replans_against_literal(planner: str, seed0: int, choose) -> tuple[int, int]:  # noqa: ANN001
    """Replan random instances against the literal graph: each round ``choose(rng, steps,
    nodes, lit)`` gives (transition, literal edges it removes) or None, then the pick or the
    place is blocked instead. Returns (replans, rounds ``choose`` took)."""
    replans, used = 0, 0
    for seed in range(40):
        rng, query, cond, sg, lit = replan_instance(seed0 + seed, planner)
        no_src: set[tuple] = set()
        no_tgt: set[tuple] = set()
        removed: set[tuple[tuple, tuple]] = set()
        bl = Blacklist()
        result = plan(sg, query, cond)
        for _ in range(8):
            if not result.success:
                break
            steps, nodes = result.steps, step_nodes(result.steps)
            for st_ in steps:
                assert bool(st_.arrival) == (st_.kind == "transfer" and st_.at in ("table", "goal"))
                assert bool(st_.departure) == (st_.kind == "transfer")
            chosen = choose(rng, steps, nodes, lit)
            if chosen is not None:
                bl = bl.add(chosen[0])
                removed |= chosen[1]
                used += 1
            else:
                k = int(rng.choice([0, len(steps) - 1]))
                bl = bl.add(steps[k].block)
                (no_src if k == 0 else no_tgt).add(nodes[k])
            result = replan(sg, query, bl, cond)
            got = result.n_regrasp + result.n_handover if result.success else math.inf
            want = literal_cost_restricted(lit, query, cond, removed, set(), no_src, no_tgt)
            assert got == want, f"seed {seed}"
            replans += 1
    return replans, used


def _onto(steps, nodes) -> list[int]:  # noqa: ANN001
    """Transfer steps onto a table or goal grip (a new grip)."""
    return [
        k
        for k in range(1, len(steps) - 1)
        if steps[k].kind == "transfer" and steps[k].at in ("table", "goal")
        and nodes[k] != nodes[k - 1]
    ]  # fmt: skip


@pytest.mark.parametrize("planner", ["single", "dual", "auto"])
def test_a_failed_descend_blacklists_every_transfer_into_its_grip(planner: str) -> None:
    """A transfer step's ``arrival`` (what a failed descend onto its table or goal grip
    blacklists) equals the literal graph without every directed transfer edge into that grip
    (from any grip of the same arm and grasp), over a sequence of replans mixed with ordinary
    one-edge blocks."""

    def choose(rng, steps, nodes, lit):  # noqa: ANN001, ANN202
        onto = _onto(steps, nodes)
        if not onto or rng.random() >= 0.7:
            return None
        k = int(rng.choice(onto))
        return steps[k].arrival, _transfers_into(lit, nodes[k])

    replans, used = _replans_against_literal(planner, 100, choose)
    assert replans > 60 and used > 30


@pytest.mark.parametrize("planner", ["single", "dual", "auto"])
def test_a_failed_lift_blacklists_every_transfer_out_of_its_grip(planner: str) -> None:
    """A transfer step's ``departure`` (what a failed lift out of the grip it starts from
    blacklists: a table grip after a regrasp or a touch-down, a start or goal slot) equals
    the literal graph without every directed transfer edge out of that grip (to any grip of
    the same arm and grasp), over a sequence of replans mixed with arrivals and ordinary
    blocks."""

    def choose(rng, steps, nodes, lit):  # noqa: ANN001, ANN202
        out_of = [
            k
            for k in range(1, len(steps) - 1)
            if steps[k].kind == "transfer" and nodes[k - 1][0] in ("g", "s", "t")
            and nodes[k] != nodes[k - 1]
        ]  # fmt: skip
        onto, r = _onto(steps, nodes), rng.random()
        if out_of and r < 0.6:
            k = int(rng.choice(out_of))
            return steps[k].departure, _transfers_out_of(lit, nodes[k - 1])
        if onto and r < 0.8:
            k = int(rng.choice(onto))
            return steps[k].arrival, _transfers_into(lit, nodes[k])
        return None

    replans, used = _replans_against_literal(planner, 200, choose)
    assert replans > 60 and used > 30, (replans, used)


def test_a_touch_down_on_a_grip_whose_lift_failed_does_not_carry_on() -> None:
    """Right arm, start g1, goal g2, grips g1 and g2 at table poses 0 and 1. With the transfer
    from (pose 1, g2) to the goal blacklisted and the lift out of (pose 0, g2) failed, the
    only walk left would touch the object down at (pose 0, g2) on the way from pose 1 to the
    goal, which lifts it out of (pose 0, g2) again: no plan (as the literal graph says)."""
    from pipeline.regrasp.blacklist import Transition
    from pipeline.regrasp.kinds import QueryEdge
    from pipeline.regrasp.super_graph import query_edge_id

    table = grips([(0, 0, 1), (0, 0, 2), (0, 1, 1), (0, 1, 2)])
    q = query([(0, 1)], [(0, 2)])
    sg = contract(build_super_graph(table, config=GraphConfig("single", 0), n_grasps=3))
    g = sg.graph
    hold = int(g.hold_of[0, 2])

    def leg(pose: int) -> int:  # the transfer edge of grip (right, pose, g2)
        at = (g.node_kind == NodeKind.GRIP) & (g.node_pose == pose) & (g.node_grasp == 2)
        return g.n_table_edges + int(np.flatnonzero(at)[0])

    into_goal = int(query_edge_id(g, np.array([0]), np.array([2]), QueryEdge.GOAL_HOLD)[0])
    no_goal_from_1 = Transition(turns=((hold, leg(1), into_goal),))
    no_lift_at_0 = Transition(entries=((hold, leg(0)),))
    first = replan(sg, q, Blacklist().add(no_goal_from_1))
    assert first.success and first.n_regrasp == 1
    assert [s.pose_id for s in first.steps if s.kind == "regrasp-on-table"] == [0]
    assert not replan(sg, q, Blacklist().add(no_goal_from_1).add(no_lift_at_0)).success
    assert replan(sg, q, Blacklist().add(no_lift_at_0)).success  # via pose 1


def test_pairs_in_any_order_build_the_same_graph() -> None:
    """The build takes sorted, unique pairs as they come (the handover stage writes them so)
    and sorts the others: shuffled pairs with duplicates give the same arrays."""
    table, hand, pairs, _ = random_instance(
        np.random.default_rng(8), n_handover=4, p_hand=0.6, p_pair=0.6
    )
    assert len(pairs) > 20
    rng = np.random.default_rng(9)
    rows = np.r_[rng.permutation(len(pairs)), rng.integers(0, len(pairs), 10)]
    mixed = HandoverPairs(pairs.handover_id[rows], pairs.grasp_left[rows], pairs.grasp_right[rows])
    a = contract(build_super_graph(table, hand, pairs, n_grasps=8))
    b = contract(build_super_graph(table, hand, mixed, n_grasps=8))
    for name in ("edge_src", "edge_dst", "edge_cost"):
        np.testing.assert_array_equal(getattr(a.graph, name), getattr(b.graph, name))
    np.testing.assert_array_equal(a.cedge_cost, b.cedge_cost)
    np.testing.assert_array_equal(a.cedge_witness, b.cedge_witness)


def test_first_least_cost_row_per_group_is_the_stable_sorts() -> None:
    from pipeline.regrasp.search_graph import _first_min

    rng = np.random.default_rng(4)
    group = rng.permutation(np.r_[np.arange(300), rng.integers(0, 300, 5000)])
    cost = rng.integers(0, 4, len(group)).astype(float)  # many ties
    order = np.lexsort((cost, group))
    first = order[np.flatnonzero(np.r_[True, np.diff(group[order]) != 0])]
    np.testing.assert_array_equal(_first_min(group, cost), first)


def test_chunked_build_equals_one_chunk_and_sorted_groups(monkeypatch: pytest.MonkeyPatch) -> None:
    """The build's chunks of pairs and its presence-table ranking of hand-over groups change no
    array: pairs in chunks of 7 and of all, int32 and int64 pair columns, groups ranked and
    sorted (np.unique) give the same super and search graphs for every planner."""
    import importlib

    import pipeline.regrasp.kinds as kinds

    contract_mod = importlib.import_module("pipeline.regrasp.search_graph")
    table, hand, pairs, _ = random_instance(
        np.random.default_rng(8), n_handover=5, p_hand=0.6, p_pair=0.6
    )
    assert len(pairs) > 50
    cols = (pairs.handover_id, pairs.grasp_left, pairs.grasp_right)
    narrow = HandoverPairs(*(a.astype(np.int32) for a in cols))
    assert narrow.grasp_left.dtype == np.int32 and pairs.grasp_left.dtype == np.int64

    def arrays(pairs: HandoverPairs) -> dict[str, np.ndarray]:
        out = {}
        for name, (planner, arm) in GRAPHS.items():
            s = contract(build_super_graph(table, hand, pairs, GraphConfig(planner, arm), 8))
            for obj, prefix in ((s, ""), (s.graph, "graph.")):
                for k, v in vars(obj).items():
                    if isinstance(v, np.ndarray):
                        out[f"{name} {prefix}{k}"] = v
        return out

    def same(got: dict[str, np.ndarray], want: dict[str, np.ndarray]) -> None:
        assert got.keys() == want.keys()
        for k, v in want.items():
            np.testing.assert_array_equal(got[k], v, err_msg=k)
            assert got[k].dtype == v.dtype, k

    reference = arrays(pairs)  # one chunk, groups ranked by the presence table
    monkeypatch.setattr(kinds, "PAIR_CHUNK", 7)
    same(arrays(pairs), reference)
    same(arrays(narrow), reference)
    calls: list[int] = []
    unique = np.unique
    monkeypatch.setattr(np, "unique", lambda *a, **k: calls.append(1) or unique(*a, **k))
    arrays(pairs)
    ranked = len(calls)
    monkeypatch.setattr(contract_mod, "DENSE_CELLS", 0)
    monkeypatch.setattr(contract_mod, "DENSE_PER_PAIR", 0)
    same(arrays(pairs), reference)  # groups sorted instead
    assert len(calls) - ranked > ranked  # one more np.unique per graph with hand-overs
