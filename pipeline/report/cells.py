"""Table II across cells: the empty table and each scene of an experiment side by side (pure).

Input: the ``table2.json`` mappings of several report runs merged, ``{cell: {condition:
{planner: {"validated", "n", "ci95"}}}}`` (:func:`pipeline.report.tables.table2`; a cell is a
scene key, ``empty`` for the empty table). Output: one frame (:func:`frame`), a Markdown
table with each rate's 95 % interval, the paper's column for the empty table and a check of
the automatic planner against the better of its sub-planners (:func:`markdown`), and a figure
of success per cell (:func:`figure`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import polars as pl
from matplotlib.figure import Figure

from pipeline.report.paper import TABLE_II
from pipeline.report.tables import PLANNER_TITLES, wilson
from pipeline.vocab import CONDITIONS, PLANNERS

COLORS = {"single": "#4c72b0", "dual": "#dd8452", "auto": "#55a868"}
POOLED = "all"  # the condition label of a cell's pooled row


def frame(table2s: dict[str, Any]) -> pl.DataFrame:
    """One row per cell, condition (and ``all``, pooled over the conditions) and planner:
    validated, n, low, high (Wilson 95 %), in the cells' given order."""
    rows = []
    for order, (cell, conditions) in enumerate(table2s.items()):
        pooled: dict[str, list[int]] = {}
        for condition in CONDITIONS:
            for planner, r in conditions.get(condition, {}).items():
                k, n = int(r["validated"]), int(r["n"])
                rows.append((order, cell, condition, planner, k, n))
                acc = pooled.setdefault(planner, [0, 0])
                acc[0], acc[1] = acc[0] + k, acc[1] + n
        rows += [(order, cell, POOLED, p, k, n) for p, (k, n) in pooled.items()]
    df = pl.DataFrame(
        rows,
        schema={
            "order": pl.Int64,
            "cell": pl.String,
            "condition": pl.String,
            "planner": pl.String,
            "validated": pl.Int64,
            "n": pl.Int64,
        },
        orient="row",
    )
    bounds = [wilson(k, n) for k, n in zip(df["validated"], df["n"], strict=True)]
    return df.with_columns(
        pl.Series("low", [b[0] for b in bounds], dtype=pl.Float64),
        pl.Series("high", [b[1] for b in bounds], dtype=pl.Float64),
    )


def auto_check(cells: pl.DataFrame) -> pl.DataFrame:
    """Per cell and condition: auto against the better of single and dual on the same tasks.

    ``verdict``: ``ok`` (auto validated at least as many), ``within`` (fewer, but the better
    sub-planner's rate lies inside auto's 95 % interval) or ``below`` (fewer, outside it)."""
    out = []
    keys = cells.select("order", "cell", "condition").unique(maintain_order=True)
    for order, cell, condition in keys.iter_rows():
        rows = {
            r["planner"]: r
            for r in cells.filter(
                (pl.col("cell") == cell) & (pl.col("condition") == condition)
            ).iter_rows(named=True)
        }
        if "auto" not in rows:
            continue
        subs = [rows[p] for p in ("single", "dual") if p in rows]
        if not subs:
            continue
        best = max(subs, key=lambda r: r["validated"] / max(r["n"], 1))
        auto = rows["auto"]
        rate = best["validated"] / max(best["n"], 1)
        if auto["validated"] / max(auto["n"], 1) >= rate:
            verdict = "ok"
        elif auto["low"] <= rate <= auto["high"]:
            verdict = "within"
        else:
            verdict = "below"
        out.append((order, cell, condition, best["planner"], verdict))
    return pl.DataFrame(
        out,
        schema={
            "order": pl.Int64,
            "cell": pl.String,
            "condition": pl.String,
            "best_sub": pl.String,
            "verdict": pl.String,
        },
        orient="row",
    )


def _rate(r: dict[str, Any] | None) -> str:
    if r is None:
        return "×"
    return (
        f"{r['validated']}/{r['n']} ({100 * r['validated'] / max(r['n'], 1):.0f} %, "
        f"{100 * r['low']:.0f}–{100 * r['high']:.0f})"
    )


def _paper(condition: str, planner: str) -> str:
    if condition == POOLED:
        cells = [TABLE_II[c][planner] for c in CONDITIONS]
        known = [c for c in cells if c is not None]
        return f"{sum(k for k, _ in known)}/{sum(n for _, n in known)}" if known else "×"
    cell = TABLE_II[condition][planner]
    return "×" if cell is None else f"{cell[0]}/{cell[1]}"


def markdown(cells: pl.DataFrame) -> str:
    """Table II per cell × condition × planner (validated / tasks, rate, 95 % interval), the
    paper's numbers beside the empty table's, and auto's check against its sub-planners."""
    check = {(r["cell"], r["condition"]): r for r in auto_check(cells).iter_rows(named=True)}
    head = [
        "| cell | condition | "
        + " | ".join(PLANNER_TITLES[p] for p in PLANNERS)
        + " | paper (single / dual / auto) | auto vs best sub-planner |",
        "|---|---|" + "---|" * len(PLANNERS) + "---|---|",
    ]
    lines = []
    keys = cells.select("order", "cell", "condition").unique(maintain_order=True)
    for _, cell, condition in keys.sort("order", maintain_order=True).iter_rows():
        sel = cells.filter((pl.col("cell") == cell) & (pl.col("condition") == condition))
        rows = {r["planner"]: r for r in sel.iter_rows(named=True)}
        paper = " / ".join(_paper(condition, p) for p in PLANNERS) if cell == "empty" else "—"
        c = check.get((cell, condition))
        verdict = "—" if c is None else f"{c['verdict']} ({c['best_sub']})"
        label = f"**{condition}**" if condition == POOLED else condition
        lines.append(
            f"| {cell} | {label} | "
            + " | ".join(_rate(rows.get(p)) for p in PLANNERS)
            + f" | {paper} | {verdict} |"
        )
    below = [f"{k[0]} {k[1]}" for k, r in check.items() if r["verdict"] == "below"]
    note = (
        "Auto validated at least as many tasks as the better of single and dual, or the "
        "difference is inside auto's 95 % interval, in every cell and condition."
        if not below
        else f"Auto is below the better of its sub-planners beyond its interval in: "
        f"{', '.join(below)}."
    )
    text = [
        "# Table II across cells",
        "",
        "Validated successes / tasks per planner (rate, Wilson 95 % interval in %); × where "
        "the planner cannot serve the condition; `all` pools the conditions. The paper's "
        "column is its Table II (10 tasks per condition, the empty table).",
        "",
        *head,
        *lines,
        "",
        note,
        "",
    ]
    return "\n".join(text)


def figure(cells: pl.DataFrame) -> Figure:
    """Success per cell for the three planners, pooled over the conditions, with 95 %
    intervals."""
    pooled = cells.filter(pl.col("condition") == POOLED)
    names = pooled.sort("order").select("cell").unique(maintain_order=True)["cell"].to_list()
    fig = Figure(figsize=(max(4.0, 1.6 * len(names) + 1.5), 3.6), layout="constrained")
    ax = fig.subplots()
    x = np.arange(len(names))
    for k, p in enumerate(PLANNERS):
        sel = {r["cell"]: r for r in pooled.filter(pl.col("planner") == p).iter_rows(named=True)}
        xs, ys, lo, hi = [], [], [], []
        for xi, name in zip(x, names, strict=True):
            r = sel.get(name)
            if r is None or r["n"] == 0:
                continue
            rate = r["validated"] / r["n"]
            xs.append(xi + (k - 1) * 0.27)
            ys.append(rate)
            lo.append(rate - r["low"])
            hi.append(r["high"] - rate)
        ax.bar(xs, ys, 0.25, color=COLORS[p], label=PLANNER_TITLES[p])
        ax.errorbar(xs, ys, yerr=[lo, hi], fmt="none", ecolor="black", elinewidth=0.8, capsize=2)
    ax.set_xticks(x, names)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("validated success rate")
    ax.set_title("success per cell, all conditions pooled (95 % intervals)")
    ax.grid(axis="y", alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper center", ncols=3, fontsize=8)
    return fig
