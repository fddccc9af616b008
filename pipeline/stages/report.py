"""``report`` stage: the paper's Tables I and II, figures and DVC metrics (runs once).

Reads, for every robot x object of ``dataset`` that has them, ``queries/<robot>/<object>/
results.parquet`` (with the tasks' strata), ``execution/<robot>/<object>/execution.parquet``
(the validated plans' execution times), ``reports/timings/queries/<robot>/<object>.parquet``
and the offline stage timings ``reports/timings/<stage>/...json``. Writes two kinds of file:

- from the results alone, so byte-identical on every rebuild (the DVC outputs, committed):
  ``reports/success.md``, ``reports/execution.md``, ``reports/figures/{success,counts}.png``,
  ``reports/metrics.json``, ``reports/table2.json`` (Table II as ``{scene: {condition: {planner:
  {validated, n, ci95}}}}``);
- from wall times (:data:`TIMED_FILES`, git-ignored and not DVC outputs: an output's hash is in
  ``dvc.lock``, which would then change on every build): ``reports/time_cost.{md,csv,json}``,
  ``reports/figures/{online,offline}_time.png``. Copies from the last clean rebuild are committed
  in ``reports/reference/`` (``benchmarks/rebuild.py`` writes them).

The timings are not DVC dependencies either, so rerunning a stage by hand (which rewrites its
timing) does not make ``report`` stale. Robot x object pairs without results (or, in Table I,
without timings) are listed as not available; with no results at all the stage fails (run
``stage=queries`` first).
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import polars as pl

from pipeline import catalog, io, schemas
from pipeline.config import Config
from pipeline.errors import InputError
from pipeline.report import figures, tables

log = logging.getLogger(__name__)
FIGURE_NAMES = ("success.png", "online_time.png", "offline_time.png", "counts.png")
# report files that hold wall-clock times, relative to paths.reports (see the module docstring)
TIMED_FILES = (
    "time_cost.md",
    "time_cost.csv",
    "time_cost.json",
    "figures/online_time.png",
    "figures/offline_time.png",
)


@dataclass
class ReportInputs:
    results: pl.DataFrame  # results + robot, object
    online: pl.DataFrame  # online_timings + robot, object
    offline: pl.DataFrame  # robot, object, column, wall_s
    dofs: dict[str, int]
    available: list[str]  # "robot/object" with results
    missing: list[str]  # "robot/object" of the dataset without results
    untimed: list[str]  # "robot/object" with results but no queries timings (not in Table I)
    execution: pl.DataFrame  # execution + robot, object
    unexecuted: list[str]  # "robot/object" with results but no execution table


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


def load_inputs(cfg: Config, robots: list[str], objects: list[str]) -> ReportInputs:
    """Everything the report needs, for the robot x object pairs that have results (in the
    cell of ``cfg``: :func:`pipeline.catalog.scene_key`; the catalog locates the tables)."""
    reports, scene = Path(cfg.paths.reports), catalog.scene_key(cfg)
    results, online, offline, available, missing, untimed = [], [], [], [], [], []
    executed, unexecuted = [], []
    dofs: dict[str, int] = {}
    for robot in robots:
        for obj in objects:
            name, keys = f"{robot}/{obj}", {"robot": robot, "object": obj}
            rpath = catalog.path(cfg, "results", **keys)
            if not rpath.is_file():
                missing.append(name)
                continue
            tag = [pl.lit(robot).alias("robot"), pl.lit(obj).alias("object")]
            strata = catalog.read(cfg, "tasks", **keys)
            res = io.read_table(rpath, "results").join(
                strata.select("task_id", "stratum"), on="task_id", how="left"
            )
            results.append(res.with_columns(tag))
            available.append(name)
            epath = catalog.path(cfg, "execution", **keys)
            if epath.is_file():
                executed.append(io.read_table(epath, "execution").with_columns(tag))
            else:
                unexecuted.append(name)
            tpath = catalog.path(cfg, "online_timings", **keys)
            run = tpath.with_suffix(".json")
            if not tpath.is_file() or not run.is_file():
                untimed.append(name)
                continue
            # the queries run records the robot's gripper and degrees of freedom
            info = json.loads(run.read_text())
            gripper, dofs[robot] = str(info["gripper"]), int(info["dof"])
            online.append(io.read_table(tpath, "online_timings").with_columns(tag))
            offline.append(offline_frame(reports, robot, gripper, obj))
    if not results:
        where = f" in scene '{scene}'" if scene else ""
        raise InputError(
            f"{cfg.paths.processed}/queries: no queries results{where} for any of robots "
            f"{robots} x objects {objects}; run stage=queries first (with the same scene= / "
            "queries.scene)"
        )
    if untimed:
        log.warning("report: no queries timings for %s: not in Table I", ", ".join(untimed))
    if unexecuted:
        log.warning(
            "report: no execution table for %s (run stage=execution): no execution times",
            ", ".join(unexecuted),
        )
    return ReportInputs(
        pl.concat(results),
        pl.concat(online) if online else _empty("online_timings"),
        pl.concat(offline) if offline else offline_frame(reports, "", "", ""),
        dofs,
        available,
        missing,
        untimed,
        pl.concat(executed) if executed else _empty("execution"),
        unexecuted,
    )


def _empty(table: str) -> pl.DataFrame:
    cols = schemas.get(table).columns
    return pl.DataFrame(schema={**cols, "robot": pl.String, "object": pl.String})


def compute(inputs: ReportInputs, dpi: int = 120, scene: str = "") -> dict[str, object]:
    """Every report file's content by relative path: str, DataFrame (CSV), dict (JSON) or
    Figure (PNG). The keys of :data:`TIMED_FILES` hold wall times, the others results only.
    ``scene``: the cell's key (:func:`pipeline.catalog.scene_key`; '' the empty table)."""
    cost = tables.time_cost(inputs.online, inputs.offline, inputs.dofs, inputs.execution)
    succ = tables.success(inputs.results)
    metrics = tables.metrics(inputs.results, inputs.online, succ, inputs.execution)
    timed = {k: v for k, v in metrics.items() if k.startswith("median_")}
    return {
        "time_cost.md": tables.time_cost_markdown(cost, inputs.missing + inputs.untimed),
        "time_cost.csv": tables.time_cost_csv(cost),
        "time_cost.json": {**timed, "untimed": inputs.untimed},
        "success.md": tables.success_markdown(
            succ, inputs.missing, tables.strata(inputs.results), tables.failures(inputs.results)
        ),
        "table2.json": tables.table2(succ, scene or "empty"),
        "metrics.json": {
            **{k: v for k, v in metrics.items() if k not in timed},
            "available": inputs.available,
            "missing": inputs.missing,
        },
        "execution.md": tables.execution_markdown(
            tables.execution(inputs.execution), inputs.missing + inputs.unexecuted
        ),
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
    reports = Path(cfg.paths.reports)
    # robot= / object= on the command line: the report of those pairs (your own robot's)
    robots = [cfg.robot.name] if cfg.robot is not None else list(cfg.dataset.robots)
    objects = [cfg.object.name] if cfg.object is not None else list(cfg.dataset.objects)
    scene = catalog.scene_key(cfg)
    inputs = load_inputs(cfg, robots, objects)
    files = compute(inputs, cfg.report.dpi, scene)
    if scene:  # another cell's report goes beside the default one, and says which cell
        reports = reports / "scenes" / scene
        head = f"Scene: `{scene}` (queries in `{cfg.scene.name}`"
        head += f" with {cfg.queries.n_obstacles} random boxes a task)" if "boxes" in scene else ")"
        for rel in ("success.md", "time_cost.md", "execution.md"):
            files[rel] = f"{head}\n\n{files[rel]}"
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
