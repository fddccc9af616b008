"""Success under clutter: validated success and online time against the number of random boxes.

``python benchmarks/clutter.py --processed DIR`` runs the ``queries`` stage on nextage x ttube
for K = 0, 3, 6, 10 seeded boxes per task (``queries.scene=random queries.n_obstacles=K``: the
same tasks for every K, each box clear of the task's initial and goal footprints; every plan
motion-planned and checked by the independent validator, obstacles included), reading the
offline tables from ``DIR`` (e.g. a clone built by ``benchmarks/rebuild.py --keep``; without it
the offline stages run first into a scratch folder). Writes ``reports/benchmarks/clutter.json``
and, beside it, the report section ``clutter.md`` with its figure ``clutter.png``. ``--scale
paper`` runs every stage at that scale and writes ``clutter_paper.{json,md,png}`` instead.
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
OUT = ROOT / "reports/benchmarks/clutter.json"
MD = ROOT / "reports/benchmarks/clutter.md"
FIG = ROOT / "reports/benchmarks/clutter.png"
OFFLINE = ("mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph")


def run(stage: str, processed: Path, reports: Path, *args: str) -> None:
    cmd = [
        sys.executable,
        "-m",
        "pipeline",
        f"stage={stage}",
        *args,
        f"paths.processed={processed}",
        f"paths.reports={reports}",
        "progress=false",
    ]
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)


def measure(
    processed: Path, robot: str, obj: str, ks: list[int], n: int, scale: str = "default"
) -> dict:
    out = {}
    for k in ks:
        with tempfile.TemporaryDirectory(prefix="clutter-") as tmp:
            work = Path(tmp) / "processed"
            shutil.copytree(processed, work, ignore=shutil.ignore_patterns("queries", "plan"))
            run(
                "queries",
                work,
                Path(tmp) / "reports",
                f"robot={robot}",
                f"object={obj}",
                f"scale={scale}",
                f"scale.n_queries={n}",
                f"queries.scene={'random' if k else 'fixed'}",
                f"queries.n_obstacles={k}",
            )
            d = work / "queries" / robot / obj
            res = pl.read_parquet(d / "results.parquet")
            tasks = pl.read_parquet(d / "tasks.parquet")
            tim = pl.read_parquet(Path(tmp) / "reports/timings/queries" / robot / f"{obj}.parquet")
        row = {
            "n_tasks": tasks.height,
            "boxes_placed_mean": float(tasks["n_obstacles"].mean()),
            "online_median_s": round(float(tim["online_s"].median()), 4),
            "online_mean_s": round(float(tim["online_s"].mean()), 4),
            "motion_median_s": round(float(tim["motion_s"].median()), 4),
        }
        for planner in ("single", "dual", "auto"):
            ok = pl.col("failure").fill_null("") != "not_applicable"
            r = res.filter((pl.col("planner") == planner) & ok)
            row[planner] = {
                "tasks": r.height,
                "validated": int(r["success"].sum()),
                "graph": int(r["graph_success"].sum()),
                "rate": round(float(r["success"].mean()), 4) if r.height else None,
                "min_clearance_mm": round(float(r["min_clearance_m"].min()) * 1e3, 3)
                if r.filter(pl.col("success")).height
                else None,
            }
        out[str(k)] = row
        print(f"K={k}: {json.dumps(row)}", flush=True)
    return out


def markdown(result: dict) -> str:
    ks = list(result["by_k"])
    lines = [
        "# Success under clutter",
        "",
        f"{result['robot']} x {result['object']}, scale={result['scale']}, {result['n_queries']} "
        "tasks per "
        "condition (the same tasks for every K), K seeded boxes per task on the table, clear of "
        "its initial and goal footprints. A success is a trajectory that passed the independent "
        "validator with the boxes; single counts the ir-gr and il-gl tasks only. Written by "
        f"`benchmarks/clutter.py`. Machine: {result['machine']['cpus']} CPUs, load "
        f"{result['machine']['load_avg_start']} → {result['machine']['load_avg_end']}.",
        "",
        "| K boxes | single | dual | auto | online median (s) | motion median (s) |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for k in ks:
        r = result["by_k"][k]
        cells = [f"{r[p]['validated']}/{r[p]['tasks']}" for p in ("single", "dual", "auto")]
        cells += [f"{r['online_median_s']:.3f}", f"{r['motion_median_s']:.3f}"]
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def figure(result: dict, path: Path) -> None:
    """Validated success (left) and the online time per task (right) against K."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ks = [int(k) for k in result["by_k"]]
    rows = [result["by_k"][str(k)] for k in ks]
    fig, (ax, at) = plt.subplots(1, 2, figsize=(9, 3.2))
    for p in ("single", "dual", "auto"):
        ax.plot(ks, [r[p]["rate"] for r in rows], marker="o", label=p)
    ax.set_xlabel("random boxes per task (K)")
    ax.set_ylabel("validated success")
    ax.set_ylim(0, 1.05)
    ax.set_xticks(ks)
    ax.legend()
    at.plot(ks, [r["online_median_s"] for r in rows], marker="o", label="median")
    at.plot(ks, [r["online_mean_s"] for r in rows], marker="s", ls="--", label="mean")
    at.set_xlabel("random boxes per task (K)")
    at.set_ylabel("online time per task (s)")
    at.set_ylim(0, None)
    at.set_xticks(ks)
    at.legend()
    scale = result.get("scale", "default")
    fig.suptitle(f"{result['robot']} x {result['object']}, scale={scale}: clutter")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processed", type=Path, help="offline tables (default: build them)")
    ap.add_argument("--robot", default="nextage")
    ap.add_argument("--object", default="ttube")
    ap.add_argument("--k", type=int, nargs="*", default=[0, 3, 6, 10])
    ap.add_argument("--n", type=int, default=10, help="tasks per condition")
    ap.add_argument("--scale", default="default", help="scale of every stage (default, paper)")
    args = ap.parse_args()
    tag = "" if args.scale == "default" else f"_{args.scale}"
    out, md, fig = (f.with_name(f.stem + tag + f.suffix) for f in (OUT, MD, FIG))
    start = load()
    with tempfile.TemporaryDirectory(prefix="clutter-offline-") as tmp:
        processed = args.processed
        if processed is None:
            processed = Path(tmp) / "processed"
            for stage in OFFLINE:
                extra = ["gripper=robotiq85"] if stage == "grasps" else [f"robot={args.robot}"]
                scale = f"scale={args.scale}"
                run(stage, processed, Path(tmp) / "reports", f"object={args.object}", scale, *extra)
        by_k = measure(processed, args.robot, args.object, args.k, args.n, args.scale)
    result = {
        "robot": args.robot,
        "object": args.object,
        "n_queries": args.n,
        "scale": args.scale,
        "by_k": by_k,
        "machine": machine(start),
    }
    out.write_text(json.dumps(result, indent=2) + "\n")
    md.write_text(markdown(result))
    figure(result, fig)
    print(md.read_text())


if __name__ == "__main__":
    main()
