"""Every benchmark script runs in its smoke mode and writes a result in the harness's shape.

Parametrised over ``benchmarks/*.py``, so a new script cannot escape it. The smoke-scale stage
outputs (nextage x ttube, mesh to graph) are built once a session on top of ``smoke_data`` and
named to the scripts by ``BENCHMARKS_SMOKE_DATA`` (``harness.smoke_data``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT, ensure_graph

SCRIPTS = sorted(p.name for p in (ROOT / "benchmarks").glob("*.py") if p.name != "harness.py")
COMMITTED = ROOT / "reports/benchmarks"


@pytest.fixture(scope="session")
def bench_data(smoke_data) -> Path:
    tmp, _ = smoke_data
    ensure_graph(tmp)
    return tmp / "processed"


def hashes(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.md5(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


@pytest.mark.slow
@pytest.mark.parametrize("script", SCRIPTS)
def test_benchmark_smoke_mode_writes_one_shape(script: str, bench_data: Path, tmp_path) -> None:
    out = tmp_path / f"{Path(script).stem}.json"
    committed = hashes(COMMITTED)
    env = {**os.environ, "BENCHMARKS_SMOKE_DATA": str(bench_data), "PYTHONHASHSEED": "0"}
    proc = subprocess.run(
        [sys.executable, f"benchmarks/{script}", "--smoke", "--out", str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    doc = json.loads(out.read_text())
    m = doc["_machine"]
    assert isinstance(m["cpus"], int) and m["cpus"] >= 1
    assert all(len(m["load_avg"][k]) == 3 for k in ("start", "end"))
    assert {"python", "platform", "cpu_model"} <= m.keys()
    assert set(doc["commit"]) == {"sha", "dirty"} and isinstance(doc["commit"]["dirty"], bool)
    assert doc["args"]["smoke"] is True
    assert set(doc) - {"_machine", "commit", "args"}, "no figures"
    assert hashes(COMMITTED) == committed, "a smoke run wrote into reports/benchmarks/"


def harness():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import harness

    return harness


def test_a_merged_result_keeps_earlier_entries_under_this_runs_machine(tmp_path) -> None:
    h = harness()
    out = tmp_path / "x.json"
    first = h.Bench("x", argparse.Namespace(smoke=False, out=out, n=1))
    first.write({"a": 1, "b": 2})
    second = h.Bench("x", argparse.Namespace(smoke=False, out=out, n=2))
    doc = second.write({"b": 3, "_machine": "not a figure"}, merge=True)
    assert json.loads(out.read_text()) == doc
    assert (doc["a"], doc["b"], doc["args"]["n"]) == (1, 3, 2)
    assert doc["_machine"]["cpus"] == os.cpu_count()
    assert (
        doc["commit"]["sha"]
        == subprocess.check_output(["git", "-C", str(ROOT), "rev-parse", "HEAD"], text=True).strip()
    )


def test_a_smoke_run_never_writes_into_the_committed_reports() -> None:
    bench = harness().Bench("mesh", argparse.Namespace(smoke=True, out=None))
    assert bench.path.name == "mesh.json" and COMMITTED not in bench.path.parents
    assert bench.previous() == {}
