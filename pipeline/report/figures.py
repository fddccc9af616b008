"""The report's figures (pure: frames in, matplotlib Figures out; no pyplot, no files).

Frames as in :mod:`pipeline.report.tables`: ``success`` from :func:`tables.success`, ``online``
the per-task online timings, ``offline`` the per-stage wall times, ``results`` the results.
"""

from __future__ import annotations

import numpy as np
import polars as pl
from matplotlib.figure import Figure

from pipeline.report.tables import ALL, CONDITIONS, OFFLINE, PLANNER_TITLES, PLANNERS, time_cost

COLORS = {"single": "#4c72b0", "dual": "#dd8452", "auto": "#55a868"}
ONLINE_PARTS = {
    "ikcd_init_s": "IK,CD(G_i)",
    "ikcd_goal_s": "IK,CD(G_g)",
    "sg_s": "SG",
    "search_s": "search",
}
OFFLINE_PARTS = dict(
    zip(
        OFFLINE,
        ("grasps (gp)", "placements (pp)", "IK,CD(G_x)", "IK,CD(G_o)", "graph"),
        strict=True,
    )
)


def success_figure(success: pl.DataFrame) -> Figure:
    """Success rate per planner and condition: the pooled scope, then each robot (pooled over
    its objects). × marks a condition the planner cannot serve."""
    robots = sorted({s.split("/")[0] for s in success["scope"].to_list() if s != "pooled"})
    scopes = ["pooled", *robots]
    fig = Figure(figsize=(4.2 * len(scopes), 3.6), layout="constrained")
    axes = fig.subplots(1, len(scopes), squeeze=False)[0]
    for ax, scope in zip(axes, scopes, strict=True):
        df = success.filter(
            pl.col("scope").str.starts_with(f"{scope}/")
            if scope != "pooled"
            else pl.col("scope") == "pooled"
        )
        agg = df.group_by("condition", "planner").agg(
            pl.col("successes").sum(), pl.col("tasks").sum(), pl.col("applicable").any()
        )
        cells = {(r["condition"], r["planner"]): r for r in agg.iter_rows(named=True)}
        x = np.arange(len(CONDITIONS))
        for k, p in enumerate(PLANNERS):
            xs = x + (k - 1) * 0.27
            for xi, c in zip(xs, CONDITIONS, strict=True):
                r = cells.get((c, p))
                if r is None:
                    continue
                if not r["applicable"]:
                    ax.text(xi, 0.03, "×", ha="center", va="bottom", fontsize=13, color=COLORS[p])
                    continue
                rate = r["successes"] / max(r["tasks"], 1)
                ax.bar(
                    xi,
                    rate,
                    0.25,
                    color=COLORS[p],
                    label=PLANNER_TITLES[p] if c == CONDITIONS[0] else None,
                )
        n_tasks = max((r["tasks"] for r in cells.values()), default=0)
        ax.set_title(f"{scope} ({n_tasks} tasks per bar)")
        ax.set_xticks(x, CONDITIONS)
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("success rate")
        ax.grid(axis="y", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper center", ncols=3, fontsize=8)
    return fig


def online_figure(online: pl.DataFrame) -> Figure:
    """Table I's online time per task and its parts, per robot/object (stacked bars, seconds):
    the means of :func:`tables.time_cost` itself, so each stack's total, written on top, is
    Table I's t (means add up; medians would not); a black tick marks the median task's t (the
    table's number in parentheses)."""
    empty = pl.DataFrame(schema={"robot": pl.String, "object": pl.String, "column": pl.String})
    cost = time_cost(online, empty, {}) if online.height else pl.DataFrame()
    cost = cost.filter(pl.col("object") != ALL) if cost.height else cost
    labels = [f"{r}/{o}" for r, o in cost.select("robot", "object").rows()] if cost.height else []
    fig = Figure(figsize=(max(5.0, 1.1 * len(labels) + 2), 3.8), layout="constrained")
    ax = fig.subplots()
    bottom = np.zeros(len(labels))
    for col, name in ONLINE_PARTS.items():
        vals = cost[col].to_numpy() if cost.height else np.zeros(0)
        ax.bar(labels, vals, bottom=bottom, label=name)
        bottom += vals
    if cost.height:
        ax.scatter(
            labels,
            cost["online_median_s"],
            marker="_",
            s=300,
            color="k",
            zorder=3,
            label="median task",
        )
    for i, r in enumerate(cost.iter_rows(named=True) if cost.height else []):
        top = max(r["online_s"], r["online_median_s"])
        ax.text(i, top, f"{r['online_s']:.3f} s", ha="center", va="bottom", fontsize=8)
    ax.set_ylabel("mean wall time per task (s)")
    ax.set_title("Online cost per task (Table I: means, median task marked)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.tick_params(axis="x", rotation=30)
    ax.grid(axis="y", alpha=0.3)
    return fig


def offline_figure(offline: pl.DataFrame) -> Figure:
    """Offline wall time per stage, per robot/object (stacked bars, seconds)."""
    wide = (
        offline.pivot(
            on="column", index=["robot", "object"], values="wall_s", aggregate_function="sum"
        ).sort("robot", "object")
        if offline.height
        else pl.DataFrame(schema={"robot": pl.String, "object": pl.String})
    )
    labels = [f"{r}/{o}" for r, o in zip(wide["robot"], wide["object"], strict=True)]
    fig = Figure(figsize=(max(5.0, 1.1 * len(labels) + 2), 3.8), layout="constrained")
    ax = fig.subplots()
    bottom = np.zeros(len(labels))
    for col, name in OFFLINE_PARTS.items():
        vals = wide[col].fill_null(0.0).to_numpy() if col in wide.columns else 0.0 * bottom
        ax.bar(labels, vals, bottom=bottom, label=name)
        bottom += vals
    for i, total in enumerate(bottom):
        ax.text(i, total, f"{total:.0f} s", ha="center", va="bottom", fontsize=8)
    ax.set_ylabel("wall time (s)")
    ax.set_title("Offline cost per stage")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.tick_params(axis="x", rotation=30)
    ax.grid(axis="y", alpha=0.3)
    return fig


def counts_figure(results: pl.DataFrame) -> Figure:
    """Histograms of table regrasps and hand-overs per successful plan, per planner (all four
    conditions pooled)."""
    ok = results.filter(pl.col("success") & pl.col("condition").is_in(CONDITIONS))
    fig = Figure(figsize=(9.0, 3.6), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, col, title in zip(
        axes, ("n_regrasp", "n_handover"), ("table regrasps", "hand-overs"), strict=True
    ):
        top = int(ok[col].max() or 0) if ok.height else 0
        bins = np.arange(top + 1)
        for k, p in enumerate(PLANNERS):
            vals = ok.filter(pl.col("planner") == p)[col].to_numpy()
            counts = np.bincount(vals.astype(int), minlength=top + 1) if len(vals) else bins * 0
            ax.bar(bins + (k - 1) * 0.27, counts, 0.25, color=COLORS[p], label=PLANNER_TITLES[p])
        ax.set_xticks(bins)
        ax.set_xlabel(f"{title} per plan")
        ax.set_ylabel("successful plans")
        ax.set_title(f"Number of {title}")
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8)
    return fig


FIGURES = {
    "success.png": "success",
    "online_time.png": "online",
    "offline_time.png": "offline",
    "counts.png": "counts",
}
