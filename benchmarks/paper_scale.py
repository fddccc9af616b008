"""The paper-scale experiment, end to end -> reports/benchmarks/paper_scale.json.

``python benchmarks/paper_scale.py`` runs every stage at ``scale=paper`` for the three robots x
five objects, as the README's loop does (``python -m pipeline stage=<s> scale=paper
paths.processed=data/paper paths.reports=reports/paper``), and records the wall time of each
stage and the total. ``--stages ikcd handover`` runs a subset; the timings of stages run earlier
are kept in the JSON, so the experiment can be run in parts. The per-pair times come from the
stages' own timing files (``reports/paper/timings``). A subset of the dataset goes to its own JSON:
``--out reports/benchmarks/paper_scale_ttube.json object=ttube`` (the overrides are recorded).
``--smoke``: the placements stage of ttube at ``scale=smoke`` on the smoke-scale mesh, into a
temporary folder.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from harness import ROOT, Bench, copy_data, load, parser, pipeline_run, smoke_data

STAGES = ["mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph", "queries", "report"]


def run_stage(name: str, scale: str, processed: str, reports: str, extra: list[str]) -> float:
    return pipeline_run([f"stage={name}", f"scale={scale}", *extra], processed, reports)


def per_pair(reports: Path, name: str) -> dict[str, float]:
    """Wall time per robot/object (or gripper/object) from the stage's timing files."""
    root = reports / "timings" / name
    out: dict[str, float] = {}
    for f in sorted(root.rglob("*.json")) if root.exists() else []:
        key = f.relative_to(root).with_suffix("").as_posix()
        out[key] = json.loads(f.read_text()).get("wall_s")
    return out


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--stages", nargs="+", default=STAGES, choices=STAGES)
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--processed", default="data/paper")
    ap.add_argument("--reports", default="reports/paper")
    ap.add_argument("extra", nargs="*", help="more Hydra overrides, e.g. compute.n_jobs=2")
    args = ap.parse_args()
    if args.smoke:
        tmp = Path(tempfile.mkdtemp(prefix="paper-scale-"))
        args.stages, args.scale, args.extra = ["placements"], "smoke", ["object=ttube"]
        args.processed, args.reports = str(tmp / "processed"), str(tmp / "reports")
        copy_data(smoke_data(), tmp / "processed", ("mesh",))
    bench = Bench("paper_scale", args)
    result = bench.previous()  # the JSON is kept across parts
    result.setdefault("stages", {})
    result["overrides"] = args.extra
    reports = Path(args.reports) if Path(args.reports).is_absolute() else ROOT / args.reports
    for name in args.stages:
        start = load()
        wall = run_stage(name, args.scale, args.processed, args.reports, args.extra)
        result["stages"][name] = {
            "wall_s": wall,
            "per_pair_s": per_pair(reports, name),
            "load_avg": {"start": start, "end": load()},
            "overrides": args.extra,  # a part run with other overrides (e.g. scale.n_queries)
        }
        result["total_s"] = round(sum(s["wall_s"] for s in result["stages"].values()), 3)
        result["complete"] = all(s in result["stages"] for s in STAGES)
        bench.write(result)
        print(f"{name}: {wall:.1f} s (total so far {result['total_s']:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
