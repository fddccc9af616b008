"""The graph stage: tables whose counts match the super graph, rebuilt for search from them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import polars as pl
import pytest

from pipeline import catalog, io
from pipeline.config import Config
from pipeline.inputs.online import load_search_graphs
from pipeline.paths import timing_path
from pipeline.regrasp.super_graph import EdgeKind, NodeKind
from pipeline.stages.graph import compute, ok_grips, ok_pairs, table_grips
from tests.conftest import ensure_graph


@pytest.fixture(scope="module")
def graph_data(smoke_data):
    tmp, _ = smoke_data
    cfg = ensure_graph(tmp)
    d = catalog.output_dir(cfg, "graph", robot="nextage", object="ttube")
    return (
        cfg,
        io.read_table(d / "nodes.parquet", "nodes"),
        io.read_table(d / "edges.parquet", "edges"),
    )


def upstream_graph(cfg: Config):
    ikcd = io.read_table(catalog.path(cfg, "ikcd", robot="nextage", object="ttube"), "ikcd")
    hd = catalog.output_dir(cfg, "handover", robot="nextage", object="ttube")
    hg = io.read_table(hd / "handover_grasps.parquet", "handover_grasps")
    hp = io.read_table(hd / "handover_pairs.parquet", "handover_pairs")
    g = catalog.path(cfg, "grasps", gripper="robotiq85", object="ttube")
    n_grasps = io.read_table(g, "grasps").height
    rest = io.read_table(
        catalog.path(cfg, "table_rest", robot="nextage", object="ttube"), "table_rest"
    )
    table = table_grips(ikcd, rest, _open_jaw(cfg), False)
    graph, _, _ = compute(table, ok_grips(hg, "handover_id"), ok_pairs(hp), n_grasps, False)
    return graph, ikcd, hp


def _open_jaw(cfg: Config) -> np.ndarray:
    from pipeline.robot.gripper import Gripper

    g = io.read_table(catalog.path(cfg, "grasps", gripper="robotiq85", object="ttube"), "grasps")
    return Gripper.from_config(cfg.gripper).open_jaw(g["jaw_width_m"].to_numpy())


def test_counts_match_super_graph_stats(graph_data):
    cfg, nodes, edges = graph_data
    graph, ikcd, hp = upstream_graph(cfg)
    stats = graph.stats()
    assert nodes.height == stats["nodes"] and edges.height == stats["edges"]
    for kind in NodeKind:
        n = int((nodes["kind"] == int(kind)).sum())
        assert n == stats.get(f"nodes_{kind.name.lower()}", 0), kind
    for kind in EdgeKind:
        n = int((edges["kind"] == int(kind)).sum())
        assert n == stats.get(f"edges_{kind.name.lower()}", 0), kind
    # one grip node per feasible (arm, pose, grasp); at least one hand-over edge at smoke scale
    assert stats["nodes_grip"] == int((ikcd["status"] == "ok").sum())
    assert 0 < stats["edges_handover"] <= int((hp["status"] == "ok").sum())
    meta = io.read_metadata(catalog.path(cfg, "nodes", robot="nextage", object="ttube"), "nodes")
    assert meta["stats"] == stats and meta["n_grasps"] == graph.n_grasps
    timing = json.loads(timing_path(cfg, "graph", "nextage", "ttube").read_text())
    assert timing["nodes"] == stats["nodes"] and timing["edges"] == stats["edges"]
    assert timing["wall_s"] >= 0
    assert 0 < timing["peak_rss_gb"] < 64  # the process's peak resident memory, GB


def test_grip_nodes_carry_their_configuration(graph_data):
    _, nodes, _ = graph_data
    grips = nodes.filter(pl.col("kind").is_in([int(NodeKind.GRIP), int(NodeKind.HGRIP)]))
    hubs = nodes.filter(pl.col("kind").is_in([int(NodeKind.REST), int(NodeKind.HOLD)]))
    assert grips["q"].null_count() == 0 and hubs["q"].null_count() == hubs.height
    assert set(grips["q"].list.len().unique().to_list()) == {6}  # nextage arms: 6 dof


def test_search_graphs_rebuild_from_tables(graph_data):
    cfg, nodes, edges = graph_data
    graphs = load_search_graphs(cfg)
    assert set(graphs) == {"single-right", "single-left", "dual", "auto"}
    auto = graphs["auto"].graph
    np.testing.assert_array_equal(auto.edge_src, edges["src"].to_numpy())
    np.testing.assert_array_equal(auto.edge_dst, edges["dst"].to_numpy())
    np.testing.assert_array_equal(auto.edge_cost, edges["cost"].to_numpy())
    np.testing.assert_array_equal(auto.node_kind, nodes["kind"].to_numpy())
    reference, _, _ = upstream_graph(cfg)
    np.testing.assert_array_equal(auto.edge_tie, reference.edge_tie)
    assert set(graphs["single-left"].graph.node_arm.tolist()) == {1}
    assert graphs["dual"].graph.n_rest == 0


def test_cross_arm_switch_must_match_the_built_graph(graph_data):
    from pipeline.errors import ConfigError

    cfg, _, _ = graph_data
    cfg.graph.allow_cross_arm_table_regrasp = True
    try:
        with pytest.raises(ConfigError, match="rerun stage=graph"):
            load_search_graphs(cfg)
    finally:
        cfg.graph.allow_cross_arm_table_regrasp = False


def test_a_graph_that_will_not_fit_in_memory_stops_before_building(graph_data, monkeypatch):
    """Hand-over pairs times the build's bytes per edge above what is available: one line
    naming the pair, the count and the fix, raised before anything is built or written."""
    import pipeline.memory as common
    from pipeline.errors import ResourceError
    from pipeline.registry import COMMANDS
    from tests.conftest import SMOKE, make_config

    cfg, _, _ = graph_data
    edges = catalog.path(cfg, "edges", robot="nextage", object="ttube")
    before = edges.stat().st_mtime_ns
    n_pairs = (
        io.read_table(catalog.path(cfg, "handover_pairs"), "handover_pairs")["status"] == "ok"
    ).sum()
    assert n_pairs > 0
    monkeypatch.setattr(common, "available_bytes", lambda: 1000)
    stage = COMMANDS["graph"].load()
    monkeypatch.setattr(stage, "current_rss_bytes", lambda: 0)  # nothing taken yet
    run = stage.run
    with pytest.raises(ResourceError) as err:
        run(make_config(Path(cfg.paths.processed).parent, ["stage=graph", *SMOKE]))
    msg = str(err.value)
    assert msg.startswith("graph nextage/ttube: needs about ") and "\n" not in msg
    assert f"{n_pairs / 1e6:.1f} M hand-over pairs" in msg and "memory_check=false" in msg
    assert edges.stat().st_mtime_ns == before  # nothing rewritten
    off = make_config(
        Path(cfg.paths.processed).parent, ["stage=graph", *SMOKE, "compute.memory_check=false"]
    )
    run(off)  # the check turned off: the stage runs


@pytest.mark.parametrize("cross", [False, True])
def test_rest_hubs_split_by_opening_where_table_rest_marks_the_object_touching(graph_data, cross):
    """Where ``table_rest`` marks a pose, its table grips get one rest hub per arm and opening
    (``open_jaw_m`` by grasp), so a regrasp there keeps its opening; elsewhere
    the hubs are as without the marks."""
    cfg, _, _ = graph_data
    ikcd = io.read_table(catalog.path(cfg, "ikcd", robot="nextage", object="ttube"), "ikcd")
    # two openings (the smoke grasps have one): every other grasp 1 cm wider
    open_jaw = _open_jaw(cfg) + 0.01 * (np.arange(graph_data_n_grasps(cfg)) % 2)
    ok = ikcd.filter(pl.col("status") == "ok")
    poses = ok["pose_id"].unique().sort().to_list()
    width = pl.Series("um", np.round(open_jaw[ok["grasp_id"].to_numpy()] * 1e6))
    by_pose = ok.with_columns(width).group_by("pose_id").agg(pl.col("um").n_unique())
    marked = by_pose.sort("um", "pose_id", descending=[True, False])["pose_id"].head(3).to_list()
    rest = pl.DataFrame(
        {
            "pose_id": pl.Series(poses, dtype=pl.Int32),
            "status": ["object_collision" if p in marked else "ok" for p in poses],
        }
    )
    table = table_grips(ikcd, rest, open_jaw, cross)
    plain = ok_grips(ikcd, "pose_id")
    at = np.isin(table.pose_id, marked)
    assert table.rest_group is not None and (table.rest_group[~at] == 0).all()
    widths = np.unique(np.round(open_jaw[table.grasp_id[at]] * 1e6))
    assert len(widths) >= 2  # else the split would not show
    graph, nodes, _ = compute(table, *_hand(cfg), graph_data_n_grasps(cfg), cross)
    hubs = nodes.filter(pl.col("kind") == int(NodeKind.REST))
    split = hubs.filter(pl.col("pose_id").is_in(marked))
    expected = {
        (int(a), int(p), round(float(w) * 1e6))  # openings equal to 1 µm
        for a, p, w in zip(
            table.arm[at], table.pose_id[at], open_jaw[table.grasp_id[at]], strict=True
        )
    }
    assert split.height == len(expected)
    assert (split["rest_group"] > 0).all()
    free, _, _ = compute(plain, *_hand(cfg), graph_data_n_grasps(cfg), cross)
    unmarked = hubs.filter(~pl.col("pose_id").is_in(marked)).height
    free_hubs = free.node_pose[free.node_kind == int(NodeKind.REST)]
    assert unmarked == int((~np.isin(free_hubs, marked)).sum())


def _hand(cfg: Config):
    hd = catalog.output_dir(cfg, "handover", robot="nextage", object="ttube")
    hg = io.read_table(hd / "handover_grasps.parquet", "handover_grasps")
    hp = io.read_table(hd / "handover_pairs.parquet", "handover_pairs")
    return ok_grips(hg, "handover_id"), ok_pairs(hp)


def graph_data_n_grasps(cfg: Config) -> int:
    return io.read_table(
        catalog.path(cfg, "grasps", gripper="robotiq85", object="ttube"), "grasps"
    ).height
