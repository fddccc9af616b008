"""Success under clutter: validated success and online time against the number of random boxes.

``python benchmarks/clutter.py --processed DIR`` runs the ``queries`` stage on nextage x ttube
for K = 0, 3, 6, 10 seeded boxes per task (``queries.scene=random queries.n_obstacles=K``: the
same tasks for every K, each box clear of the task's initial and goal footprints; every plan
motion-planned and checked by the independent validator, obstacles included), reading the
offline tables from ``DIR`` (e.g. a clone built by ``benchmarks/rebuild.py --keep``; without it
the offline stages run first into a scratch folder). Writes ``reports/benchmarks/clutter.json``
and, beside it, the report section ``clutter.md`` with its figure ``clutter.png``. ``--scale
paper`` runs every stage at that scale and writes ``clutter_paper.{json,md,png}`` instead.
``--before REF`` runs the same tasks and boxes with another checkout's code first (a folder, or
a git ref checked out as a temporary worktree), into ``before``. ``--smoke``: K = 0 and 2, one
task per condition, on the smoke-scale outputs
(:func:`harness.smoke_data`); the three files go to a temporary folder (or ``--out``'s).
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import polars as pl
from harness import ROOT, Bench, add_before, checkout, commit, parser, pipeline_run, smoke_data

OFFLINE = ("mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph")


def run(stage: str, processed: Path, reports: Path, *args: str, src: Path = ROOT) -> None:
    pipeline_run([f"stage={stage}", *args], processed, reports, src=src, quiet=True)


def measure(
    processed: Path,
    robot: str,
    obj: str,
    ks: list[int],
    n: int,
    scale: str = "default",
    src: Path = ROOT,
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
                src=src,
            )
            # a run among random boxes keeps its tables under <object>@boxes<K> (code before
            # b11dd05: under <object>, over the empty cell's)
            at = f"{obj}@boxes{k}" if k else obj
            if not (work / "queries" / robot / at).is_dir():
                at = obj
            d = work / "queries" / robot / at
            res = pl.read_parquet(d / "results.parquet")
            tasks = pl.read_parquet(d / "tasks.parquet")
            tim = pl.read_parquet(Path(tmp) / "reports/timings/queries" / robot / f"{at}.parquet")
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
                "replans_mean": round(float(r["n_replans"].mean()), 3) if r.height else None,
                "by_condition": {
                    c: [int(g["success"].sum()), g.height]
                    for (c,), g in sorted(r.group_by("condition"), key=lambda kv: kv[0])
                },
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
        f"`benchmarks/clutter.py`. Machine: {result['_machine']['cpus']} CPUs, load "
        f"{result['_machine']['load_avg']['start']} → {result['_machine']['load_avg']['end']}.",
        "",
        "| K boxes | single | dual | auto | online median (s) | motion median (s) |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    runs = [("", result["by_k"])]
    if result.get("before"):
        runs.append((f" ({result['before']['code']})", result["before"]["by_k"]))
    for label, by_k in runs:
        for k in ks:
            r = by_k[k]
            cells = [f"{r[p]['validated']}/{r[p]['tasks']}" for p in ("single", "dual", "auto")]
            cells += [f"{r['online_median_s']:.3f}", f"{r['motion_median_s']:.3f}"]
            lines.append(f"| {k}{label} | " + " | ".join(cells) + " |")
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
    ap = parser(__doc__)
    ap.add_argument("--processed", type=Path, help="offline tables (default: build them)")
    ap.add_argument("--robot", default="nextage")
    ap.add_argument("--object", default="ttube")
    ap.add_argument("--k", type=int, nargs="*", default=[0, 3, 6, 10])
    ap.add_argument("--n", type=int, default=10, help="tasks per condition")
    ap.add_argument("--scale", default="default", help="scale of every stage (default, paper)")
    add_before(ap)
    args = ap.parse_args()
    if args.smoke:
        args.processed, args.k, args.n, args.scale = smoke_data(), [0, 2], 1, "smoke"
    tag = "" if args.scale in ("default", "smoke") else f"_{args.scale}"
    bench = Bench("clutter" + tag, args)
    with tempfile.TemporaryDirectory(prefix="clutter-offline-") as tmp:
        processed = args.processed
        if processed is None:
            processed = Path(tmp) / "processed"
            for stage in OFFLINE:
                extra = ["gripper=robotiq85"] if stage == "grasps" else [f"robot={args.robot}"]
                scale = f"scale={args.scale}"
                run(stage, processed, Path(tmp) / "reports", f"object={args.object}", scale, *extra)
        before = {}
        if args.before:  # the same tasks and boxes with another checkout's code, first
            with checkout(args.before) as src:
                label = args.before_label or str(args.before)
                print(f"before: {label}", flush=True)
                before = {
                    "code": label,
                    "commit": commit(src),
                    "by_k": measure(
                        processed, args.robot, args.object, args.k, args.n, args.scale, src
                    ),
                }
        by_k = measure(processed, args.robot, args.object, args.k, args.n, args.scale)
    result = {
        "robot": args.robot,
        "object": args.object,
        "n_queries": args.n,
        "scale": args.scale,
        "by_k": by_k,
        **({"before": before} if before else {}),
    }
    doc = bench.write(result)
    md = bench.beside(".md")
    md.write_text(markdown(doc))
    figure(doc, bench.beside(".png"))
    print(md.read_text())


if __name__ == "__main__":
    main()
