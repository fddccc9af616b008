"""Scale-out: a heavy stage on a local dask or ray cluster gives the same table as loky.

Each test starts its own cluster in separate processes and points the stage at its address, as a
user points ``compute.address`` at an existing cluster.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pipeline import catalog
from tests.conftest import run_stage

pytestmark = pytest.mark.slow  # starts real dask and ray clusters


def ikcd_bytes(smoke_data, tmp_path: Path, compute: list[str]) -> tuple[bytes, bytes]:
    """(ikcd table run with ``compute`` overrides, the smoke run's table with loky/1 job)."""
    smoke, cfg = smoke_data
    for stage in ("mesh", "grasps", "placements", "poses"):
        shutil.copytree(smoke / "processed" / stage, tmp_path / "processed" / stage)
    out = run_stage(
        tmp_path,
        "ikcd",
        ["robot=nextage", "object=ttube", "scale=smoke", "ikcd.grasps_per_chunk=4", *compute],
    )
    got = catalog.path(out, "ikcd", robot="nextage", object="ttube")
    want = catalog.path(cfg, "ikcd", robot="nextage", object="ttube")
    return got.read_bytes(), want.read_bytes()


def test_ikcd_on_a_local_dask_cluster_matches_loky(smoke_data, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    try:
        got, want = ikcd_bytes(
            smoke_data,
            tmp_path,
            ["compute=dask", "compute.n_jobs=2", f"compute.address={cluster.scheduler_address}"],
        )
    finally:
        cluster.close()
    assert got == want


def test_ikcd_on_a_local_ray_cluster_matches_loky(smoke_data, tmp_path, monkeypatch):
    pytest.importorskip("ray")
    from ray.cluster_utils import Cluster

    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "0")
    cluster = Cluster(
        initialize_head=True, head_node_args={"num_cpus": 2, "include_dashboard": False}
    )
    try:
        got, want = ikcd_bytes(
            smoke_data,
            tmp_path,
            ["compute=ray", "compute.n_jobs=2", f"compute.address={cluster.address}"],
        )
    finally:
        cluster.shutdown()
    assert got == want
