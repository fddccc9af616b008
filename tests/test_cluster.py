"""Scale-out: a heavy stage on a local dask cluster gives the same table as loky."""

from __future__ import annotations

import shutil

import pytest

from pipeline.stages.common import processed_dir
from tests.conftest import run_stage


def test_ikcd_on_a_local_dask_cluster_matches_loky(smoke_data, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    smoke, cfg = smoke_data
    for stage in ("mesh", "grasps", "placements", "poses"):
        shutil.copytree(smoke / "processed" / stage, tmp_path / "processed" / stage)
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    try:
        out = run_stage(
            tmp_path,
            "ikcd",
            [
                "robot=nextage",
                "object=ttube",
                "scale=smoke",
                "ikcd.grasps_per_chunk=4",
                "compute=dask",
                "compute.n_jobs=2",
                f"compute.address={cluster.scheduler_address}",
            ],
        )
    finally:
        cluster.close()
    got = processed_dir(out, "ikcd", "nextage", "ttube") / "ikcd.parquet"
    want = processed_dir(cfg, "ikcd", "nextage", "ttube") / "ikcd.parquet"
    assert got.read_bytes() == want.read_bytes()
