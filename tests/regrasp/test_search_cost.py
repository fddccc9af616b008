"""search.cost=time: the compact graph with a hand-over weighed against a table regrasp finds the
least-cost path of the literal graph with that hand-over weight; ties never change the best base
cost; the default costs are the paper's counts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.regrasp.kinds import COST_STEP, time_costs
from pipeline.regrasp.search import build_search_graphs, plan
from pipeline.regrasp.search_graph import contract
from pipeline.regrasp.super_graph import GraphConfig, build_super_graph

from .literal import literal_cost, literal_graph, random_instance
from .test_graph import CONDITIONS, GRAPHS, HAND, PAIRS, TABLE, query


@pytest.mark.parametrize("h", [0.5, 0.35, 1.6])
def test_time_costs_find_the_literal_least_time_path(h: float) -> None:
    """On random instances every planner and condition finds a path of the literal graph's least
    cost (transit cliques 1, hand-overs ``h``); the instances need both kinds of step."""
    kind_cost = (0.5, 0.0, h, 0.0)
    mixed = 0
    for seed in range(30):
        rng = np.random.default_rng(seed)
        table, hand, pairs, q = random_instance(rng)
        for planner, arm in GRAPHS.values():
            cfg = GraphConfig(planner, arm, kind_cost=kind_cost)
            search = contract(build_super_graph(table, hand, pairs, cfg, n_grasps=8))
            lit = literal_graph(table, hand, pairs, q, planner, arm, handover_weight=h)
            for cond in CONDITIONS:
                expected = literal_cost(lit, q, cond)
                r = plan(search, q, cond)
                where = f"seed {seed} {planner}/{arm} {cond} h={h}"
                if math.isinf(expected):
                    assert not r.success, where
                    continue
                assert r.success, where
                base = r.n_regrasp + h * r.n_handover
                assert base == pytest.approx(expected, abs=1e-9), where
                assert 0.0 < r.path_cost - base < COST_STEP, where  # the ties stay below a step
                mixed += r.n_regrasp > 0 and r.n_handover > 0
    assert mixed >= 5, "instances too easy: no path mixes regrasps and hand-overs"


def test_a_cheaper_handover_replaces_a_table_regrasp() -> None:
    """The object held by the right arm in grasp 3 or the left in grasp 5, to be placed by the
    left in grasp 6: a hand-over (right 3 to left 6) or a table regrasp (left 5 to 6 at pose 2)
    solves it. By count the two tie; by time the hand-over, half a regrasp's time, wins."""
    q = query([(0, 3), (1, 5)], [(1, 6)])
    counts = build_search_graphs(TABLE, HAND, PAIRS, n_grasps=10)["auto"]
    by_time = build_search_graphs(TABLE, HAND, PAIRS, n_grasps=10, kind_cost=time_costs(16, 8))
    r_count, r_time = plan(counts, q), plan(by_time["auto"], q)
    assert r_count.success and r_count.n_regrasp + r_count.n_handover == 1
    assert r_time.success and (r_time.n_regrasp, r_time.n_handover) == (0, 1)
    assert r_time.path_cost < 0.5 + COST_STEP < r_count.path_cost
    # a hand-over that takes twice a regrasp's time loses to the regrasp
    slow = build_search_graphs(TABLE, HAND, PAIRS, n_grasps=10, kind_cost=time_costs(8, 16))
    assert (plan(slow["auto"], q).n_regrasp, plan(slow["auto"], q).n_handover) == (1, 0)


def test_time_costs_round_to_steps_and_refuse_nonsense() -> None:
    assert time_costs(15.3, 7.7) == (0.5, 0.0, 0.5, 0.0)
    assert time_costs(10.0, 1e-3)[2] == COST_STEP  # at least one step
    assert time_costs(10.0, 23.0)[2] == pytest.approx(2.3)
    with pytest.raises(ValueError, match="must be > 0"):
        time_costs(0.0, 5.0)
    with pytest.raises(ValueError, match="multiples of"):
        GraphConfig("auto", kind_cost=(0.5, 0.0, 0.333, 0.0))
    assert GraphConfig().counts and not GraphConfig(kind_cost=time_costs(15.3, 7.7)).counts


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["search.cost=fastest"], "the costs are regrasps"),
        (["search.cost=time", "search.handover_s=0"], "execution times must be > 0"),
    ],
)
def test_a_bad_search_cost_is_one_clear_error(tmp_path, overrides, message) -> None:  # noqa: ANN001
    from pipeline.errors import ConfigError
    from pipeline.inputs.online import search_kind_cost
    from tests.conftest import make_config

    with pytest.raises(ConfigError, match=message):
        search_kind_cost(make_config(tmp_path, overrides))
    assert search_kind_cost(make_config(tmp_path)) is None  # the default: the paper's counts
    assert search_kind_cost(make_config(tmp_path, ["search.cost=time"])) == time_costs(15.3, 7.7)
