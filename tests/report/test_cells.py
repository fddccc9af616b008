"""Table II across cells (pipeline/report/cells.py) and the ``cells_report`` tool."""

from __future__ import annotations

import json

import pytest

from pipeline.errors import InputError
from pipeline.report import cells
from pipeline.tools import cells_report
from tests.conftest import run_cli


def _cell(auto: int, dual: int, single: int, n: int = 30) -> dict:
    both = {"auto": {"validated": auto, "n": n}, "dual": {"validated": dual, "n": n}}
    return {
        "ir-gr": {**both, "single": {"validated": single, "n": n}},
        "il-gl": {**both, "single": {"validated": single, "n": n}},
        "ir-gl": dict(both),
        "il-gr": dict(both),
    }


TABLE2S = {"empty": _cell(30, 30, 28), "boxes10": _cell(20, 27, 10), "shelf": _cell(25, 26, 20)}


def test_the_frame_pools_each_cell_and_gives_wilson_intervals():
    df = cells.frame(TABLE2S)
    pooled = {
        (r["cell"], r["planner"]): r
        for r in df.filter(df["condition"] == cells.POOLED).iter_rows(named=True)
    }
    auto = pooled[("boxes10", "auto")]
    assert auto["validated"] == 80 and auto["n"] == 120
    assert pooled[("boxes10", "single")]["n"] == 60  # single serves two conditions
    r = pooled[("empty", "auto")]
    assert r["high"] == 1.0 and 0.95 < r["low"] < 1.0


def test_auto_is_checked_against_the_better_sub_planner_on_the_same_tasks():
    check = {
        (r["cell"], r["condition"]): r["verdict"]
        for r in cells.auto_check(cells.frame(TABLE2S)).iter_rows(named=True)
    }
    assert check[("empty", "ir-gr")] == "ok"
    assert check[("shelf", "ir-gl")] == "within"  # 25 vs 26 of 30: inside auto's interval
    assert check[("boxes10", "ir-gl")] == "below"  # 20 vs 27 of 30: outside it


def test_the_markdown_names_every_cell_the_paper_and_where_auto_loses():
    text = cells.markdown(cells.frame(TABLE2S))
    assert "| empty | ir-gr | 28/30 (93 %" in text
    assert "7/10 / 8/10 / 10/10" in text  # the paper's ir-gr beside the empty table
    assert "| boxes10 | ir-gl | × |" in text  # single cannot serve a cross-arm condition
    assert "below (dual)" in text and "boxes10 ir-gl" in text.rstrip().splitlines()[-1]


def _write(reports, table2s):
    for cell, t in table2s.items():
        path = reports / ("table2.json" if cell == "empty" else f"scenes/{cell}/table2.json")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({cell: t}))


def test_the_tool_writes_the_table_the_rows_and_the_figure(tmp_path):
    reports = tmp_path / "reports"
    _write(reports, TABLE2S)
    r = run_cli("stage=cells_report", "cells_report.cells=[empty,shelf,boxes10]", tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    text = (reports / "cells.md").read_text()
    assert text.index("| empty |") < text.index("| shelf |") < text.index("| boxes10 |")
    rows = json.loads((reports / "cells.json").read_text())["rows"]
    assert {row["cell"] for row in rows} == set(TABLE2S)
    assert (reports / "figures/cells.png").read_bytes()[:4] == b"\x89PNG"
    assert "below the better of its sub-planners" in r.stdout + r.stderr


def test_a_listed_cell_without_its_report_is_one_line(tmp_path):
    reports = tmp_path / "reports"
    _write(reports, {"empty": TABLE2S["empty"]})
    with pytest.raises(InputError, match="no report of cell 'wall'"):
        cells_report.load(reports, ["empty", "wall"])
    r = run_cli("stage=cells_report", "cells_report.cells=[empty,wall]", tmp_path=tmp_path)
    assert r.returncode != 0 and "no report of cell 'wall'" in r.stderr
    assert not (reports / "cells.md").exists()
    assert cells_report.load(reports, []).keys() == {"empty"}  # [] = what is there


def test_no_report_at_all_says_which_stage_to_run(tmp_path):
    with pytest.raises(InputError, match="run stage=report"):
        cells_report.load(tmp_path, [])
