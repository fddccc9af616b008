"""``graph`` stage: the compact super regrasp graph of one robot x object.

Reads ``ikcd/<robot>/<object>`` (feasible table grips, and the table poses where the object
touches the robot at rest: there a regrasp keeps its opening), ``handover/<robot>/<object>``
(feasible hand-over grips and collision-free pairs) and ``grasps/<gripper>/<object>`` (the number
of grasps, and their openings); writes ``data/processed/graph/<robot>/<object>/nodes.parquet``
and ``edges.parquet``: the ``auto`` planner's super graph
(:func:`pipeline.regrasp.super_graph.build_super_graph`), whose grip and hgrip nodes carry their
arm configuration ``q``.

Loading for search (:func:`pipeline.inputs.online.load_search_graphs`) rebuilds the search
graphs of every planner (``single-right``, ``single-left``, ``dual``, ``auto``) *from the nodes
and edges tables* (~0.6 s at the paper's scale, see ``benchmarks/graph.py``).
"""

from __future__ import annotations

import logging

import numpy as np
import polars as pl

from pipeline import catalog, io, schemas
from pipeline.columns import q_matrix, q_series
from pipeline.config import Config
from pipeline.memory import MEMORY_FIX, check_memory, current_rss_bytes
from pipeline.regrasp.kinds import prepare_inputs
from pipeline.regrasp.super_graph import (
    GraphConfig,
    Grips,
    HandoverPairs,
    SuperGraph,
    arm_codes,
    build_super_graph,
    rest_groups,
)
from pipeline.robot.gripper import Gripper
from pipeline.timing import timed
from pipeline.vocab import OK

log = logging.getLogger(__name__)

# the stage's peak per hand-over pair: 2.64 GB for 15.2 M on nextage x ttube at paper scale
# (reading only the feasible rows; 5.22 GB when it read all 34.8 M candidates), rounded up;
# checked once the pairs are read, less the memory the stage has taken by then
BYTES_PER_HANDOVER_EDGE = 175


def _ok(df: pl.DataFrame) -> pl.DataFrame:
    """The rows with status ok (the frame itself when it holds no others: no copy)."""
    return df if (df["status"] == OK).all() else df.filter(pl.col("status") == OK)


def ok_grips(df: pl.DataFrame, pose_col: str) -> Grips:
    """Feasible rows (status ok) of ``ikcd`` (pose_col pose_id) or ``handover_grasps``
    (handover_id) as :class:`Grips` with ``q`` = q_grasp, (n, dof) rad."""
    ok = _ok(df)
    return Grips(
        arm_codes(ok["arm"].to_numpy()),
        ok[pose_col].to_numpy(),
        ok["grasp_id"].to_numpy(),
        q_matrix(ok["q_grasp"]) if ok.height else None,
    )


def ok_pairs(df: pl.DataFrame) -> HandoverPairs:
    ok = _ok(df)
    return HandoverPairs(
        ok["handover_id"].to_numpy(), ok["grasp_left"].to_numpy(), ok["grasp_right"].to_numpy()
    )


def table_grips(
    ikcd: pl.DataFrame, rest: pl.DataFrame, open_jaw_m: np.ndarray, cross: bool
) -> Grips:
    """The feasible table grips of ``ikcd``, with their rest groups: split by opening at the
    poses where ``rest`` (``table_rest``) finds the object touching the robot at rest
    (:func:`~pipeline.regrasp.super_graph.rest_groups`; ``open_jaw_m`` by grasp_id)."""
    grips = ok_grips(ikcd, "pose_id")
    pose_id = rest["pose_id"].to_numpy()
    blocked = np.zeros(int(max(pose_id.max(initial=-1), grips.pose_id.max(initial=-1))) + 1, bool)
    blocked[pose_id] = rest["status"].to_numpy() != OK
    group = rest_groups(grips, blocked, open_jaw_m, cross)
    return Grips(grips.arm, grips.pose_id, grips.grasp_id, grips.q, group)


def compute(
    table: Grips, handover: Grips, pairs: HandoverPairs, n_grasps: int, cross_arm: bool
) -> tuple[SuperGraph, pl.DataFrame, pl.DataFrame]:
    """The auto super graph and its ``nodes`` and ``edges`` tables."""
    config = GraphConfig("auto", allow_cross_arm_table_regrasp=cross_arm)
    graph = build_super_graph(table, handover, pairs, config, n_grasps)
    # the build's cleaned inputs are its grip and hgrip nodes, in node order
    t_clean, h_clean, *_ = prepare_inputs(table, handover, pairs, config, n_grasps)
    return graph, node_frame(graph, t_clean, h_clean), edge_frame(graph)


def node_frame(graph: SuperGraph, table: Grips, handover: Grips) -> pl.DataFrame:
    cols = schemas.NODES.columns
    nodes = graph.node_columns()
    qs = [g.q for g in (table, handover) if len(g) and g.q is not None]
    dof = qs[0].shape[1] if qs else 0
    q = np.full((graph.n_nodes, dof), np.nan)
    for grips, lo in ((table, 0), (handover, graph.n_grip)):
        if len(grips) and grips.q is not None:
            q[lo : lo + len(grips)] = grips.q
    has_q = np.zeros(graph.n_nodes, dtype=bool)
    has_q[: graph.n_grip + graph.n_hgrip] = bool(qs)
    return pl.DataFrame(
        [pl.Series(c, nodes[c], dtype=cols[c]) for c in cols if c != "q"]
        + [q_series("q", q, has_q)]
    )


def edge_frame(graph: SuperGraph) -> pl.DataFrame:
    cols = schemas.EDGES.columns
    edges = graph.edge_columns()
    return pl.DataFrame([pl.Series(c, edges[c], dtype=cols[c]) for c in cols])


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    robot, obj = cfg.robot.name, cfg.object.name
    start_rss = current_rss_bytes()
    with timed(cfg, "graph", robot, obj) as info:
        grasps = catalog.read(cfg, "grasps", columns=["jaw_width_m"])
        n_grasps = grasps.height
        open_jaw = Gripper.from_config(cfg.gripper).open_jaw(grasps["jaw_width_m"].to_numpy())
        ikcd = catalog.read(cfg, "ikcd")
        rest = catalog.read(cfg, "table_rest")
        # the feasible rows only, filtered while reading (drill: 98 M of 124 M pairs), and
        # each frame dropped once it is arrays
        hg = catalog.read(cfg, "handover_grasps", where=("status", OK))
        handover = ok_grips(hg, "handover_id")
        del hg
        pairs = ok_pairs(catalog.read(cfg, "handover_pairs", where=("status", OK)))
        n_pairs = len(pairs)
        if cfg.compute.memory_check:  # the stage's peak, less what it has taken so far
            held = max(0, current_rss_bytes() - start_rss)
            check_memory(
                f"graph {robot}/{obj}",
                n_pairs * BYTES_PER_HANDOVER_EDGE - held,
                f"{n_pairs / 1e6:.1f} M hand-over pairs at ~{BYTES_PER_HANDOVER_EDGE} B each, "
                f"{held / 1e9:.1f} GB of it taken",
                MEMORY_FIX,
            )
        cross = cfg.graph.allow_cross_arm_table_regrasp
        table = table_grips(ikcd, rest, open_jaw, cross)
        del ikcd
        graph, nodes, edges = compute(table, handover, pairs, n_grasps, cross)
        stats = graph.stats()
        meta = {
            "robot": robot,
            "object": obj,
            "planner": "auto",
            "n_grasps": n_grasps,
            "allow_cross_arm_table_regrasp": cross,
            "poses_touching_at_rest": int((rest["status"] != OK).sum()),
            "stats": stats,
        }
        with io.OutputSet() as o:
            o.table(nodes, "nodes", catalog.path(cfg, "nodes"), meta)
            o.table(edges, "edges", catalog.path(cfg, "edges"), meta)
        info.update(stats)
    log.info(
        "graph %s/%s: %d nodes, %d edges; %s",
        robot,
        obj,
        stats["nodes"],
        stats["edges"],
        ", ".join(f"{k} {v}" for k, v in stats.items() if k not in ("nodes", "edges")),
    )
    if not stats.get("edges_handover"):
        log.warning("graph %s/%s: no hand-over edges: dual-arm plans are impossible", robot, obj)
