"""Choosing plans by time: the same tasks searched by count (the paper's) and by execution time.

``python benchmarks/search_cost.py [--processed DIR] [--pairs nextage-ttube hrp5p-drill ...]``
runs, per robot x object pair, the ``queries`` stage with ``search.cost=time`` (a hand-over
weighed against a table regrasp by ``search.handover_s`` / ``search.regrasp_s``, fitted here
from the count run's timed plans) and the ``execution`` stage on its plans, reading the offline
tables from ``DIR`` (default ``data/processed``, built by ``dvc repro``), and compares them with
``DIR``'s own ``queries`` and ``execution`` outputs (``search.cost=regrasps``; run again in a
scratch folder when missing). Both runs draw the same tasks (checked). Per planner: validated
successes, regrasps and hand-overs per validated plan, the median and p90 execution time on
the tasks both runs validated, and for the auto planner how often it chose one arm or two.
Writes ``reports/benchmarks/search_cost.json``. ``--smoke``: nextage x ttube at smoke scale.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np
import polars as pl
from harness import ROOT, Bench, parser, pipeline_run, smoke_data

OFFLINE = ("mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph")
KEY = ["task_id", "planner", "condition"]
PAIRS = ["nextage-ttube", "nextage-workpiece", "hrp2kai-drill", "hrp2kai-connector"]
PAIRS += ["hrp5p-ttube", "hrp5p-planerear"]


def fit(processed: Path, pairs: list[tuple[str, str]]) -> dict[str, float]:
    """execution time ~ t0 + regrasp_s * regrasps + handover_s * hand-overs, least squares over
    the validated plans of the count run (all planners)."""
    rows = [joined(processed, r, o) for r, o in pairs]
    d = pl.concat([x for x in rows if x.height])
    a = np.c_[np.ones(d.height), d["n_regrasp"].to_numpy(), d["n_handover"].to_numpy()]
    y = d["duration_s"].to_numpy()
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    r2 = 1.0 - float(((y - a @ coef) ** 2).sum()) / float(((y - y.mean()) ** 2).sum() or 1.0)
    return {
        "plans": d.height,
        "base_s": round(float(coef[0]), 2),
        "regrasp_s": round(float(coef[1]), 2),
        "handover_s": round(float(coef[2]), 2),
        "r2": round(r2, 3),
    }


def joined(processed: Path, robot: str, obj: str) -> pl.DataFrame:
    """Validated results with their execution times (timings the validator passed)."""
    res = pl.read_parquet(processed / "queries" / robot / obj / "results.parquet")
    ex = pl.read_parquet(processed / "execution" / robot / obj / "execution.parquet")
    cols = [*KEY, "n_regrasp", "n_handover", "arms_used"]
    return (
        res.filter(pl.col("success"))
        .select(cols)
        .join(ex.filter(pl.col("timing_ok")).select(*KEY, "duration_s"), on=KEY)
    )


def run_queries(work: Path, reports: Path, robot: str, obj: str, extra: list[str]) -> None:
    args = [f"robot={robot}", f"object={obj}", *extra]
    pipeline_run(["stage=queries", *args], work, reports, quiet=True)
    pipeline_run(["stage=execution", *args], work, reports, quiet=True)


def scratch(processed: Path, tmp: Path) -> Path:
    """A processed folder whose offline stages are ``processed``'s (linked, read only)."""
    work = tmp / "processed"
    work.mkdir(parents=True)
    for stage in OFFLINE:
        if (processed / stage).exists():
            (work / stage).symlink_to((processed / stage).resolve())
    return work


def compare(base: Path, timed: Path, robot: str, obj: str) -> dict:
    t0 = pl.read_parquet(base / "queries" / robot / obj / "tasks.parquet")
    t1 = pl.read_parquet(timed / "queries" / robot / obj / "tasks.parquet")
    same = ["task_id", "condition", "init_world_T_obj", "goal_world_T_obj"]
    assert t0.select(same).equals(t1.select(same)), f"{robot}/{obj}: the runs drew other tasks"
    a, b = joined(base, robot, obj), joined(timed, robot, obj)
    out: dict = {"tasks": t0.height}
    for planner in ("single", "dual", "auto"):
        pa, pb = a.filter(pl.col("planner") == planner), b.filter(pl.col("planner") == planner)
        both = pa.join(pb, on=KEY, suffix="_time")
        row = {
            "validated": [pa.height, pb.height],
            "regrasps": [int(pa["n_regrasp"].sum()), int(pb["n_regrasp"].sum())],
            "handovers": [int(pa["n_handover"].sum()), int(pb["n_handover"].sum())],
            "both_validated": both.height,
            "changed_plans": int(
                (
                    (both["n_regrasp"] != both["n_regrasp_time"])
                    | (both["n_handover"] != both["n_handover_time"])
                ).sum()
            ),
        }
        if both.height:
            for name, col in (("execution_median_s", "median"), ("execution_p90_s", "p90")):
                q = 0.5 if col == "median" else 0.9
                row[name] = [
                    round(float(both["duration_s"].quantile(q, "linear") or 0.0), 2),
                    round(float(both["duration_s_time"].quantile(q, "linear") or 0.0), 2),
                ]
            row["execution_total_s"] = [
                round(float(both["duration_s"].sum()), 1),
                round(float(both["duration_s_time"].sum()), 1),
            ]
        if planner == "auto":
            row["one_arm"] = [
                int((pa["arms_used"] != "right+left").sum()),
                int((pb["arms_used"] != "right+left").sum()),
            ]
        out[planner] = row
    return out


def totals(per_pair: dict[str, dict]) -> dict:
    """Sums over the pairs of every [count, time] figure that adds up."""
    out: dict = {}
    for planner in ("single", "dual", "auto"):
        acc: dict = {}
        for pair in per_pair.values():
            for k, v in pair[planner].items():
                if k.endswith(("_median_s", "_p90_s")):
                    continue
                if isinstance(v, list):
                    acc[k] = [x + y for x, y in zip(acc.get(k, [0, 0]), v, strict=True)]
                else:
                    acc[k] = acc.get(k, 0) + v
        out[planner] = acc
    return out


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--processed", type=Path, default=ROOT / "data" / "processed")
    ap.add_argument("--pairs", nargs="+", default=PAIRS, help="robot-object pairs")
    args = ap.parse_args()
    bench = Bench("search_cost", args)
    extra: list[str] = []
    if args.smoke:
        processed, pairs = smoke_data(OFFLINE), [("nextage", "ttube")]
        extra = ["scale=smoke", "compute.n_jobs=1", "scale.n_queries=2"]
    else:
        processed = args.processed.resolve()
        pairs = [tuple(p.split("-", 1)) for p in args.pairs]
    with tempfile.TemporaryDirectory(prefix="search-cost-") as tmp:
        base = processed
        missing = [
            (r, o)
            for r, o in pairs
            if not (processed / "execution" / r / o / "execution.parquet").is_file()
        ]
        if missing or args.smoke:  # the count run, in a scratch folder of its own
            base = scratch(processed, Path(tmp) / "count")
            for r, o in pairs:
                run_queries(base, Path(tmp) / "count" / "reports", r, o, extra)
        weights = fit(base, pairs)
        timed = scratch(processed, Path(tmp) / "time")
        cost = ["search.cost=time", f"search.regrasp_s={weights['regrasp_s']}"]
        cost.append(f"search.handover_s={max(weights['handover_s'], 0.01)}")
        for r, o in pairs:
            run_queries(timed, Path(tmp) / "time" / "reports", r, o, [*extra, *cost])
        per_pair = {f"{r}/{o}": compare(base, timed, r, o) for r, o in pairs}
        shutil.rmtree(Path(tmp), ignore_errors=True)
    bench.write(
        {
            "note": "each figure is [search.cost=regrasps, search.cost=time] on the same tasks; "
            "execution times on the tasks both runs validated; one_arm: auto plans that use "
            "one arm only",
            "fit": weights,
            "pairs": per_pair,
            "total": totals(per_pair),
        }
    )


if __name__ == "__main__":
    main()
