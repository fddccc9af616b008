"""Which sampled tasks put the object against the robot at rest -> rest_contact.json.

    python benchmarks/rest_contact.py [--processed DIR] [--out FILE] [scale=paper robot=...]

writes reports/benchmarks/rest_contact.json (or --out).

Every plan starts and ends with the robot at rest (home), so a task whose object, at its initial
or goal pose, touches the robot there cannot be planned: Alg. 1 blacklisted segment after segment
until the replan cap (nextage x drill at paper scale, tasks 3, 18 and 29). The ``queries``
stage's sampler now rejects such a draw (:func:`pipeline.stages.queries.sample_feasible`).

For every robot x object of the dataset whose ``mesh``, ``placements``, ``grasps`` and ``poses``
stages have run (``--processed``), this draws every condition's ``scale.n_queries`` tasks twice from
the stage's own random streams: with the sampler before the change (accept a pose as soon as the
condition's arm has a feasible grasp there; written out below, as it was) and with the stage's
sampler. It records how many of the old sampler's tasks touch the robot at rest and whether the
two task lists are equal: where they are, the change leaves that pair's ``queries`` outputs as
they were (the checks draw nothing, so the streams agree until a draw is rejected).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from hydra import compose, initialize_config_dir
from machine import load, machine

from pipeline.config import CONF_DIR, register_configs
from pipeline.feasibility.grips import rest_status
from pipeline.inputs.online import OnlineInputs, load_task_inputs, table_bounds
from pipeline.regrasp.partial import PartialGraph, partial_graph
from pipeline.regrasp.search import CONDITIONS
from pipeline.runner import to_config
from pipeline.seeds import rng
from pipeline.stages.queries import sample_feasible, sample_pose

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "reports/benchmarks/rest_contact.json"


def old_sample(gen, inputs: OnlineInputs, margin: float, max_tries: int, arms) -> PartialGraph:  # noqa: ANN001
    """The sampler before the rest check (commit 9f2db13)."""
    lo, hi = table_bounds(inputs.table, margin)
    for _ in range(max_tries):
        pose = sample_pose(gen, inputs.obj.n_placements, lo, hi)
        g = partial_graph(inputs.robot, inputs.obj, pose, inputs.params)
        if any(g.count(a) for a in arms):
            return g
    return g


def measure(cfg) -> dict:  # noqa: ANN001
    assert cfg.robot is not None and cfg.object is not None
    inputs = load_task_inputs(cfg)
    margin, tries, n = cfg.poses.table_margin_m, cfg.queries.max_tries, cfg.scale.n_queries
    out: dict = {"tasks": 0, "touching_at_rest": [], "changed_conditions": []}
    t0 = time.perf_counter()
    for cond in cfg.queries.conditions:
        start, goal_arms = CONDITIONS[cond]
        streams = [rng(cfg, "queries", cfg.robot.name, cfg.object.name, cond) for _ in range(2)]
        old, new = [], []
        for j in range(n):
            gi = old_sample(streams[0], inputs, margin, tries, start)
            gg = old_sample(streams[0], inputs, margin, tries, goal_arms)
            at_rest = rest_status(inputs.robot, inputs.obj.name, [gi.world_T_obj, gg.world_T_obj])
            if (at_rest != "ok").any():
                out["touching_at_rest"].append(
                    {"condition": cond, "task": j, "at_rest": list(at_rest)}
                )
            old.append((gi.pose, gg.pose))
            new.append(
                tuple(
                    sample_feasible(streams[1], inputs, margin, tries, a)[0].pose
                    for a in (start, goal_arms)
                )
            )
        out["tasks"] += n
        if old != new:
            out["changed_conditions"].append(cond)
    out["seconds"] = round(time.perf_counter() - t0, 1)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processed", default="data/processed")
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("overrides", nargs="*")
    args = ap.parse_args()
    register_configs()
    start = load()
    results = {}
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        top = compose(config_name="config", overrides=args.overrides)
        robots = [top.robot.name] if top.get("robot") else top.dataset.robots
        objects = [top.object.name] if top.get("object") else top.dataset.objects
        for robot in robots:
            for obj in objects:
                over = [f"robot={robot}", f"object={obj}", f"paths.processed={args.processed}"]
                cfg = to_config(compose(config_name="config", overrides=[*args.overrides, *over]))
                assert cfg.gripper is not None
                need = [
                    Path(args.processed) / "grasps" / cfg.gripper.name / obj,
                    Path(args.processed) / "placements" / obj,
                    Path(args.processed) / "poses" / robot / obj,
                ]
                if not all(p.exists() for p in need):
                    continue
                results[f"{robot}/{obj}"] = r = measure(cfg)
                print(f"{robot}/{obj}: {json.dumps(r)}", flush=True)
    doc = {
        "overrides": args.overrides,
        "processed": args.processed,
        "machine": machine(start),
        "pairs_with_a_touching_task": sorted(
            k for k, r in results.items() if r["touching_at_rest"]
        ),
        "pairs": results,
    }
    Path(args.out).write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
