"""benchmarks/motion_peers.py --smoke: the project's planner on a tiny Panda workload, every
path it returns passing the benchmark's own fine check (the peers are not run in smoke mode)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT

ENTRY = {"n", "median_ms", "p90_ms", "success", "certified", "collision_model"}


@pytest.mark.slow
def test_motion_peers_smoke_certifies_every_project_path(tmp_path) -> None:
    out = tmp_path / "motion_peers.json"
    proc = subprocess.run(
        [sys.executable, "benchmarks/motion_peers.py", "--smoke", "--out", str(out)],
        cwd=ROOT,
        env={**os.environ, "PYTHONHASHSEED": "0"},
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    doc = json.loads(out.read_text())
    assert {"_machine", "commit", "args", "project", "project_noproxy"} <= doc.keys()
    assert all(len(doc["_machine"]["load_avg"][k]) == 3 for k in ("start", "end"))
    for key in ("project", "project_noproxy"):
        entry = doc[key]
        assert ENTRY <= entry.keys(), entry
        assert entry["n"] == 3 and 0.0 <= entry["success"] <= 1.0
        assert 0.0 < entry["median_ms"] <= entry["p90_ms"]
        assert entry["certified"] == entry["solved"] == round(entry["success"] * entry["n"])
        assert entry["uncertified"] == {}
