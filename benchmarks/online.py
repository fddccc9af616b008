"""Online planning time per task on real pipeline data (graph + online IK/CD of G_i and G_g).

    python benchmarks/online.py [--pair nextage/ttube ...] [--scale paper]
        [--processed data/paper] [--tasks 100] [--out reports/benchmarks/online.json]

For every robot/object pair: load the graph and the online inputs as the ``plan`` stage does
(timed once as ``load_s``), draw ``--tasks`` random tasks exactly like the ``queries`` stage
(same seed and sampler: a feasible stable placement at a random position and yaw, initial then
goal), and time each task's online cost with the ``auto`` planner and no arm condition:
IK,CD(G_i) + IK,CD(G_g) + SG + search (``pipeline.regrasp.partial``). Rejected samples (no
feasible grasp) are not timed. Merges ``{"<robot>/<object>": {"median_online_s": ...,
"median_search_s": ..., "tasks": ...}}`` into ``--out``. Wall seconds on this machine, one
process, tasks one after another. Targets (issue 6): median online <= 0.5 s and search <= 50 ms
at ``scale=paper`` on nextage x ttube.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path
from typing import Any

import numpy as np
from hydra import compose, initialize_config_dir
from machine import machine

from pipeline.common import rng
from pipeline.config import CONF_DIR, register_configs
from pipeline.inputs.online import load_online
from pipeline.regrasp.partial import solve
from pipeline.runner import to_config
from pipeline.stages.queries import sample_feasible

ROOT = Path(__file__).resolve().parent.parent


def measure(robot: str, obj: str, scale: str, processed: str, n_tasks: int) -> dict[str, Any]:
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        overrides = [
            "stage=queries",
            f"robot={robot}",
            f"object={obj}",
            f"scale={scale}",
            f"paths.processed={processed}",
            "progress=false",
        ]
        cfg = to_config(compose(config_name="config", overrides=overrides))
    t0 = time.perf_counter()
    inputs = load_online(cfg)
    load_s = time.perf_counter() - t0
    gen = rng(cfg, "queries", robot, obj)
    margin, tries = cfg.poses.table_margin_m, cfg.queries.max_tries
    rows: dict[str, list[float]] = {}
    n_success, n_regrasp, n_handover = 0, [], []
    for _ in range(n_tasks):
        gi, _ = sample_feasible(gen, inputs, margin, tries)
        gg, _ = sample_feasible(gen, inputs, margin, tries)
        tp = solve(inputs.graphs, gi, gg, "auto", None)
        for k, v in {**tp.timings, "n_init_grips": len(gi), "n_goal_grips": len(gg)}.items():
            rows.setdefault(k, []).append(float(v))
        if tp.success:
            n_success += 1
            n_regrasp.append(tp.result.n_regrasp)
            n_handover.append(tp.result.n_handover)
    online = np.asarray(rows["online_s"])
    auto = inputs.graphs["auto"]
    return {
        "median_online_s": float(np.median(online)),
        "median_search_s": float(np.median(rows["search_s"])),
        "tasks": n_tasks,
        "p90_online_s": float(np.percentile(online, 90)),
        "max_online_s": float(online.max()),
        **{f"median_{k}": float(np.median(v)) for k, v in rows.items() if k != "online_s"},
        "success_rate": n_success / max(n_tasks, 1),
        "mean_regrasp": float(np.mean(n_regrasp)) if n_regrasp else 0.0,
        "mean_handover": float(np.mean(n_handover)) if n_handover else 0.0,
        "load_s": load_s,
        "scale": scale,
        "processed": processed,
        "graph": auto.graph.stats(),
        "search_graph": {"nodes": auto.n_nodes, "arcs": auto.n_arcs},
        "n_grasps": auto.graph.n_grasps,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pair", action="append", help="robot/object (repeatable)")
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--processed", default="data/paper")
    ap.add_argument("--tasks", type=int, default=100)
    ap.add_argument("--out", type=Path, default=ROOT / "reports/benchmarks/online.json")
    args = ap.parse_args()
    register_configs()
    out: dict[str, Any] = json.loads(args.out.read_text()) if args.out.is_file() else {}
    for pair in args.pair or ["nextage/ttube"]:
        robot, obj = pair.split("/")
        out[pair] = measure(robot, obj, args.scale, args.processed, args.tasks)
        out[pair]["machine"] = {
            "python": platform.python_version(),
            "numpy": np.__version__,
            **machine(),
        }
        print(pair, json.dumps(out[pair], indent=2))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=2, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
