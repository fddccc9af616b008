"""The same tables on another machine: a build with one worker and one numba thread writes the
bytes a build with two workers and two numba threads writes, under another string-hash seed
(outputs that reproduce across machines). Every stage from the mesh to the queries, nextage x
ttube at scale=smoke, each in its own process as ``dvc repro`` runs them."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.slow

STAGES = [
    ("mesh", []),
    ("grasps", ["gripper=robotiq85"]),
    ("placements", []),
    ("poses", ["robot=nextage"]),
    ("ikcd", ["robot=nextage"]),
    ("handover", ["robot=nextage"]),
    ("graph", ["robot=nextage"]),
    ("queries", ["robot=nextage", "scale.n_queries=1"]),
]


def build(out: Path, n_jobs: int, threads: int, hash_seed: str) -> dict[str, str]:
    """Run every stage into ``out``; ``{table path: md5}`` of the Parquet files written.
    ``hash_seed``: Python's string-hash seed (``dvc repro`` leaves it random), so a table that
    depended on set or dict order of strings would differ too."""
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads), "PYTHONHASHSEED": hash_seed}
    for stage, extra in STAGES:
        cmd = [sys.executable, "-m", "pipeline", f"stage={stage}", "object=ttube"]
        cmd += ["scale=smoke", f"compute.n_jobs={n_jobs}", "mesh.record_object=false", *extra]
        cmd += [f"paths.processed={out}/processed", f"paths.reports={out}/reports"]
        r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, f"{stage}: {r.stderr[-2000:]}"
    return {
        p.relative_to(out).as_posix(): hashlib.md5(p.read_bytes()).hexdigest()
        for p in sorted((out / "processed").rglob("*.parquet"))
    }


def test_one_thread_and_two_threads_write_the_same_tables(tmp_path):
    one = build(tmp_path / "one", n_jobs=1, threads=1, hash_seed="1")
    two = build(tmp_path / "two", n_jobs=2, threads=2, hash_seed="2")
    assert len(one) >= 15 and set(one) == set(two)
    differ = sorted(k for k in one if one[k] != two[k])
    assert not differ, f"tables that depend on the thread count: {differ}"
