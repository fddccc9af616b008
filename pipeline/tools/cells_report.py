"""``cells_report`` tool: Table II of the empty table and of each scene side by side.

Reads ``<reports>/table2.json`` (the empty table's ``stage=report``) and
``<reports>/scenes/<key>/table2.json`` (each scene's), and writes ``<reports>/cells.md``
(:func:`pipeline.report.cells.markdown`: every rate with its 95 % interval, the paper's column,
auto against the better of its sub-planners), ``<reports>/cells.json`` (the rows) and
``<reports>/figures/cells.png`` (success per cell). ``cells_report.cells``: the cells in order
(``empty`` and scene keys); empty: ``empty`` and every scene report found. The experiment
(``stage=experiment``) runs it last.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import polars as pl

from pipeline import io
from pipeline.config import Config
from pipeline.errors import InputError
from pipeline.report import cells

log = logging.getLogger(__name__)


def _table2(reports: Path, cell: str) -> Path:
    return reports / "table2.json" if cell == "empty" else reports / "scenes" / cell / "table2.json"


def load(reports: Path, names: list[str]) -> dict[str, Any]:
    """The cells' Table II mappings, in order; a listed cell without its report is an error."""
    if not names:
        found = sorted(p.parent.name for p in (reports / "scenes").glob("*/table2.json"))
        names = (["empty"] if _table2(reports, "empty").is_file() else []) + found
    if not names:
        raise InputError(
            f"{reports}: no table2.json of the empty table or of any scene; run stage=report "
            "(with scene= / queries.scene for a scene) first"
        )
    out: dict[str, Any] = {}
    for name in names:
        path = _table2(reports, name)
        if not path.is_file():
            raise InputError(
                f"{path}: no report of cell '{name}'; run stage=report for it first (or leave "
                "it out of cells_report.cells)"
            )
        data = json.loads(path.read_text())
        out[name] = data.get(name, {})
        if not out[name]:
            raise InputError(f"{path}: holds no Table II of cell '{name}' (keys {list(data)})")
    return out


def run(cfg: Config) -> None:
    reports = Path(cfg.paths.reports)
    table2s = load(reports, [str(c) for c in cfg.cells_report.cells])
    df = cells.frame(table2s)
    fig = cells.figure(df)
    with io.OutputSet() as out:
        out.file(reports / "cells.md", lambda p: p.write_text(cells.markdown(df)))
        out.json(reports / "cells.json", {"rows": df.drop("order").to_dicts()})
        (reports / "figures").mkdir(parents=True, exist_ok=True)
        out.file(
            reports / "figures" / "cells.png",
            lambda p: fig.savefig(p, format="png", dpi=cfg.report.dpi),
        )
    below = cells.auto_check(df).filter(pl.col("verdict") == "below")
    log.info("cells_report: %d cells (%s) -> %s", len(table2s), ", ".join(table2s), reports)
    if len(below):
        log.warning(
            "cells_report: auto is below the better of its sub-planners beyond its 95 %% "
            "interval in %d cell(s): %s",
            len(below),
            ", ".join(f"{c} {k}" for c, k in below.select("cell", "condition").iter_rows()),
        )
