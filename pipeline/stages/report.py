"""``report`` stage: the paper's Tables I and II, figures and DVC metrics (runs once).

Reads, for every robot x object of ``dataset`` that has them, ``queries/<robot>/<object>/
results.parquet`` (with the tasks' strata), ``reports/timings/queries/<robot>/<object>.parquet``
and the offline stage timings ``reports/timings/<stage>/...json``; writes ``reports/time_cost.md``,
``reports/time_cost.csv``, ``reports/success.md``, ``reports/figures/{success,online_time,
offline_time,counts}.png`` and ``reports/metrics.json``. Robot x object pairs without results are
listed as not available in both Markdown files; with none at all the stage fails (run
``stage=queries`` first).
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import polars as pl

from pipeline import io
from pipeline.config import Config
from pipeline.errors import InputError
from pipeline.report import figures, tables

log = logging.getLogger(__name__)
FIGURE_NAMES = ("success.png", "online_time.png", "offline_time.png", "counts.png")


@dataclass
class ReportInputs:
    results: pl.DataFrame  # results + robot, object
    online: pl.DataFrame  # online_timings + robot, object
    offline: pl.DataFrame  # robot, object, column, wall_s
    dofs: dict[str, int]
    available: list[str]  # "robot/object" with results
    missing: list[str]  # "robot/object" of the dataset without results


def offline_frame(reports: Path, robot: str, gripper: str, obj: str) -> pl.DataFrame:
    """Offline stage wall times of one robot x object from ``reports/timings`` (what exists)."""
    files = {
        "gp_s": [("grasps", gripper, obj)],
        "pp_s": [("placements", obj)],
        "ikcd_gx_s": [("poses", robot, obj), ("ikcd", robot, obj)],
        "ikcd_go_s": [("handover", robot, obj)],
        "graph_s": [("graph", robot, obj)],
    }
    rows = []
    for column, keys in files.items():
        for key in keys:
            path = reports.joinpath("timings", *key[:-1], f"{key[-1]}.json")
            if path.is_file():
                wall = float(json.loads(path.read_text())["wall_s"])
                rows.append({"robot": robot, "object": obj, "column": column, "wall_s": wall})
    schema = {"robot": pl.String, "object": pl.String, "column": pl.String, "wall_s": pl.Float64}
    return pl.DataFrame(rows, schema=schema)


def load_inputs(
    processed: Path, reports: Path, robots: list[str], objects: list[str]
) -> ReportInputs:
    """Everything the report needs, for the robot x object pairs that have results."""
    results, online, offline, available, missing = [], [], [], [], []
    dofs: dict[str, int] = {}
    for robot in robots:
        for obj in objects:
            name = f"{robot}/{obj}"
            rpath = processed / "queries" / robot / obj / "results.parquet"
            tpath = reports / "timings" / "queries" / robot / f"{obj}.parquet"
            run = reports / "timings" / "queries" / robot / f"{obj}.json"
            if not rpath.is_file() or not tpath.is_file() or not run.is_file():
                missing.append(name)
                continue
            # the queries run records the robot's gripper and degrees of freedom
            info = json.loads(run.read_text())
            gripper, dofs[robot] = str(info["gripper"]), int(info["dof"])
            tag = [pl.lit(robot).alias("robot"), pl.lit(obj).alias("object")]
            strata = io.read_table(rpath.with_name("tasks.parquet"), "tasks")
            res = io.read_table(rpath, "results").join(
                strata.select("task_id", "stratum"), on="task_id", how="left"
            )
            results.append(res.with_columns(tag))
            online.append(io.read_table(tpath, "online_timings").with_columns(tag))
            offline.append(offline_frame(reports, robot, gripper, obj))
            available.append(name)
    if not results:
        raise InputError(
            f"{processed}/queries: no queries results for any of robots {robots} x objects "
            f"{objects}; run stage=queries first"
        )
    return ReportInputs(
        pl.concat(results), pl.concat(online), pl.concat(offline), dofs, available, missing
    )


def build(inputs: ReportInputs, dpi: int = 120) -> dict[str, object]:
    """Every report file's content by relative path: str, DataFrame (CSV), dict (JSON) or
    Figure (PNG)."""
    cost = tables.time_cost(inputs.online, inputs.offline, inputs.dofs)
    succ = tables.success(inputs.results)
    return {
        "time_cost.md": tables.time_cost_markdown(cost, inputs.missing),
        "time_cost.csv": tables.time_cost_csv(cost),
        "success.md": tables.success_markdown(
            succ, inputs.missing, tables.strata(inputs.results), tables.failures(inputs.results)
        ),
        "metrics.json": {
            **tables.metrics(inputs.results, inputs.online, succ),
            "available": inputs.available,
            "missing": inputs.missing,
        },
        "figures/success.png": figures.success_figure(succ),
        "figures/online_time.png": figures.online_figure(inputs.online),
        "figures/offline_time.png": figures.offline_figure(inputs.offline),
        "figures/counts.png": figures.counts_figure(inputs.results),
    }


def plan_strips(reports: Path) -> str:
    """A Markdown section showing the keyframe strips of ``render`` (example plans), if any."""
    strips = sorted((reports / "figures" / "plans").glob("*_example.png"))
    if not strips:
        return ""
    lines = ["", "## Example plans (`render`)", ""]
    for png in strips:
        name = png.stem.removesuffix("_example").replace("_", " x ")
        rel = png.relative_to(reports).as_posix()
        lines += [f"**{name}** ([animation]({rel[:-4]}.gif))", "", f"![{name}]({rel})", ""]
    return "\n".join(lines)


def run(cfg: Config) -> None:
    processed, reports = Path(cfg.paths.processed), Path(cfg.paths.reports)
    inputs = load_inputs(processed, reports, list(cfg.dataset.robots), list(cfg.dataset.objects))
    files = build(inputs, cfg.report.dpi)
    files["success.md"] = str(files["success.md"]) + plan_strips(reports)
    (reports / "figures").mkdir(parents=True, exist_ok=True)
    with io.OutputSet() as out:
        for rel, content in files.items():
            path = reports / rel
            if isinstance(content, str):
                out.file(path, lambda p, c=content: p.write_text(c))
            elif isinstance(content, pl.DataFrame):
                out.file(path, lambda p, c=content: c.write_csv(p, float_precision=4))
            elif isinstance(content, dict):
                out.json(path, content)
            else:
                out.file(path, lambda p, c=content: c.savefig(p, format="png", dpi=cfg.report.dpi))
    log.info(
        "report: %d robot x object pair(s) (%s) -> %s; not available: %s",
        len(inputs.available),
        ", ".join(inputs.available),
        reports,
        ", ".join(inputs.missing) or "none",
    )
