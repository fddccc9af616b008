"""Table I (time cost) and Table II (success of the planners) from the pipeline's frames (pure).

Inputs, one row per item, ``robot`` and ``object`` columns added by the caller:

- ``online``: the ``online_timings`` tables (per task: ikcd_init_s, ikcd_goal_s, sg_s, search_s,
  online_s, n_paths);
- ``offline``: one row per robot x object x column (``gp_s`` grasp planning, ``pp_s`` stable
  placements, ``ikcd_gx_s`` poses + ikcd, ``ikcd_go_s`` hand-over, ``graph_s`` the graph stage)
  with ``wall_s``;
- ``results``: the ``results`` tables;
- ``execution``: the ``execution`` tables (per validated plan: duration_s, timing_ok, ...).
"""

from __future__ import annotations

import math

import polars as pl

from pipeline.report.paper import TABLE_I, TABLE_II
from pipeline.vocab import CONDITIONS, PLANNERS

ONLINE = ("ikcd_init_s", "ikcd_goal_s", "sg_s", "search_s", "online_s")
OFFLINE = ("gp_s", "pp_s", "ikcd_gx_s", "ikcd_go_s", "graph_s")
PLANNER_TITLES = {"single": "Sgl-arm planner", "dual": "Dual-arm planner", "auto": "Auto planner"}
ALL = "all"


def time_cost(
    online: pl.DataFrame,
    offline: pl.DataFrame,
    dofs: dict[str, int],
    execution: pl.DataFrame | None = None,
) -> pl.DataFrame:
    """Our Table I: one row per robot x object, then one per robot (object ``all``).

    Online columns are means over tasks (wall s), as the paper reports; a task's ``online_s``
    is the sum of its parts, so the mean ``online_s`` is the sum of the mean parts;
    ``online_median_s`` is the median task beside it; ``n_paths`` a mean, ``tasks`` a count;
    offline columns are the stage wall times (a robot's row: the mean over its objects) and
    ``offline_s`` their sum; ``exec_median_s`` and ``exec_p90_s`` the execution time of the
    auto planner's validated plans (``execution``, timings the validator passed).
    """
    keys = ["robot", "object"]
    on = _online_by(online, keys)
    off = _offline_wide(offline)
    per = off.join(on, on=keys, how="full", coalesce=True) if off.height else on
    if not per.height:
        return pl.DataFrame(schema={"robot": pl.String, "object": pl.String})
    per = _with_offline_total(per)
    robot_on = _online_by(online, ["robot"]).with_columns(pl.lit(ALL).alias("object"))
    robot_off = per.group_by("robot").agg([pl.col(c).mean() for c in (*OFFLINE, "offline_s")])
    robot = robot_off.join(robot_on, on="robot", how="full", coalesce=True).with_columns(
        pl.lit(ALL).alias("object")
    )
    out = pl.concat([per, robot.select(per.columns)], how="vertical_relaxed")
    out = out.with_columns(pl.col("robot").replace_strict(dofs, default=None).alias("dofs"))
    out = out.join(_auto_execution(execution), on=["robot", "object"], how="left")
    order = ["robot", "object", "dofs", *ONLINE, "online_median_s", "n_paths", "tasks"]
    order += [*OFFLINE, "offline_s", "exec_median_s", "exec_p90_s"]
    return out.select(order).sort(["robot", pl.col("object") == ALL, "object"])


def _auto_execution(execution: pl.DataFrame | None) -> pl.DataFrame:
    """exec_median_s, exec_p90_s of the auto planner's passed timings per robot x object and
    per robot (object ``all``)."""
    schema = {"robot": pl.String, "object": pl.String}
    schema |= {"exec_median_s": pl.Float64, "exec_p90_s": pl.Float64}
    if execution is None or not execution.height:
        return pl.DataFrame(schema=schema)
    auto = execution.filter((pl.col("planner") == "auto") & pl.col("timing_ok"))
    stats = [
        pl.col("duration_s").median().alias("exec_median_s"),
        pl.col("duration_s").quantile(0.9, "linear").alias("exec_p90_s"),
    ]
    per = auto.group_by("robot", "object").agg(stats)
    robot = auto.group_by("robot").agg(stats).with_columns(pl.lit(ALL).alias("object"))
    return pl.concat([per, robot.select(per.columns)]).select(list(schema))


def _online_by(online: pl.DataFrame, keys: list[str]) -> pl.DataFrame:
    schema = {k: pl.String for k in keys}
    if not online.height:
        return pl.DataFrame(
            schema={
                **schema,
                **dict.fromkeys(ONLINE, pl.Float64),
                "online_median_s": pl.Float64,
                "n_paths": pl.Float64,
                "tasks": pl.UInt32,
            }
        )
    return online.group_by(keys).agg(
        *[pl.col(c).mean() for c in ONLINE],
        pl.col("online_s").median().alias("online_median_s"),
        pl.col("n_paths").mean(),
        pl.len().alias("tasks"),
    )


def _offline_wide(offline: pl.DataFrame) -> pl.DataFrame:
    if not offline.height:
        return pl.DataFrame(schema={"robot": pl.String, "object": pl.String})
    wide = offline.pivot(
        on="column", index=["robot", "object"], values="wall_s", aggregate_function="sum"
    )
    return wide.with_columns(
        [pl.lit(None, pl.Float64).alias(c) for c in OFFLINE if c not in wide.columns]
    )


def _with_offline_total(df: pl.DataFrame) -> pl.DataFrame:
    for c in OFFLINE:
        if c not in df.columns:
            df = df.with_columns(pl.lit(None, pl.Float64).alias(c))
    return df.with_columns(pl.sum_horizontal([pl.col(c) for c in OFFLINE]).alias("offline_s"))


def _fmt(v: object, digits: int = 2) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if isinstance(v, int):
        return str(v)
    return f"{float(v):.{digits}f}"  # type: ignore[arg-type]


TIME_HEADER = (
    "| robot | objects | DoFs | IK,CD(G_i) | IK,CD(G_g) | SG | search | t | gp | pp | "
    "IK,CD(G_x) | hp | IK,CD(G_o) | graph | t | # paths | exec. | exec. p90 |"
)
N_TIME_COLUMNS = TIME_HEADER.count("|") - 1


def time_cost_markdown(table: pl.DataFrame, missing: list[str]) -> str:
    """reports/time_cost.md: Table I per robot with the paper's row beside ours, then per object."""
    lines = [
        "# Time cost (the paper's Table I)",
        "",
        "Online columns: means over the `queries` tasks of the wall time per task (s), as the "
        "paper reports: IK,CD(G_i) and IK,CD(G_g) the online IK + collision of the initial and "
        "goal pose's grasps, SG connecting them to the super graph, search the Dijkstra "
        "search; t per task is the sum of its parts (so the mean t is the sum of the means), "
        "the median task's t beside it in parentheses (the paper's t has no search column). "
        "Offline columns: stage wall times (s) "
        "from `reports/timings/`: gp `grasps`, pp `placements`, IK,CD(G_x) `poses` + `ikcd`, "
        "IK,CD(G_o) `handover` (our hand-over planning, hp, is part of it), graph `graph` (not in "
        "the paper); a robot's row is the mean over its objects. # paths: mean number of "
        "(initial grasp, goal grasp) pairs joined by a path with the fewest regrasps + "
        "hand-overs (the paper does not define its count). exec.: the median (and p90) time a "
        "robot takes to execute the auto planner's validated plans (s, `execution`: TOPP-RA "
        "within the URDF's velocity and the configured acceleration limits; not in the paper; "
        "per planner and condition in `execution.md`). Paper: Intel Xeon 2.8 GHz, "
        "Python 2.7; ours: this machine.",
        "",
        TIME_HEADER,
        "|" + "---|" * N_TIME_COLUMNS,
    ]
    for row in table.filter(pl.col("object") == ALL).iter_rows(named=True):
        lines.append(_time_row(f"{row['robot']} (ours)", _objects(table, row["robot"]), row))
        paper = TABLE_I.get(row["robot"])
        if paper:
            lines.append(_paper_row(row["robot"], paper))
    lines += ["", "## Per robot and object", "", TIME_HEADER, "|" + "---|" * N_TIME_COLUMNS]
    for row in table.filter(pl.col("object") != ALL).iter_rows(named=True):
        lines.append(_time_row(row["robot"], row["object"], row))
    lines += ["", _missing_note(missing)]
    return "\n".join(lines) + "\n"


def _objects(table: pl.DataFrame, robot: str) -> str:
    objs = table.filter((pl.col("robot") == robot) & (pl.col("object") != ALL))["object"]
    return ", ".join(objs.to_list())


def _time_row(robot: str, objects: str, r: dict[str, object]) -> str:
    cells = [robot, objects, _fmt(r["dofs"])]
    cells += [_fmt(r[c], 4) for c in ONLINE[:-1]]
    cells.append(f"{_fmt(r['online_s'], 4)} ({_fmt(r['online_median_s'], 4)})")
    cells += [_fmt(r["gp_s"]), _fmt(r["pp_s"]), _fmt(r["ikcd_gx_s"]), "(in G_o)"]
    cells += [_fmt(r["ikcd_go_s"]), _fmt(r["graph_s"]), _fmt(r["offline_s"])]
    cells.append(_fmt(r["n_paths"], 1))
    cells += [_fmt(r["exec_median_s"], 1), _fmt(r["exec_p90_s"], 1)]
    return "| " + " | ".join(cells) + " |"


def _paper_row(robot: str, p: dict[str, float]) -> str:
    cells = [f"{robot} (paper)", "", str(int(p["dofs"]))]
    cells += [_fmt(p["ikcd_init_s"]), _fmt(p["ikcd_goal_s"]), _fmt(p["sg_s"]), "–"]
    cells += [_fmt(p["online_s"]), _fmt(p["gp_s"]), _fmt(p["pp_s"]), _fmt(p["ikcd_gx_s"])]
    cells += [_fmt(p["hp_s"]), _fmt(p["ikcd_go_s"]), "–", _fmt(p["offline_s"])]
    cells += [_fmt(p["n_paths"]), "–", "–"]
    return "| " + " | ".join(cells) + " |"


def _missing_note(missing: list[str]) -> str:
    if not missing:
        return "Every robot x object of the dataset has results."
    return "Not available (no `queries` results): " + ", ".join(missing) + "."


def time_cost_csv(table: pl.DataFrame) -> pl.DataFrame:
    """Our rows (source ``ours``) and the paper's (``paper``, object ``all``), one frame."""
    ours = table.with_columns(pl.lit("ours").alias("source"))
    paper_rows = [
        {"source": "paper", "robot": r, "object": ALL, **{k: float(v) for k, v in p.items()}}
        for r, p in TABLE_I.items()
    ]
    paper = pl.DataFrame(paper_rows).with_columns(pl.col("dofs").cast(pl.Int64))
    return pl.concat([ours, paper], how="diagonal_relaxed").select(
        ["source", *[c for c in ours.columns if c != "source"]]
        + [c for c in paper.columns if c not in ours.columns]
    )


# --- execution --------------------------------------------------------------------------------


def execution(executed: pl.DataFrame) -> pl.DataFrame:
    """Per robot (and ``all``) x planner x condition (and ``all``): timed plans, refused by the
    validator, median and p90 execution time of the passed ones, the median share of it in
    gripper events."""
    schema = {"robot": pl.String, "planner": pl.String, "condition": pl.String}
    schema |= {"plans": pl.UInt32, "refused": pl.UInt32}
    schema |= {"median_s": pl.Float64, "p90_s": pl.Float64, "event_share": pl.Float64}
    if not executed.height:
        return pl.DataFrame(schema=schema)
    ok = pl.col("timing_ok")
    stats = [
        pl.len().alias("plans"),
        (~ok).sum().cast(pl.UInt32).alias("refused"),
        pl.col("duration_s").filter(ok).median().alias("median_s"),
        pl.col("duration_s").filter(ok).quantile(0.9, "linear").alias("p90_s"),
        (pl.col("event_s") / pl.col("duration_s")).filter(ok).median().alias("event_share"),
    ]
    frames = []
    for robot in (True, False):
        for cond in (True, False):
            keys = ["planner", *(["robot"] if robot else []), *(["condition"] if cond else [])]
            g = executed.group_by(keys).agg(stats)
            if not robot:
                g = g.with_columns(pl.lit(ALL).alias("robot"))
            if not cond:
                g = g.with_columns(pl.lit(ALL).alias("condition"))
            frames.append(g.select(list(schema)).cast(schema))  # type: ignore[arg-type]
    order = {c: i for i, c in enumerate([*CONDITIONS, ALL])}
    porder = {p: i for i, p in enumerate(PLANNERS)}
    out = pl.concat(frames)
    return out.sort(
        pl.col("robot") == ALL,
        "robot",
        pl.col("planner").replace_strict(porder, default=99),
        pl.col("condition").replace_strict(order, default=99),
    )


def execution_markdown(table: pl.DataFrame, missing: list[str]) -> str:
    """reports/execution.md: the median / p90 execution time of the validated plans per robot,
    planner and condition."""
    conds = [c for c in CONDITIONS if c in set(table["condition"].to_list())] + [ALL]
    lines = [
        "# Execution time of the validated plans",
        "",
        "The time a robot takes to execute each validated plan of `queries` (s): every straight "
        "joint-space line of the collision-checked path timed by TOPP-RA from rest to rest, "
        "within the URDF's joint velocity limits and `motion.acceleration_rad_s2`, grasps and "
        "releases at `motion.gripper_speed_m_s` (stage `execution`; tables `execution` and "
        "`timed_trajectories`). Each cell: median / p90 over the plans whose timing the "
        "validator passed, their count in parentheses. Events: the median share of a plan's "
        "time spent opening and closing the grippers.",
        "",
    ]
    refused = (
        int(table.filter((pl.col("robot") == ALL) & (pl.col("condition") == ALL))["refused"].sum())
        if table.height
        else 0
    )
    lines += [
        f"Timings the validator refused: {refused}.",
        "",
        "| robot | planner | " + " | ".join(conds) + " | events |",
        "|" + "---|" * (len(conds) + 3),
    ]
    for (robot, planner), g in table.group_by("robot", "planner", maintain_order=True):
        cells = {r["condition"]: r for r in g.iter_rows(named=True)}
        row = [str(robot), PLANNER_TITLES.get(str(planner), str(planner))]
        for c in conds:
            r = cells.get(c)
            ok = (r["plans"] - r["refused"]) if r else 0
            row.append(
                f"{_fmt(r['median_s'], 1)} / {_fmt(r['p90_s'], 1)} ({ok})" if r and ok else "–"
            )
        share = cells.get(ALL, {}).get("event_share")
        row.append(f"{100 * share:.0f} %" if share is not None else "–")
        lines.append("| " + " | ".join(row) + " |")
    if missing:
        lines += ["", "Not available (no `execution` tables): " + ", ".join(missing) + "."]
    return "\n".join(lines) + "\n"


# --- Table II ---------------------------------------------------------------------------------


def success(results: pl.DataFrame) -> pl.DataFrame:
    """Successes per scope (``robot/object`` and ``pooled``), condition and planner.

    Columns: scope, condition, planner, successes (validated trajectories), graph_successes
    (the graph search found a plan), tasks, applicable (False: the paper's ×), and where
    ``results`` has it min_clearance_m (the smallest validator clearance of the successes, m).
    """
    df = results.filter(pl.col("condition").is_in(CONDITIONS)).with_columns(
        (pl.col("failure").fill_null("") != "not_applicable").alias("applicable"),
        (pl.col("robot") + "/" + pl.col("object")).alias("scope"),
    )
    aggs = [
        pl.col("success").sum().cast(pl.Int64).alias("successes"),
        pl.col("graph_success").sum().cast(pl.Int64).alias("graph_successes"),
        pl.len().cast(pl.Int64).alias("tasks"),
        pl.col("applicable").any().alias("applicable"),
    ]
    if "min_clearance_m" in df.columns:  # the validator's, over the counted trajectories
        counted = pl.col("min_clearance_m").fill_nan(None).filter(pl.col("success"))
        aggs.append(counted.min().alias("min_clearance_m"))
    per = df.group_by("scope", "condition", "planner").agg(aggs)
    pooled = (
        df.group_by("condition", "planner").agg(aggs).with_columns(pl.lit("pooled").alias("scope"))
    )
    out = pl.concat([per, pooled.select(per.columns)])
    return out.sort(["scope", "condition", "planner"])


def _cell(row: dict[str, object] | None, column: str = "successes", interval: bool = False) -> str:
    if row is None:
        return "–"
    if not row["applicable"]:
        return "×"
    k, n = int(row[column]), int(row["tasks"])  # type: ignore[call-overload]
    if not interval or n == 0:
        return f"{k}/{n}"
    lo, hi = wilson(k, n)
    return f"{k}/{n} ({lo * 100:.0f}–{hi * 100:.0f} %)"


Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson's score interval (95 % by default) of a success rate k / n: (low, high) in
    [0, 1], (0, 1) for n = 0. Unlike k / n ± its normal error it stays in [0, 1] and is not
    empty at 0 / n or n / n."""
    if n <= 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * (p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5
    return max(0.0, centre - half), min(1.0, centre + half)


def table2(table: pl.DataFrame, scene: str) -> dict[str, dict[str, dict[str, dict[str, object]]]]:
    """Table II, machine-readable (``table2.json``): ``{scene: {condition: {planner:
    {"validated", "n", "ci95"}}}}`` of the pooled successes (applicable cells only; ``ci95``:
    :func:`wilson`, rounded to 4 digits); ``scene``: the cell's key, ``empty`` for the empty
    table."""
    pooled = table.filter((pl.col("scope") == "pooled") & pl.col("applicable"))
    out: dict[str, dict[str, dict[str, object]]] = {}
    for r in pooled.sort("condition", "planner").iter_rows(named=True):
        k, n = int(r["successes"]), int(r["tasks"])
        ci = [round(v, 4) for v in wilson(k, n)]
        out.setdefault(r["condition"], {})[r["planner"]] = {"validated": k, "n": n, "ci95": ci}
    return {scene: out}


STRATA = ("0", "1", "≥2", "none")  # fewest regrasps + hand-overs of the auto planner


def strata(results: pl.DataFrame) -> pl.DataFrame:
    """Pooled validated successes per condition, planner and stratum (the task's fewest
    regrasps + hand-overs under its condition: 0, 1, ≥2, or none when not connected).

    ``results`` needs the tasks' ``stratum`` column. Columns: condition, planner, stratum,
    successes, tasks.
    """
    s = pl.col("stratum")
    label = (
        pl.when(s.is_null())
        .then(pl.lit("none"))
        .when(s >= 2)
        .then(pl.lit("≥2"))
        .otherwise(s.cast(pl.String))
    )
    applicable = pl.col("failure").fill_null("") != "not_applicable"
    df = results.filter(pl.col("condition").is_in(CONDITIONS) & applicable)
    df = df.with_columns(label.alias("stratum"))
    return (
        df.group_by("condition", "planner", "stratum")
        .agg(
            pl.col("success").sum().cast(pl.Int64).alias("successes"),
            pl.len().cast(pl.Int64).alias("tasks"),
        )
        .sort("condition", "planner", "stratum")
    )


def failures(results: pl.DataFrame) -> pl.DataFrame:
    """Pooled failure causes per planner (not applicable rows left out): planner, cause, rows.
    A trajectory the validator rejected counts as ``motion: invalid trajectory``."""
    cause = pl.col("failure").str.replace(r" \(.*\)$", "")
    return (
        results.filter(pl.col("failure").is_not_null() & (pl.col("failure") != "not_applicable"))
        .with_columns(cause.alias("cause"))
        .group_by("planner", "cause")
        .agg(pl.len().cast(pl.Int64).alias("rows"))
        .sort("planner", "rows", "cause", descending=[False, True, False])
    )


def _paper_cell(v: tuple[int, int] | None) -> str:
    return "×" if v is None else f"{v[0]}/{v[1]}"


def success_markdown(
    table: pl.DataFrame,
    missing: list[str],
    by_stratum: pl.DataFrame | None = None,
    causes: pl.DataFrame | None = None,
) -> str:
    """reports/success.md: Table II pooled (paper beside), strata, failure causes, graph-level
    successes, then per robot and object."""
    lines = [
        "# Success of the planners (the paper's Table II)",
        "",
        "Validated successes / tasks of the `queries` stage: a success is a trajectory that "
        "passed the independent validator (after Alg. 1's replans). A task of a condition is one "
        "where the condition's start arm can grasp the initial pose and its goal arm the goal "
        "pose, so every planner is asked the same, feasible-to-start question. × = not "
        "applicable (the single-arm planner cannot start with one arm and end with the other). "
        "In brackets: the rate's 95 % interval (Wilson's). The paper's columns: 10 random tasks "
        "over its five objects. The same table, machine-readable: `table2.json`.",
        "",
    ]
    scopes = sorted(s for s in table["scope"].unique().to_list() if s != "pooled")
    if missing:  # say what the pool holds, not "every" pair
        names = ", ".join(scopes) or "none"
        lines += [f"## Pooled over the {len(scopes)} robot × object pair(s) run: {names}", ""]
    else:
        lines += ["## Pooled over every robot and object", ""]
    pooled = table.filter(pl.col("scope") == "pooled")
    lines += _success_block(pooled, with_paper=True, interval=True)
    if "min_clearance_m" in pooled.columns and pooled["min_clearance_m"].drop_nulls().len():
        least = float(pooled["min_clearance_m"].min())  # type: ignore[arg-type]
        touch = " (negative: an overlap within the validator's penetration tolerance)"
        lines += [
            "",
            "Every counted trajectory passed the independent validator (its own collision model, "
            "4 x denser interpolation than the planner); the smallest clearance among them is "
            f"{least * 1e3:.4f} mm{touch if least < 0 else ''}.",
        ]
    lines += [
        "",
        "### Graph-level successes (the search found a plan; no motion)",
        "",
        "Not a result by itself: the auto graph contains the single and dual graphs, so auto is "
        "at least as good here by construction. The validated table above is the measurement.",
        "",
    ]
    lines += _success_block(pooled, with_paper=False, column="graph_successes")
    if by_stratum is not None and by_stratum.height:
        lines += ["", "### By stratum (fewest regrasps + hand-overs of the task)", ""]
        lines += _strata_block(by_stratum)
    if causes is not None:
        lines += ["", "### Failure causes (rows that failed, pooled)", ""]
        lines += ["| planner | cause | rows |", "|---|---|---|"]
        lines += [
            f"| {r['planner']} | `{r['cause']}` | {r['rows']} |"
            for r in causes.iter_rows(named=True)
        ] or ["| – | none | 0 |"]
    for scope in scopes:
        lines += ["", f"## {scope}", ""]
        lines += _success_block(table.filter(pl.col("scope") == scope), with_paper=False)
    lines += ["", _missing_note(missing)]
    return "\n".join(lines) + "\n"


def _strata_block(t: pl.DataFrame) -> list[str]:
    cells = {(r["condition"], r["planner"], r["stratum"]): r for r in t.iter_rows(named=True)}
    head = ["condition", "planner", *STRATA]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c in CONDITIONS:
        for p in PLANNERS:
            row = [c, PLANNER_TITLES[p]]
            any_rows = any((c, p, s) in cells for s in STRATA)
            for s in STRATA:
                r = cells.get((c, p, s))
                row.append(f"{r['successes']}/{r['tasks']}" if r else ("–" if any_rows else "×"))
            lines.append("| " + " | ".join(row) + " |")
    return lines


def _success_block(
    t: pl.DataFrame, with_paper: bool, column: str = "successes", interval: bool = False
) -> list[str]:
    cells = {(r["condition"], r["planner"]): r for r in t.iter_rows(named=True)}
    head = [""] + [PLANNER_TITLES[p] for p in PLANNERS]
    if with_paper:
        head += [f"{PLANNER_TITLES[p]} (paper)" for p in PLANNERS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c in CONDITIONS:
        row = [c] + [_cell(cells.get((c, p)), column, interval) for p in PLANNERS]
        if with_paper:
            row += [_paper_cell(TABLE_II[c][p]) for p in PLANNERS]
        lines.append("| " + " | ".join(row) + " |")
    caps = {"regrasp": ("○", "×", "○"), "handover": ("×", "○", "○")}
    for name, marks in caps.items():
        row = [name, *marks] + (list(marks) if with_paper else [])
        lines.append("| " + " | ".join(row) + " |")
    return lines


def metrics(
    results: pl.DataFrame,
    online: pl.DataFrame,
    table: pl.DataFrame,
    executed: pl.DataFrame | None = None,
) -> dict:
    """reports/metrics.json (DVC metrics): pooled success rates, median online time, the median
    execution time per planner and the timings the validator refused."""
    pooled = table.filter((pl.col("scope") == "pooled") & pl.col("applicable"))
    by_planner = pooled.group_by("planner").agg(pl.col("successes").sum(), pl.col("tasks").sum())
    out: dict[str, object] = {
        "tasks": int(results.select(pl.struct("robot", "object", "task_id").n_unique()).item())
        if results.height
        else 0,
        "success_rate": {
            r["planner"]: round(r["successes"] / r["tasks"], 4)
            for r in by_planner.sort("planner").iter_rows(named=True)
            if r["tasks"]
        },
        "success_rate_by_condition": {
            f"{r['planner']}/{r['condition']}": round(r["successes"] / r["tasks"], 4)
            for r in pooled.sort("planner", "condition").iter_rows(named=True)
            if r["tasks"]
        },
    }
    if executed is not None and executed.height:
        ok = executed.filter(pl.col("timing_ok"))
        out["execution_median_s"] = {
            str(r["planner"]): round(float(r["duration_s"]), 3)
            for r in ok.group_by("planner")
            .agg(pl.col("duration_s").median())
            .sort("planner")
            .iter_rows(named=True)
        }
        out["execution_refused"] = int((~executed["timing_ok"]).sum())
    for c in ONLINE:
        med = online[c].median() if online.height else None
        out[f"median_{c}"] = round(float(med), 5) if med is not None else None  # type: ignore[arg-type]
    return out
