"""The published example robots end to end -> reports/benchmarks/examples.{md,json}.

``python benchmarks/examples.py`` runs ``robot_setup`` and then every stage from ``mesh`` to
``queries`` for the robots of ``conf/robot/`` that come from ``example-robot-data`` unedited
(TALOS with mounted Robotiq grippers; a cell of two Pandas with their own hands; PR2, whose
forearm and wrist rolls are continuous joints, with mounted Robotiq grippers), as the README's
"Your own robot" says, at ``scale=default`` with one object (``--objects``), into a scratch folder
(``--workdir``, default a temporary one). It records each stage's wall time and the validated
success of every planner under each condition (a success is a motion the independent validator
passed), and the CPU count and load average of the machine. ``--smoke``: TALOS at
``scale=smoke``, robot_setup (200 samples, its filter into the scratch folder) and poses, on
the smoke-scale mesh, grasps and placements (:func:`harness.smoke_data`; TALOS carries the
Robotiq 2F-85).
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import polars as pl
from harness import Bench, copy_data, parser, pipeline_run, smoke_data

ROBOTS = ["talos", "dualpanda", "pr2"]
STAGES = ["mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph", "queries"]


def run(args: list[str], work: Path) -> float:
    return pipeline_run(args, work / "processed", work / "reports")


def success_table(results: pl.DataFrame) -> pl.DataFrame:
    """Validated successes / tasks per planner and condition (not applicable rows left out)."""
    rows = results.filter(pl.col("failure").fill_null("") != "not_applicable")
    return (
        rows.group_by("planner", "condition")
        .agg(pl.col("success").sum().alias("ok"), pl.len().alias("n"))
        .sort("planner", "condition")
    )


def markdown(doc: dict) -> str:
    lines = [
        "# Published robots, as they come",
        "",
        "Written by `benchmarks/examples.py`: robot_setup, then mesh → queries at "
        f"`scale=default` on {', '.join(doc['objects'])}; each success is a motion the "
        "independent validator passed. Machine: "
        f"{doc['_machine']['cpus']} CPUs, load {doc['_machine']['load_avg']['start']} → "
        f"{doc['_machine']['load_avg']['end']}.",
        "",
        "| robot | object | planner | ir-gr | il-gl | ir-gl | il-gr | all |",
        "|---|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in doc["runs"]:
        for planner in ("auto", "dual", "single"):
            cells, ok, n = [], 0, 0
            for cond in ("ir-gr", "il-gl", "ir-gl", "il-gr"):
                c = r["success"].get(planner, {}).get(cond)
                cells.append(f"{c[0]}/{c[1]}" if c else "×")
                if c:
                    ok, n = ok + c[0], n + c[1]
            share = f"{ok}/{n} ({100 * ok / n:.0f} %)" if n else "×"
            head = f"| {r['robot']} | {r['object']} | {planner} | "
            lines.append(head + " | ".join(cells) + f" | {share} |")
    stages = [s for s in STAGES if s in doc["stages"]]
    lines += ["", "Wall time per stage (s):", "", "| robot | object | " + " | ".join(stages) + " |"]
    lines.append("|---|---|" + "---:|" * len(stages))
    for r in doc["runs"]:
        t = r["wall_s"]
        lines.append(
            f"| {r['robot']} | {r['object']} | " + " | ".join(str(t[s]) for s in stages) + " |"
        )
    lines += [
        "",
        "× : a single arm cannot serve a condition that starts with one arm and ends with the "
        "other.",
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--robots", nargs="+", default=ROBOTS)
    ap.add_argument("--objects", nargs="+", default=["ttube"])
    ap.add_argument("--stages", nargs="+", default=STAGES, choices=STAGES)
    ap.add_argument("--workdir", type=Path, default=None)
    ap.add_argument("extra", nargs="*", help="more Hydra overrides, e.g. scale.n_queries=5")
    args = ap.parse_args()
    work = args.workdir or Path(tempfile.mkdtemp(prefix="examples-"))
    setup = []  # robot_setup's overrides (and so every stage's)
    if args.smoke:
        args.robots, args.objects, args.stages = ["talos"], ["ttube"], ["poses"]
        args.extra = [*args.extra, "scale=smoke", "compute.n_jobs=1"]
        copy_data(smoke_data(), work / "processed", ("mesh", "grasps", "placements"))
    bench = Bench("examples", args)
    runs = []
    for robot in args.robots:
        if args.smoke:  # the committed filter stays as it is
            setup = [f"robot.disabled_pairs={work}/{robot}_disabled_pairs.txt"]
        fast = ["stage.n_samples=200"] if args.smoke else []  # the filter's samples
        setup_s = run(["stage=robot_setup", f"robot={robot}", *setup, *fast], work)
        for obj in args.objects:
            wall = {"robot_setup": setup_s}
            for stage in args.stages:
                cmd = [f"stage={stage}", f"robot={robot}", f"object={obj}", *setup, *args.extra]
                wall[stage] = run(cmd, work)
            runs.append({"robot": robot, "object": obj, "wall_s": wall, "success": {}})
            if "queries" in args.stages:
                runs[-1].update(outcomes(work, robot, obj))
            print(json.dumps(runs[-1]["success"]), flush=True)
    stages = ["robot_setup", *args.stages]
    doc = bench.write(
        {"objects": args.objects, "extra": args.extra, "stages": stages, "runs": runs}
    )
    md = bench.beside(".md")
    md.write_text(markdown(doc))
    print(f"wrote {md}")


def outcomes(work: Path, robot: str, obj: str) -> dict:
    """The validated successes per planner and condition, the failures and the smallest
    clearance of the queries stage's results."""
    res = pl.read_parquet(work / f"processed/queries/{robot}/{obj}/results.parquet")
    success: dict[str, dict[str, list[int]]] = {}
    for row in success_table(res).iter_rows(named=True):
        success.setdefault(row["planner"], {})[row["condition"]] = [row["ok"], row["n"]]
    failures = (
        res.filter(~pl.col("success") & (pl.col("failure") != "not_applicable"))
        .group_by("planner", "failure")
        .len()
        .sort("len", descending=True)
    )
    return {
        "success": success,
        "failures": [{"planner": p, "failure": f, "n": n} for p, f, n in failures.iter_rows()],
        "min_clearance_m": float(res["min_clearance_m"].min() or float("nan")),
    }


if __name__ == "__main__":
    main()
