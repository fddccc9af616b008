"""Online planning time per task on real pipeline data (graph + online IK/CD of G_i and G_g).

    python benchmarks/online.py [--pair nextage/ttube ...] [--scale paper]
        [--processed data/paper] [--tasks 100] [--out reports/benchmarks/online.json]

For every robot/object pair: load the graph and the online inputs as the ``plan`` stage does
(timed once as ``load_s``), draw ``--tasks`` random tasks exactly like the ``queries`` stage
(same seed and sampler: a feasible stable placement at a random position and yaw, initial then
goal), and time each task's online cost with the ``auto`` planner and no arm condition:
IK,CD(G_i) + IK,CD(G_g) + SG + search (``pipeline.online.search``), G_i and G_g in one
batched call (``partial_graphs``, its time shared out by rows) with the threads that
``compute.n_jobs`` gives one process (``online_threads``). Rejected samples (no feasible grasp)
are not timed. Merges ``{"<robot>/<object>": {"median_online_s": ...,
"median_search_s": ..., "tasks": ...}}`` into ``--out``. Wall seconds on this machine, one
process, tasks one after another. Targets (issue 6): median online <= 0.5 s and search <= 50 ms
at ``scale=paper`` on nextage x ttube; (issue 15) online <= 50 ms.

``profile_per_pose_s`` splits IK,CD of one pose (the timed G_i and G_g built once more in one
call, half of it) into the IK solver (``IKSolver.solve``), coal's batched collision calls
(``CollisionScene._run``) and the rest (numpy, the broad phase, Python), by wrapping those two
functions in this process only. ``--smoke``: 3 tasks on the smoke-scale outputs
(:func:`harness.smoke_data`).
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
from harness import Bench, compose, load, machine, parser, smoke_data

from pipeline.inputs.online import load_online
from pipeline.inputs.robot import online_threads
from pipeline.online.search import search_task as solve
from pipeline.online.tasks import sample_feasible
from pipeline.regrasp.task_graphs import partial_graphs
from pipeline.seeds import rng


@contextmanager
def _timing(spent: dict[str, float]) -> Iterator[None]:
    """Add the time spent in the IK solver and in coal's batch calls to ``spent``."""
    from pipeline.robot.collision import CollisionScene
    from pipeline.robot.ik import IKSolver

    originals = {"ik": (IKSolver, "solve"), "coal": (CollisionScene, "_run")}
    saved = {k: getattr(cls, name) for k, (cls, name) in originals.items()}

    def wrap(key: str, fn: Any) -> Any:
        def timed(*a: Any, **kw: Any) -> Any:
            t = time.perf_counter()
            try:
                return fn(*a, **kw)
            finally:
                spent[key] += time.perf_counter() - t

        return timed

    for k, (cls, name) in originals.items():
        setattr(cls, name, wrap(k, saved[k]))
    try:
        yield
    finally:
        for k, (cls, name) in originals.items():
            setattr(cls, name, saved[k])


def measure(robot: str, obj: str, scale: str, processed: str, n_tasks: int) -> dict[str, Any]:
    cfg = compose(
        "stage=queries",
        f"robot={robot}",
        f"object={obj}",
        f"scale={scale}",
        f"paths.processed={processed}",
        "progress=false",
    )
    t0 = time.perf_counter()
    inputs = load_online(cfg)
    load_s = time.perf_counter() - t0
    gen = rng(cfg, "queries", robot, obj)
    margin, tries = cfg.poses.table_margin_m, cfg.queries.max_tries
    rows: dict[str, list[float]] = {}
    n_success, n_regrasp, n_handover = 0, [], []
    spent = {"ik": 0.0, "coal": 0.0, "ikcd": 0.0}
    for _ in range(n_tasks):
        si, _ = sample_feasible(gen, inputs, margin, tries)
        sg, _ = sample_feasible(gen, inputs, margin, tries)
        poses = [si.pose, sg.pose]  # what the planner is given (as the queries stage does)
        gi, gg = partial_graphs(inputs.robot, inputs.obj, poses, inputs.params)
        t = time.perf_counter()
        with _timing(spent):  # the timed partial graphs again, split by phase
            partial_graphs(inputs.robot, inputs.obj, poses, inputs.params)
        spent["ikcd"] += time.perf_counter() - t
        tp = solve(inputs.graphs, gi, gg, "auto", None)
        for k, v in {**tp.timings, "n_init_grips": len(gi), "n_goal_grips": len(gg)}.items():
            rows.setdefault(k, []).append(float(v))
        if tp.success:
            n_success += 1
            n_regrasp.append(tp.result.n_regrasp)
            n_handover.append(tp.result.n_handover)
    online = np.asarray(rows["online_s"])
    auto = inputs.graphs["auto"]
    profile = {k: v / (2 * max(n_tasks, 1)) for k, v in spent.items()}
    profile["other"] = profile["ikcd"] - profile["ik"] - profile["coal"]
    return {
        "profile_per_pose_s": profile,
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
        "threads": online_threads(cfg.compute),
        "scale": scale,
        "processed": processed,
        "graph": auto.graph.stats(),
        "search_graph": {"nodes": auto.n_nodes, "arcs": auto.n_arcs},
        "n_grasps": auto.graph.n_grasps,
    }


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--pair", action="append", help="robot/object (repeatable)")
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--processed", default="data/paper")
    ap.add_argument("--tasks", type=int, default=100)
    args = ap.parse_args()
    if args.smoke:
        args.pair, args.scale, args.tasks = ["nextage/ttube"], "smoke", 3
        args.processed = str(smoke_data())
    bench = Bench("online", args)
    out: dict[str, Any] = {}
    for pair in args.pair or ["nextage/ttube"]:
        robot, obj = pair.split("/")
        start = load()
        out[pair] = measure(robot, obj, args.scale, args.processed, args.tasks)
        out[pair]["machine"] = {"numpy": np.__version__, **machine(start)}
        print(pair, json.dumps(out[pair], indent=2))
    bench.write(out, merge=True)


if __name__ == "__main__":
    main()
