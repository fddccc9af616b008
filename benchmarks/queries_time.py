"""The ``queries`` stage as ``dvc repro`` runs it, per pair, old and new code -> queries_time.json.

``python benchmarks/queries_time.py [--pairs nextage-ttube hrp2kai-workpiece ...] [--tasks N]
[--jobs J] [--before REF]`` runs ``stage=queries`` (every planner, motion planned and
validated; ``compute.query_jobs=J`` condition processes, default 1: clean timings; ``dvc repro``
runs 2, entries ``<pair>_jobs2``) for each robot x object pair on the upstream outputs of
``--processed`` (default data/processed, from ``dvc repro``), into a scratch folder, with
``--tasks`` tasks per condition (default: the dataset's), and records per pair the stage's
wall time, the summed ``motion_s`` of its rows, the validated rows per planner, Alg. 1's
replans per planner and the md5 of its tables. With ``--before`` the code of another checkout
(a folder, or a git ref checked out as a temporary worktree) runs the same pair right before,
as ``<pair>_before``: old and new code on one machine state. Its first run in a fresh worktree
compiles the numba kernels (cached on disk afterwards), so the before run starts with one
untimed warm-up task. ``--smoke``: nextage x ttube, one task per condition, on the
smoke-scale outputs.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import shutil
import tempfile
from pathlib import Path

import polars as pl
from harness import ROOT, Bench, add_before, checkout, commit, parser, pipeline_run, smoke_data

UPSTREAM = ("mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph")
TABLES = ("tasks", "results", "plans", "trajectories")


def stage_inputs(processed: Path, robot: str, obj: str, to: Path) -> None:
    """Copy one pair's upstream outputs into ``to``."""
    for s in UPSTREAM:
        if s == "grasps":
            shutil.copytree(processed / s, to / s, dirs_exist_ok=True)
        elif s in ("mesh", "placements"):
            shutil.copytree(processed / s / obj, to / s / obj, dirs_exist_ok=True)
        else:
            src = processed / s / robot / obj
            shutil.copytree(src, to / s / robot / obj, dirs_exist_ok=True)


def run(robot: str, obj: str, tmp: Path, extra: list[str], src: Path = ROOT) -> dict:
    """One queries run of the pair with the code of checkout ``src``."""
    args = ["stage=queries", f"robot={robot}", f"object={obj}", *extra]
    wall = pipeline_run(args, tmp / "processed", tmp / "reports", src=src, quiet=True)
    out = tmp / f"processed/queries/{robot}/{obj}"
    res = pl.read_parquet(out / "results.parquet")
    times = pl.read_parquet(tmp / f"reports/timings/queries/{robot}/{obj}.parquet")
    by = res.group_by("planner").agg(
        pl.col("success").sum().alias("validated"),
        pl.len().alias("rows"),
        pl.col("n_replans").sum().alias("replans"),
    )
    return {
        "wall_s": wall,
        "motion_s": round(float(times["motion_s"].sum() or 0.0), 3),
        "tasks": int(times.height),
        "planners": {
            r["planner"]: {k: int(r[k]) for k in ("validated", "rows", "replans")}
            for r in by.sort("planner").iter_rows(named=True)
        },
        "tables_md5": {
            t: hashlib.md5((out / f"{t}.parquet").read_bytes()).hexdigest() for t in TABLES
        },
    }


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--pairs", nargs="+", default=["nextage-ttube", "hrp2kai-workpiece"])
    ap.add_argument("--tasks", type=int, default=0, help="tasks per condition (0: the dataset's)")
    ap.add_argument("--processed", type=Path, default=ROOT / "data/processed")
    ap.add_argument("--jobs", type=int, default=1, help="compute.query_jobs (dvc repro: 2)")
    add_before(ap)
    args = ap.parse_args()
    extra = [f"compute.query_jobs={args.jobs}"]
    extra += [f"scale.n_queries={args.tasks}"] if args.tasks else []
    if args.smoke:
        args.pairs, args.processed = ["nextage-ttube"], smoke_data()
        extra = ["compute.query_jobs=1", "scale=smoke", "scale.n_queries=1"]
    bench = Bench("queries_time", args)
    out: dict = {"source": "stage=queries, every planner", "extra": extra}
    suffix = f"_jobs{args.jobs}" if args.jobs != 1 else ""  # beside the one-process figures
    with contextlib.ExitStack() as stack:
        before = stack.enter_context(checkout(args.before)) if args.before else None
        for pair in args.pairs:
            robot, obj = pair.split("-", 1)
            with tempfile.TemporaryDirectory(prefix="queries-time-") as d:
                tmp = Path(d)
                stage_inputs(args.processed, robot, obj, tmp / "processed")
                if before is not None:
                    warm = [*extra, "scale.n_queries=1"] if not args.smoke else extra
                    run(robot, obj, tmp, warm, src=before)  # numba's cache of that worktree
                    got = run(robot, obj, tmp, extra, src=before)
                    code = {"code": args.before_label, "commit": commit(before)}
                    out[f"{pair}{suffix}_before"] = {**code, **got}
                    print(pair, "before", json.dumps(got), flush=True)
                out[pair + suffix] = run(robot, obj, tmp, extra)
                print(pair, json.dumps(out[pair + suffix]), flush=True)
    bench.write(out, merge=not args.smoke)


if __name__ == "__main__":
    main()
