"""The paper-scale experiment, end to end -> reports/benchmarks/paper_scale.json.

``python benchmarks/paper_scale.py`` runs every stage at ``scale=paper`` for the three robots x
five objects, as the README's loop does (``python -m pipeline stage=<s> scale=paper
paths.processed=data/paper paths.reports=reports/paper``), and records the wall time of each
stage and the total. ``--stages ikcd handover`` runs a subset; the timings of stages run earlier
are kept in the JSON, so the experiment can be run in parts. The per-pair times come from the
stages' own timing files (``reports/paper/timings``). A subset of the dataset goes to its own JSON:
``--out reports/benchmarks/paper_scale_ttube.json object=ttube`` (the overrides are recorded).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from machine import load, machine, pipeline_run

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "reports/benchmarks/paper_scale.json"
STAGES = ["mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph", "queries", "report"]


def run_stage(name: str, processed: str, reports: str, extra: list[str]) -> float:
    return pipeline_run([f"stage={name}", "scale=paper", *extra], processed, reports)


def per_pair(reports: Path, name: str) -> dict[str, float]:
    """Wall time per robot/object (or gripper/object) from the stage's timing files."""
    root = reports / "timings" / name
    out: dict[str, float] = {}
    for f in sorted(root.rglob("*.json")) if root.exists() else []:
        key = f.relative_to(root).with_suffix("").as_posix()
        out[key] = json.loads(f.read_text()).get("wall_s")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stages", nargs="+", default=STAGES, choices=STAGES)
    ap.add_argument("--processed", default="data/paper")
    ap.add_argument("--reports", default="reports/paper")
    ap.add_argument("--out", type=Path, default=OUT, help="the JSON (kept across parts)")
    ap.add_argument("extra", nargs="*", help="more Hydra overrides, e.g. compute.n_jobs=2")
    args = ap.parse_args()

    out = args.out if args.out.is_absolute() else ROOT / args.out
    result = json.loads(out.read_text()) if out.exists() else {}
    result.setdefault("stages", {})
    result["overrides"] = args.extra
    start = load()
    for name in args.stages:
        wall = run_stage(name, args.processed, args.reports, args.extra)
        result["machine"] = machine(start)
        result["stages"][name] = {
            "wall_s": wall,
            "per_pair_s": per_pair(ROOT / args.reports, name),
            "load_avg_end": load(),
            "overrides": args.extra,  # a part run with other overrides (e.g. scale.n_queries)
        }
        result["total_s"] = round(sum(s["wall_s"] for s in result["stages"].values()), 3)
        result["complete"] = all(s in result["stages"] for s in STAGES)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
        print(f"{name}: {wall:.1f} s (total so far {result['total_s']:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
