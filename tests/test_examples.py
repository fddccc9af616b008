"""The published example robots (conf/robot/talos.yaml, dualpanda.yaml, pr2.yaml: continuous
forearm and wrist rolls) from poses to queries at smoke scale, their URDFs as example-robot-data
ships them: the README's "Your own robot" path."""

from __future__ import annotations

import shutil

import polars as pl
import pytest

from pipeline import catalog
from tests.conftest import run_stage

SMOKE = ["object=ttube", "scale=smoke", "compute.n_jobs=1", "scale.n_queries=1"]
AUTO = ["queries.planners=[auto]"]  # the other planners' motions are the same code, 3x the time


@pytest.fixture(scope="module")
def example_data(smoke_data, tmp_path_factory):
    """A folder of its own with the session's smoke mesh and placements of ttube (the other
    tests count the robots with results in the session's folder)."""
    src, _ = smoke_data
    tmp = tmp_path_factory.mktemp("examples")
    for sub in ("mesh", "placements"):
        shutil.copytree(src / "processed" / sub, tmp / "processed" / sub)
    return tmp


@pytest.mark.slow
@pytest.mark.parametrize("robot", ["talos", "dualpanda", "pr2"])
def test_published_robot_plans_validated_motions(example_data, robot: str) -> None:
    tmp = example_data
    common = [*SMOKE, f"robot={robot}"]
    run_stage(tmp, "grasps", common)  # its gripper: robotiq85 (mounted) or its own hand
    for stage in ("poses", "ikcd", "handover", "graph", "queries"):
        cfg = run_stage(tmp, stage, common + (AUTO if stage == "queries" else []))
    res = pl.read_parquet(catalog.path(cfg, "results", robot=robot, object="ttube"))
    assert set(res["planner"]) == {"auto"}
    auto = res
    assert auto.height == 4, "one task per condition"
    assert auto["success"].sum() >= 2, auto.select("condition", "failure")
    ok = res.filter(pl.col("success"))
    assert (ok["max_penetration_m"].fill_null(0.0) <= 1e-4).all()
    assert not res["failure"].fill_null("").str.contains("not validated").any()
