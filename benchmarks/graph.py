"""Super-graph build and query time on a synthetic instance at the paper's scale.

    python benchmarks/graph.py [--queries 100] [--out reports/benchmarks/graph.json]

Instance (defaults): 2 arms x 240 table poses x 300 grasps, 30 % of (arm, pose, grasp) feasible;
27 x 336 hand-over poses, 10 % of (arm, pose, grasp) feasible, 20 collision-free pairs per pose;
6-dof joint configurations (uniform, for tie-break costs).

Queries: ``random`` (30 % of each arm's grasps feasible at the initial and at the goal pose:
mostly solved by a direct transfer) and ``disjoint`` (5 %, start grasps from the lower half of
the ids, goal grasps from the upper half). Conditions cycle over ir-gr, il-gl, ir-gl, il-gr
(single: the first two). Writes ``reports/benchmarks/graph.json``; wall seconds on this machine.
``--smoke``: 10 poses x 20 grasps, 20 hand-over poses, 5 queries.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy
from harness import Bench, parser
from scipy.sparse.csgraph import dijkstra

from pipeline.regrasp.search import (
    Query,
    augmented_csr,
    build_search_graphs,
    plan,
    plan_with,
    query_edges,
)
from pipeline.regrasp.search_graph import contract
from pipeline.regrasp.super_graph import GraphConfig, Grips, HandoverPairs, build_super_graph

CONDITIONS = ("ir-gr", "il-gl", "ir-gl", "il-gr")


def random_grips(
    rng: np.random.Generator, n_poses: int, n_grasps: int, p: float, dof: int
) -> Grips:
    """Each (arm, pose, grasp) feasible with probability p; q uniform in [-pi, pi]."""
    keep = rng.random((2, n_poses, n_grasps)) < p
    arm, pose, grasp = np.nonzero(keep)
    return Grips(arm, pose, grasp, rng.uniform(-np.pi, np.pi, (len(arm), dof)))


def random_pairs(
    rng: np.random.Generator, hand: Grips, n_poses: int, per_pose: int
) -> HandoverPairs:
    """``per_pose`` random (left, right) pairs at every hand-over pose with grips of both arms."""
    left, right = hand.arm == 1, hand.arm == 0
    pose = np.repeat(np.arange(n_poses), per_pose)
    picks = []
    for side in (left, right):
        counts = np.bincount(hand.pose_id[side], minlength=n_poses)
        starts = np.r_[0, np.cumsum(counts)[:-1]]
        idx = starts[pose] + (rng.random(len(pose)) * counts[pose]).astype(np.int64)
        picks.append((hand.grasp_id[side], idx, counts[pose] > 0))
    ok = picks[0][2] & picks[1][2]
    gl = picks[0][0][np.minimum(picks[0][1], len(picks[0][0]) - 1)]
    gr = picks[1][0][np.minimum(picks[1][1], len(picks[1][0]) - 1)]
    return HandoverPairs(pose[ok], gl[ok], gr[ok])


def random_query(
    rng: np.random.Generator, n_grasps: int, p: float, dof: int, disjoint: bool = False
) -> Query:
    """G_i and G_g with each (arm, grasp) feasible with probability p; ``disjoint``: start grasps
    from the lower half of the ids, goal grasps from the upper half (no direct transfer)."""
    s = random_grips(rng, 1, n_grasps, p, dof)
    g = random_grips(rng, 1, n_grasps, p, dof)
    if disjoint:
        s, g = s.take(s.grasp_id < n_grasps // 2), g.take(g.grasp_id >= n_grasps // 2)
    return Query(s.arm, s.grasp_id, g.arm, g.grasp_id, s.q, g.q)


def timed(fn: Callable[[], Any], repeat: int = 1) -> tuple[float, Any]:
    """Best wall time of ``repeat`` calls and the last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def query_stats(results: list, total_s: list[float]) -> dict[str, float]:
    ok = [r for r in results if r.success]
    connect = [r.timings.get("connect_s", 0.0) for r in results]
    search = [r.timings.get("search_s", 0.0) for r in results]
    return {
        "queries": len(results),
        "success_rate": len(ok) / max(len(results), 1),
        "median_s": float(np.median(total_s)),
        "p90_s": float(np.percentile(total_s, 90)),
        "max_s": float(np.max(total_s)),
        "median_connect_s": float(np.median(connect)),
        "median_search_s": float(np.median(search)),
        "mean_regrasp": float(np.mean([r.n_regrasp for r in ok])) if ok else 0.0,
        "mean_handover": float(np.mean([r.n_handover for r in ok])) if ok else 0.0,
    }


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--poses", type=int, default=240)
    ap.add_argument("--grasps", type=int, default=300)
    ap.add_argument("--p-table", type=float, default=0.3)
    ap.add_argument("--handover-poses", type=int, default=27 * 336)
    ap.add_argument("--p-handover", type=float, default=0.1)
    ap.add_argument("--pairs-per-pose", type=int, default=20)
    ap.add_argument("--p-query", type=float, default=0.3)
    ap.add_argument("--p-query-hard", type=float, default=0.05)
    ap.add_argument("--dof", type=int, default=6)
    ap.add_argument("--queries", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.smoke:
        args.poses, args.grasps, args.handover_poses, args.queries = 10, 20, 20, 5
    bench = Bench("graph", args)
    rng = np.random.default_rng(args.seed)

    table = random_grips(rng, args.poses, args.grasps, args.p_table, args.dof)
    hand = random_grips(rng, args.handover_poses, args.grasps, args.p_handover, args.dof)
    pairs = random_pairs(rng, hand, args.handover_poses, args.pairs_per_pose)
    queries = {
        "random": [
            random_query(rng, args.grasps, args.p_query, args.dof) for _ in range(args.queries)
        ],
        "disjoint": [
            random_query(rng, args.grasps, args.p_query_hard, args.dof, disjoint=True)
            for _ in range(args.queries)
        ],
    }

    cfg = GraphConfig("auto")
    build_s, graph = timed(lambda: build_super_graph(table, hand, pairs, cfg, args.grasps), 3)
    contract_s, search = timed(lambda: contract(graph), 3)
    all_s, graphs = timed(lambda: build_search_graphs(table, hand, pairs, n_grasps=args.grasps))

    out: dict[str, Any] = {
        "instance": {
            **{k: v for k, v in vars(args).items() if k not in ("out", "smoke")},
            "table_grips": len(table),
            "handover_grips": len(hand),
            "handover_pairs": len(pairs),
        },
        "super_graph": graph.stats(),
        "search_graph": {"nodes": search.n_nodes, "arcs": search.n_arcs},
        "build_super_graph_s": build_s,
        "contract_s": contract_s,
        "build_all_planners_s": all_s,
        "query": {},
    }
    plan(search, queries["random"][0])  # warm-up
    for kind, qs in queries.items():
        for planner in ("single", "dual", "auto"):
            results, total = [], []
            for i, q in enumerate(qs):
                cond = CONDITIONS[i % 4] if planner != "single" else CONDITIONS[i % 2]
                t = time.perf_counter()
                results.append(plan_with(graphs, planner, cond, q))
                total.append(time.perf_counter() - t)
            out["query"][f"{kind}/{planner}"] = query_stats(results, total)

    res = plan(search, queries["disjoint"][0])
    if res.success:
        out["without_edges_s"], _ = timed(lambda: search.without_edges(res.edges[:1]), 3)
    out["uncontracted_reference"] = uncontracted(graph, queries["disjoint"][:3])
    out["versions"] = {"numpy": np.__version__, "scipy": scipy.__version__}
    bench.write(out)
    print(json.dumps(out, indent=2))


def uncontracted(graph: Any, queries: list[Query]) -> dict[str, float]:
    """Per-query cost of the alternative: stack the query onto the full compact CSR (copies it)
    and run Dijkstra there."""
    stack, search = [], []
    for q in queries:
        qe = query_edges(graph, q)
        t, csr = timed(lambda qe=qe: augmented_csr(graph, qe))
        stack.append(t)
        src = graph.start_node(q.start_arm, q.start_grasp)
        t, _ = timed(lambda csr=csr, src=src: dijkstra(csr, indices=src, min_only=True))
        search.append(t)
    return {
        "queries": len(queries),
        "median_stack_s": float(np.median(stack)),
        "median_dijkstra_s": float(np.median(search)),
    }


if __name__ == "__main__":
    main()
