"""Motion planning on real plans (the queries stage's auto plans) -> motion_queries.json.

``python benchmarks/motion_queries.py [--processed DIR]`` runs ``queries`` for nextage x ttube
(default scale, from the outputs of ``dvc repro`` in DIR, default data/processed) with the auto
planner only (so that a task's ``motion_s`` is its one plan's) once per motion planner (OMPL
RRTConnect and our DD-RRT) on the same tasks (``--tasks`` per condition), into a scratch folder,
and records per planner the median motion time of a full plan (all segments, with Alg. 1's
replans, the final displacement-bounded check and the independent validator), the rate of tasks
whose trajectory validated, and replans per task, into ``reports/benchmarks/motion_queries.json``
(merged per ``<robot>/<object>[/<scale>]`` key; ``benchmarks/motion.py``'s synthetic plans are in
``motion.json``). ``--scale paper`` plans the paper-scale tasks (DIR then holds paper-scale
outputs).

``--profile`` runs each under cProfile, into ``<planner>_profiled`` (beside an unprofiled run's
figures), with ``profile_per_plan_s``: the mean seconds per
planned task in the joint-space and Cartesian search with its shortcuts (``plan_segment``
without the final check), the final displacement-bounded check of each path
(``SegmentChecker.path_status``), the independent validator (``validate``) and Alg. 1's graph
replanning (``replan``). cProfile slows Python code more than C++ calls, so these are shares
rather than times.

``--before DIR`` runs the code of another checkout (``git worktree add DIR <commit>``) on the
same tasks right before each planner's run, as ``<planner>_before`` (``--before-label`` names
its code; ``--before REF``: a git ref, checked out as a temporary worktree): old and new code
in one run on one machine state, and whether their tables agree. ``--smoke``: one task per
condition, RRTConnect, on the smoke-scale outputs (:func:`harness.smoke_data`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import pstats
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import polars as pl
from harness import ROOT, Bench, add_before, checkout, code_env, commit, parser, smoke_data

UPSTREAM = ("mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph")


PHASES = {  # profile_per_plan_s: phase -> (module path, function) of pipeline code
    "plan_segment": ("pipeline/motion/planner.py", "plan_segment"),
    "final_check": ("pipeline/motion/planner.py", "path_status"),
    "validator": ("pipeline/motion/validator/verdict.py", "validate"),
    "replan_search": ("pipeline/motion/replanning.py", "replan"),
    "task_motion": ("pipeline/motion/replanning.py", "plan_task_motion"),
}


def phases(prof: Path, n: int) -> dict[str, float]:
    """Cumulative seconds per PHASES entry, per planned task (search: plan_segment without the
    final check)."""
    stats = pstats.Stats(str(prof)).stats  # type: ignore[attr-defined]
    cum = dict.fromkeys(PHASES, 0.0)
    for (path, _, func), row in stats.items():
        for name, (mod, fn) in PHASES.items():
            if func == fn and path.endswith(mod):
                cum[name] += row[3]
    out = {k: round(v / max(n, 1), 4) for k, v in cum.items()}
    out["search"] = round(out.pop("plan_segment") - out["final_check"], 4)
    out["other"] = round(
        out["task_motion"]
        - out["search"]
        - out["final_check"]
        - out["validator"]
        - out["replan_search"],
        4,
    )
    return out


def run(
    robot: str,
    obj: str,
    planner: str,
    tasks: int,
    tmp: Path,
    scale: str = "default",
    profile: bool = False,
    src: Path = ROOT,
) -> dict:
    """One queries run with the auto planner only and motion.planner=planner, with the code
    of checkout ``src``."""
    prof = tmp / f"{planner}.prof"
    subprocess.run(
        [
            sys.executable,
            *(["-m", "cProfile", "-o", str(prof)] if profile else []),
            "-m",
            "pipeline",
            "stage=queries",
            f"robot={robot}",
            f"object={obj}",
            f"motion.planner={planner}",
            "queries.planners=[auto]",
            f"scale={scale}",
            f"scale.n_queries={tasks}",
            "progress=false",
            f"paths.processed={tmp}/processed",
            f"paths.reports={tmp}/reports",
        ],
        cwd=src,
        check=True,
        stdout=subprocess.DEVNULL,
        env=code_env(src),
    )
    res = pl.read_parquet(tmp / f"processed/queries/{robot}/{obj}/results.parquet")
    auto = res.filter(pl.col("planner") == "auto")  # every condition; motion_s: per task
    times = pl.read_parquet(tmp / f"reports/timings/queries/{robot}/{obj}.parquet")
    planned = auto.filter(pl.col("motion_success").is_not_null()).join(
        times.select("task_id", "motion_s"), on="task_id"
    )
    extra = {"profile_per_plan_s": phases(prof, planned.height)} if profile else {}
    return {
        **extra,
        "tasks": auto.height,
        "searched": int(planned.height),
        "median_motion_s": round(float(planned["motion_s"].median() or 0.0), 4),
        "p90_motion_s": round(float(planned["motion_s"].quantile(0.9) or 0.0), 4),
        "success_rate": round(float(planned["motion_success"].mean() or 0.0), 4),
        "replans_per_task": round(float(planned["n_replans"].mean() or 0.0), 4),
        "tables_md5": {
            t: hashlib.md5(
                (tmp / f"processed/queries/{robot}/{obj}/{t}.parquet").read_bytes()
            ).hexdigest()
            for t in ("tasks", "results", "plans", "trajectories")
        },
        "failures": {
            str(k): int(v)
            for k, v in planned.filter(~pl.col("motion_success"))["failure"]
            .value_counts()
            .iter_rows()
        },
    }


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--robot", default="nextage")
    ap.add_argument("--object", default="ttube")
    ap.add_argument("--tasks", type=int, default=10, help="tasks per condition")
    ap.add_argument("--processed", type=Path, default=ROOT / "data/processed")
    ap.add_argument("--scale", default="default")
    ap.add_argument("--profile", action="store_true", help="add profile_per_plan_s (cProfile)")
    ap.add_argument("--planners", nargs="+", default=["rrtconnect", "ddrrt"])
    add_before(ap)
    args = ap.parse_args()
    if args.smoke:
        args.tasks, args.scale, args.planners = 1, "smoke", ["rrtconnect"]
        args.processed = smoke_data()
    bench = Bench("motion_queries", args)
    key = f"{args.robot}/{args.object}" + ("" if args.scale == "default" else f"/{args.scale}")
    entry = bench.previous().get(key, {})
    out: dict = {"source": f"queries stage, auto planner only, scale={args.scale}"}
    suffix = "_profiled" if args.profile else ""  # beside the unprofiled times
    with tempfile.TemporaryDirectory() as d, contextlib.ExitStack() as stack:
        tmp = Path(d)
        before = stack.enter_context(checkout(args.before)) if args.before else None
        for s in UPSTREAM:
            src = args.processed / s
            if s in ("mesh", "placements"):
                shutil.copytree(src / args.object, tmp / "processed" / s / args.object)
            elif s == "grasps":
                shutil.copytree(src, tmp / "processed" / s)
            else:
                shutil.copytree(
                    src / args.robot / args.object, tmp / "processed" / s / args.robot / args.object
                )
        for planner in args.planners:
            if before is not None:
                got = run(
                    args.robot,
                    args.object,
                    planner,
                    args.tasks,
                    tmp,
                    args.scale,
                    args.profile,
                    src=before,
                )
                code = {"code": args.before_label, "commit": commit(before)}
                out[planner + suffix + "_before"] = {**code, **got}
                print(planner, "before", json.dumps(got), flush=True)
            out[planner + suffix] = run(
                args.robot, args.object, planner, args.tasks, tmp, args.scale, args.profile
            )
            print(planner, json.dumps(out[planner + suffix]), flush=True)
    keep = {k: v for k, v in entry.items() if k.endswith("_profiled") != args.profile}
    bench.write({key: {**keep, **out}}, merge=True)


if __name__ == "__main__":
    main()
