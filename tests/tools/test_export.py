"""The export tool: one validated plan of queries as a JointTrajectory-shaped JSON and a CSV
with monotonic times, the same time law as the execution stage's table; a plan that is not
there is one line naming the ones that are, exit 1."""

from __future__ import annotations

import json

import numpy as np
import polars as pl
import pytest

from pipeline import catalog
from tests.conftest import SMOKE, ensure_queries, make_config, run_cli, run_stage


@pytest.fixture(scope="module")
def queries(smoke_data):
    tmp, _ = smoke_data
    ensure_queries(tmp)
    cfg = make_config(tmp, SMOKE)
    if not catalog.path(cfg, "execution").is_file():
        run_stage(tmp, "execution", SMOKE)
    return tmp, cfg


def _times(doc: dict) -> np.ndarray:
    stamps = [p["time_from_start"] for p in doc["points"]]
    return np.array([s["sec"] + s["nanosec"] * 1e-9 for s in stamps])


def test_export_writes_a_joint_trajectory_of_the_plan(queries):
    tmp, cfg = queries
    ex = catalog.read(cfg, "execution").filter(pl.col("planner") == "auto").sort("task_id")
    task, cond = int(ex["task_id"][0]), str(ex["condition"][0])
    r = run_cli("stage=export", *SMOKE, f"export.task_id={task}", tmp_path=tmp)
    assert r.returncode == 0, r.stderr
    out = catalog.stage_dir(cfg, "export", ("robot", "object"))
    doc = json.loads((out / f"task{task}_auto_{cond}.json").read_text())
    t = _times(doc)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert t[-1] == pytest.approx(float(ex["duration_s"][0]), abs=1e-6)  # the stage's time law
    names = catalog.read_metadata(cfg, "execution")["joint_names"]
    assert doc["joint_names"] == names
    p = doc["points"][-1]
    assert len(p["positions"]) == len(p["velocities"]) == len(p["accelerations"]) == len(names)
    csv = pl.read_csv(out / f"task{task}_auto_{cond}.csv")
    assert csv.height == len(doc["points"]) and csv["t_s"].to_numpy()[-1] == pytest.approx(t[-1])
    assert "timed: " in r.stdout and "s to execute" in r.stdout


def test_a_plan_that_is_not_there_is_one_line_and_fails(queries):
    tmp, _ = queries
    r = run_cli("stage=export", *SMOKE, "export.task_id=99999", tmp_path=tmp)
    assert r.returncode == 1  # an InputError: the data has no such plan
    err = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(err) == 1 and err[0].startswith("error: ") and "no validated trajectory" in err[0]
    assert "export.task_id" in err[0]
