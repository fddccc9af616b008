"""Motion planning on real plans (the queries stage's auto plans) -> reports/benchmarks/motion.json.

``python benchmarks/motion_queries.py [--processed DIR]`` runs ``queries`` for nextage x ttube
(default scale, from the outputs of ``dvc repro`` in DIR, default data/processed) with the auto
planner only (so that a task's ``motion_s`` is its one plan's) once per motion planner (OMPL
RRTConnect and our DD-RRT) on the same tasks (``--tasks`` per condition), into a scratch folder,
and records per planner the median motion time of a full plan (all segments, with Alg. 1's
replans, the final displacement-bounded check and the independent validator), the rate of tasks
whose trajectory validated, and replans per task. The synthetic-segment numbers of
``benchmarks/motion.py`` are kept under ``synthetic``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import polars as pl
from machine import load, machine

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "reports/benchmarks/motion.json"
UPSTREAM = ("mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph")


def run(robot: str, obj: str, planner: str, tasks: int, tmp: Path) -> dict:
    """One queries run with the auto planner only and motion.planner=planner."""
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline",
            "stage=queries",
            f"robot={robot}",
            f"object={obj}",
            f"motion.planner={planner}",
            "queries.planners=[auto]",
            f"scale.n_queries={tasks}",
            "progress=false",
            f"paths.processed={tmp}/processed",
            f"paths.reports={tmp}/reports",
        ],
        cwd=ROOT,
        check=True,
        stdout=subprocess.DEVNULL,
    )
    res = pl.read_parquet(tmp / f"processed/queries/{robot}/{obj}/results.parquet")
    auto = res.filter(pl.col("planner") == "auto")  # every condition; motion_s: per task
    times = pl.read_parquet(tmp / f"reports/timings/queries/{robot}/{obj}.parquet")
    planned = auto.filter(pl.col("motion_success").is_not_null()).join(
        times.select("task_id", "motion_s"), on="task_id"
    )
    return {
        "tasks": auto.height,
        "searched": int(planned.height),
        "median_motion_s": round(float(planned["motion_s"].median() or 0.0), 4),
        "p90_motion_s": round(float(planned["motion_s"].quantile(0.9) or 0.0), 4),
        "success_rate": round(float(planned["motion_success"].mean() or 0.0), 4),
        "replans_per_task": round(float(planned["n_replans"].mean() or 0.0), 4),
        "failures": {
            str(k): int(v)
            for k, v in planned.filter(~pl.col("motion_success"))["failure"]
            .value_counts()
            .iter_rows()
        },
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--robot", default="nextage")
    ap.add_argument("--object", default="ttube")
    ap.add_argument("--tasks", type=int, default=10, help="tasks per condition")
    ap.add_argument("--processed", type=Path, default=ROOT / "data/processed")
    args = ap.parse_args()
    key = f"{args.robot}/{args.object}"
    data = json.loads(OUT.read_text()) if OUT.exists() else {}
    entry = data.get(key, {})
    synthetic = entry.pop("synthetic", None) or {k: v for k, v in entry.items()}
    source = "queries stage, auto planner only, default scale"
    out: dict = {"synthetic": synthetic, "source": source}
    start = load()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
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
        for planner in ("rrtconnect", "ddrrt"):
            out[planner] = run(args.robot, args.object, planner, args.tasks, tmp)
            print(planner, json.dumps(out[planner]), flush=True)
    out["machine"] = machine(start)
    data[key] = out
    OUT.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
