"""The report stage: Tables I and II beside the paper's, figures, metrics; missing pairs named."""

from __future__ import annotations

import json
import re

import polars as pl
import pytest

from pipeline import catalog
from pipeline.errors import InputError
from pipeline.report import tables
from tests.conftest import SMOKE, ensure_queries, make_config, run_stage

FILES = [
    "time_cost.md",
    "time_cost.csv",
    "time_cost.json",
    "success.md",
    "execution.md",
    "metrics.json",
    "table2.json",
    "figures/success.png",
    "figures/online_time.png",
    "figures/offline_time.png",
    "figures/counts.png",
]
DATASET = ["dataset.robots=[nextage,hrp2kai]", "dataset.objects=[ttube,drill]"]


@pytest.fixture(scope="module")
def report(smoke_data):
    tmp, _ = smoke_data
    ensure_queries(tmp)
    if not catalog.path(make_config(tmp, SMOKE), "execution").is_file():
        run_stage(tmp, "execution", SMOKE)
    cfg = run_stage(tmp, "report", ["scale=smoke", *DATASET])
    return cfg, tmp / "reports"


def test_report_writes_every_file(report):
    _, reports = report
    for rel in FILES:
        path = reports / rel
        assert path.is_file() and path.stat().st_size > 0, rel
        if rel.endswith(".png"):
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_time_cost_has_ours_and_the_papers(report):
    _, reports = report
    md = (reports / "time_cost.md").read_text()
    assert "| nextage (ours) | ttube | 12 |" in md
    assert "| nextage (paper) |  | 12 | 8.00 | 13.72 | 2.29 | – | 24.01 |" in md
    assert "Not available (no `queries` results): nextage/drill, hrp2kai/ttube" in md
    csv = pl.read_csv(reports / "time_cost.csv")
    ours = csv.filter((pl.col("source") == "ours") & (pl.col("object") == "ttube"))
    assert ours.height == 1 and ours["tasks"][0] == 12 and ours["online_s"][0] > 0
    assert ours["ikcd_gx_s"][0] > 0 and ours["ikcd_go_s"][0] > 0 and ours["gp_s"][0] > 0
    assert set(csv.filter(pl.col("source") == "paper")["robot"]) == {"nextage", "hrp5p", "hrp2kai"}


def test_success_table_layout(report):
    _, reports = report
    md = (reports / "success.md").read_text()
    pooled = md.split("## Pooled")[1].split("### Graph-level")[0]
    rows = {ln.split("|")[1].strip(): ln for ln in pooled.splitlines() if ln.startswith("| i")}
    assert set(rows) == {"ir-gr", "il-gl", "ir-gl", "il-gr"}
    cells = [c.strip() for c in rows["ir-gl"].split("|")[2:-1]]
    assert cells[0] == "×" and cells[3:] == ["×", "10/10", "10/10"]
    assert re.fullmatch(r"\d/3 \(\d+–\d+ %\)", cells[1]), cells[1]  # with its 95 % interval
    assert [c.strip() for c in rows["ir-gr"].split("|")[5:8]] == ["7/10", "8/10", "10/10"]
    assert "## nextage/ttube" in md and "hrp2kai/drill" in md
    assert "### By stratum" in md and "### Failure causes" in md


def test_success_md_numbers_trace_to_the_results_table(report, smoke_data):
    """Every pooled cell of success.md is the count of validated rows in results.parquet."""
    from pipeline import catalog
    from tests.conftest import make_config

    _, reports = report
    tmp, _ = smoke_data
    cfg = make_config(tmp, ["robot=nextage", "object=ttube"])
    results = catalog.read(cfg, "results")
    md = (reports / "success.md").read_text()
    t2 = json.loads((reports / "table2.json").read_text())
    assert set(t2) == {"empty"} and "ir-gl" in t2["empty"] and "single" not in t2["empty"]["ir-gl"]
    pooled = md.split("## Pooled")[1].split("### Graph-level")[0]
    rows = {ln.split("|")[1].strip(): ln for ln in pooled.splitlines() if ln.startswith("| i")}
    for cond, line in rows.items():
        cells = [c.strip() for c in line.split("|")[2:5]]
        for planner, cell in zip(("single", "dual", "auto"), cells, strict=True):
            r = results.filter((pl.col("condition") == cond) & (pl.col("planner") == planner))
            if cell == "×":
                assert (r["failure"] == "not_applicable").all()
                continue
            k = int(r["success"].sum())
            lo, hi = tables.wilson(k, r.height)
            want = f"{k}/{r.height} ({lo * 100:.0f}–{hi * 100:.0f} %)"
            assert cell == want, (cond, planner, cell)
            got = t2["empty"][cond][planner]
            assert (got["validated"], got["n"]) == (k, r.height) and got["ci95"][0] <= k / r.height
    graph = md.split("### Graph-level")[1].split("###")[0]
    line = next(ln for ln in graph.splitlines() if ln.startswith("| ir-gr"))
    r = results.filter((pl.col("condition") == "ir-gr") & (pl.col("planner") == "auto"))
    assert line.split("|")[4].strip() == f"{int(r['graph_success'].sum())}/{r.height}"


def test_metrics(report):
    _, reports = report
    m = json.loads((reports / "metrics.json").read_text())
    assert m["tasks"] == 12 and set(m["success_rate"]) == {"single", "dual", "auto"}
    assert not [k for k in m if k.startswith("median_")]  # wall times: not in the DVC metrics
    t = json.loads((reports / "time_cost.json").read_text())
    assert t["median_online_s"] > 0 and t["median_search_s"] >= 0 and t["untimed"] == []
    assert m["available"] == ["nextage/ttube"] and "hrp2kai/ttube" in m["missing"]


def test_execution_times_trace_to_the_execution_table(report, smoke_data):
    """Table I's exec. columns and execution.md's cells are the medians of the passed timings."""
    _, reports = report
    tmp, _ = smoke_data
    ex = catalog.read(make_config(tmp, SMOKE), "execution")
    auto = ex.filter((pl.col("planner") == "auto") & pl.col("timing_ok"))["duration_s"]
    csv = pl.read_csv(reports / "time_cost.csv")
    ours = csv.filter((pl.col("source") == "ours") & (pl.col("object") == "ttube"))
    assert ours["exec_median_s"][0] == pytest.approx(auto.median(), abs=1e-4)
    md = (reports / "execution.md").read_text()
    assert "Timings the validator refused: 0." in md
    assert "Not available (no `execution` tables): nextage/drill" in md
    for planner, title in tables.PLANNER_TITLES.items():
        d = ex.filter((pl.col("planner") == planner) & (pl.col("condition") == "ir-gr"))
        line = next(ln for ln in md.splitlines() if ln.startswith(f"| nextage | {title} |"))
        cell = line.split("|")[3].strip()
        assert cell == f"{d['duration_s'].median():.1f} / " + cell.split(" / ")[1]
        assert cell.endswith(f"({d.height})")
    m = json.loads((reports / "metrics.json").read_text())
    assert m["execution_refused"] == 0
    assert m["execution_median_s"]["auto"] == pytest.approx(auto.median(), abs=1e-3)


def test_no_results_is_one_clear_error(tmp_path):
    with pytest.raises(InputError, match="run stage=queries first"):
        run_stage(tmp_path, "report", ["dataset.robots=[nextage]", "dataset.objects=[ttube]"])


def test_success_table_marks_not_applicable():
    results = pl.DataFrame(
        {
            "task_id": [0, 0, 1, 1, 0],
            "planner": ["single", "single", "single", "auto", "auto"],
            "condition": ["ir-gr", "ir-gl", "ir-gr", "ir-gr", "any"],
            "success": [True, False, False, True, True],
            "graph_success": [True, False, False, True, True],
            "failure": [None, "not_applicable", "disconnected", None, None],
            "robot": ["r"] * 5,
            "object": ["o"] * 5,
        }
    )
    t = tables.success(results)
    pooled = {
        (r["condition"], r["planner"]): r
        for r in t.filter(pl.col("scope") == "pooled").iter_rows(named=True)
    }
    assert (pooled[("ir-gr", "single")]["successes"], pooled[("ir-gr", "single")]["tasks"]) == (
        1,
        2,
    )
    assert not pooled[("ir-gl", "single")]["applicable"]
    assert ("any", "auto") not in pooled
    md = tables.success_markdown(t, [])
    assert "| ir-gl | × |" in md and "| ir-gr | 1/2 | – | 1/1 |" in md
    assert "## Pooled over every robot and object" in md
    part = tables.success_markdown(t, ["r/other"])  # a pair missing: the heading says which ran
    assert "## Pooled over the 1 robot × object pair(s) run: r/o" in part
    assert "every robot and object" not in part


def test_robot_and_object_on_the_command_line_report_that_pair(smoke_data, tmp_path):
    """``stage=report robot=<r> object=<o>`` reports the pair you built, not the dataset's."""
    import shutil

    tmp, _ = smoke_data
    ensure_queries(tmp)
    shutil.copytree(tmp / "processed", tmp_path / "processed")
    shutil.copytree(tmp / "reports", tmp_path / "reports")
    run_stage(tmp_path, "report", ["scale=smoke", "robot=nextage", "object=ttube"])
    m = json.loads((tmp_path / "reports" / "metrics.json").read_text())
    assert m["available"] == ["nextage/ttube"] and m["missing"] == []


@pytest.mark.parametrize(
    ("k", "n", "lo", "hi"),
    [
        (0, 10, 0.0, 0.2775),
        (10, 10, 0.7225, 1.0),
        (5, 10, 0.2366, 0.7634),
        (94, 100, 0.8752, 0.9722),
    ],
)
def test_wilson_interval(k, n, lo, hi):
    got = tables.wilson(k, n)
    assert got == pytest.approx((lo, hi), abs=1e-4)
    assert tables.wilson(3, 0) == (0.0, 1.0)
