"""Inputs the pipeline can go on with: valid empty tables downstream and a stated reason."""

from __future__ import annotations

import logging
import shutil

import trimesh

from pipeline import catalog, io
from tests.conftest import run_stage


def test_object_too_big_for_the_gripper_flows_through_empty(tmp_path, caplog):
    path = tmp_path / "crate.stl"
    path.write_bytes(trimesh.exchange.stl.export_stl(trimesh.creation.box(extents=[300, 250, 200])))
    obj = [
        "object=custom",
        f"object.path={path}",
        "object.name=crate",
        "scale=smoke",
        "compute.n_jobs=1",
    ]
    run_stage(tmp_path, "mesh", obj)
    with caplog.at_level(logging.WARNING):
        cfg = run_stage(tmp_path, "grasps", [*obj, "gripper=robotiq85"])
    assert "stroke" in caplog.text
    grasps = io.read_table(
        catalog.path(cfg, "grasps", gripper="robotiq85", object="crate"), "grasps"
    )
    assert grasps.height == 0
    run_stage(tmp_path, "placements", obj)
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        run_stage(tmp_path, "poses", [*obj, "robot=nextage"])
        cfg = run_stage(tmp_path, "ikcd", [*obj, "robot=nextage"])
    assert "0 grasps" in caplog.text and "no feasible" in caplog.text
    ikcd = io.read_table(catalog.path(cfg, "ikcd", robot="nextage", object="crate"), "ikcd")
    assert ikcd.height == 0


def test_no_stable_placement_flows_through_empty(smoke_data, tmp_path, caplog):
    smoke, _ = smoke_data
    for stage in ("mesh", "grasps"):
        shutil.copytree(smoke / "processed" / stage, tmp_path / "processed" / stage)
    common = ["object=ttube", "scale=smoke", "compute.n_jobs=1", "robot=nextage"]
    with caplog.at_level(logging.WARNING):
        run_stage(tmp_path, "placements", [*common, "placements.stability_threshold=50"])
        run_stage(tmp_path, "poses", common)
        cfg = run_stage(tmp_path, "ikcd", common)
    assert "no hull facet" in caplog.text and "0 placements" in caplog.text
    d = catalog.output_dir(cfg, "poses", robot="nextage", object="ttube")
    assert io.read_table(d / "poses.parquet", "poses").height == 0
    ikcd = io.read_table(catalog.path(cfg, "ikcd", robot="nextage", object="ttube"), "ikcd")
    assert ikcd.height == 0
