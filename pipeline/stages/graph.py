"""``graph`` stage: the compact super regrasp graph of one robot x object.

Reads ``ikcd/<robot>/<object>`` (feasible table grips), ``handover/<robot>/<object>`` (feasible
hand-over grips and collision-free pairs) and ``grasps/<gripper>/<object>`` (the number of
grasps); writes ``data/processed/graph/<robot>/<object>/nodes.parquet`` and ``edges.parquet``:
the ``auto`` planner's super graph (:func:`pipeline.regrasp.super_graph.build_super_graph`), whose
grip and hgrip nodes carry their arm configuration ``q``.

Loading for search (:func:`load_search_graphs`) rebuilds the search graphs of every planner
(``single-right``, ``single-left``, ``dual``, ``auto``) *from the nodes and edges tables*: the
grip/hgrip nodes are the cleaned inputs of the build and the hand-over edges its pairs, so the
rebuild is the same vectorised numpy build as here (~0.6 s at the paper's scale, see
``benchmarks/graph.py``) and needs none of the big upstream tables. The rebuilt ``auto`` graph is
checked against the stored counts (a stale table is a :class:`TableError`).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import polars as pl

from pipeline import io, schemas
from pipeline.config import Config
from pipeline.errors import ConfigError, TableError
from pipeline.regrasp.contract import SearchGraph
from pipeline.regrasp.kinds import prepare_inputs
from pipeline.regrasp.search import build_search_graphs
from pipeline.regrasp.super_graph import (
    EdgeKind,
    GraphConfig,
    Grips,
    HandoverPairs,
    NodeKind,
    SuperGraph,
    arm_codes,
    build_super_graph,
)
from pipeline.stages.common import processed_dir, q_series, timed
from pipeline.stages.poses import robot_gripper

log = logging.getLogger(__name__)


def q_matrix(series: pl.Series) -> np.ndarray:
    """A ``List(Float64)`` column without nulls as an (n, dof) float64 array (no row loop)."""
    if series.len() == 0:
        return np.zeros((0, 0))
    flat = series.explode().to_numpy().astype(np.float64)
    return flat.reshape(series.len(), -1)


def ok_grips(df: pl.DataFrame, pose_col: str) -> Grips:
    """Feasible rows (status ok) of ``ikcd`` (pose_col pose_id) or ``handover_grasps``
    (handover_id) as :class:`Grips` with ``q`` = q_grasp, (n, dof) rad."""
    ok = df.filter(pl.col("status") == "ok")
    return Grips(
        arm_codes(ok["arm"].to_numpy()),
        ok[pose_col].to_numpy(),
        ok["grasp_id"].to_numpy(),
        q_matrix(ok["q_grasp"]) if ok.height else None,
    )


def ok_pairs(df: pl.DataFrame) -> HandoverPairs:
    ok = df.filter(pl.col("status") == "ok")
    return HandoverPairs(
        ok["handover_id"].to_numpy(), ok["grasp_left"].to_numpy(), ok["grasp_right"].to_numpy()
    )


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


def graph_dir(cfg: Config, robot: str, obj: str) -> Path:
    return processed_dir(cfg, "graph", robot, obj)


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    robot, obj = cfg.robot.name, cfg.object.name
    gripper = robot_gripper(cfg.robot)
    hdir = processed_dir(cfg, "handover", robot, obj)
    with timed(cfg, "graph", robot, obj) as info:
        n_grasps = io.read_table(
            processed_dir(cfg, "grasps", gripper.name, obj) / "grasps.parquet", "grasps"
        ).height
        ikcd = io.read_table(processed_dir(cfg, "ikcd", robot, obj) / "ikcd.parquet", "ikcd")
        hg = io.read_table(hdir / "handover_grasps.parquet", "handover_grasps")
        hp = io.read_table(hdir / "handover_pairs.parquet", "handover_pairs")
        cross = cfg.graph.allow_cross_arm_table_regrasp
        graph, nodes, edges = compute(
            ok_grips(ikcd, "pose_id"), ok_grips(hg, "handover_id"), ok_pairs(hp), n_grasps, cross
        )
        stats = graph.stats()
        meta = {
            "robot": robot,
            "object": obj,
            "planner": "auto",
            "n_grasps": n_grasps,
            "allow_cross_arm_table_regrasp": cross,
            "stats": stats,
        }
        out = graph_dir(cfg, robot, obj)
        with io.OutputSet() as o:
            o.table(nodes, "nodes", out / "nodes.parquet", meta)
            o.table(edges, "edges", out / "edges.parquet", meta)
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


def load_search_graphs(cfg: Config, robot: str, obj: str) -> dict[str, SearchGraph]:
    """Search graphs of every planner, rebuilt from ``graph/<robot>/<object>`` (module doc)."""
    d = graph_dir(cfg, robot, obj)
    nodes = io.read_table(d / "nodes.parquet", "nodes")
    edges = io.read_table(d / "edges.parquet", "edges")
    meta = io.read_metadata(d / "nodes.parquet", "nodes")
    cross = bool(meta.get("allow_cross_arm_table_regrasp", False))
    if cross != cfg.graph.allow_cross_arm_table_regrasp:
        raise ConfigError(
            f"{d}: the graph was built with graph.allow_cross_arm_table_regrasp={cross}; "
            "rerun stage=graph with the new value"
        )
    graphs = search_graphs_from_tables(nodes, edges, int(meta["n_grasps"]), cross)
    auto = graphs["auto"].graph
    if (auto.n_nodes, auto.n_edges) != (nodes.height, edges.height):
        raise TableError(f"{d}: nodes/edges do not rebuild to the same graph; rerun stage=graph")
    return graphs


def search_graphs_from_tables(
    nodes: pl.DataFrame, edges: pl.DataFrame, n_grasps: int, cross_arm: bool
) -> dict[str, SearchGraph]:
    """Rebuild every planner's search graph from a ``nodes`` and an ``edges`` table."""
    kind = nodes["kind"].to_numpy()
    arm = nodes["arm"].to_numpy().astype(np.int64)
    pose, hid = nodes["pose_id"].to_numpy(), nodes["handover_id"].to_numpy()
    grasp = nodes["grasp_id"].to_numpy()

    def grips(k: int, where: np.ndarray) -> Grips:
        rows = np.flatnonzero(kind == k)
        q_col = nodes["q"].gather(rows)
        q = q_matrix(q_col) if len(rows) and q_col.null_count() == 0 else None
        return Grips(arm[rows], where[rows], grasp[rows], q)

    hand = edges.filter(pl.col("kind") == int(EdgeKind.HANDOVER))
    left, right = hand["src"].to_numpy(), hand["dst"].to_numpy()
    pairs = HandoverPairs(hid[left], grasp[left], grasp[right])
    return build_search_graphs(
        grips(int(NodeKind.GRIP), pose),
        grips(int(NodeKind.HGRIP), hid),
        pairs,
        allow_cross_arm_table_regrasp=cross_arm,
        n_grasps=n_grasps,
    )
