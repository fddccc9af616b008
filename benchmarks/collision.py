"""Time batched full-robot collision checks -> ``reports/benchmarks/collision.json``.

Run: ``python benchmarks/collision.py [--n 50000] [--threads 2]``. A full-robot check is one
configuration of both arms, grippers mounted, against itself (minus disabled pairs), the table
and the other arm. Two batches per robot: ``near_home`` (home + N(0, 0.3 rad) noise: mostly
free, so every pair runs the broad and often the narrow phase: the slow case) and ``uniform``
(uniform in the joint limits: mostly colliding, early exit). ``checks_per_s`` is the slower.
Target (issue 4): >= 20,000 checks/s on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from tqdm import tqdm

from pipeline import io
from pipeline.config import CONF_DIR, register_configs
from pipeline.robots import load_robot
from pipeline.runner import to_config

ROOT = Path(__file__).resolve().parent.parent


def rate(robot, Q: np.ndarray) -> tuple[float, float, float]:
    """(checks per wall second, per CPU second, fraction ok)."""
    robot.check(Q[:100])
    c0, t0 = time.process_time(), time.perf_counter()
    status = robot.check(Q)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return len(Q) / wall, len(Q) / cpu, float((status == "ok").mean())


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=50_000)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    os.chdir(ROOT)
    register_configs()
    out: dict[str, dict] = {}
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        names = list(compose(config_name="config").dataset.robots)
        for name in tqdm(names, desc="collision", disable=None):
            cfg = to_config(compose(config_name="config", overrides=[f"robot={name}"]))
            assert cfg.robot is not None
            robot = load_robot(cfg.robot, cfg.gripper, n_threads=args.threads)
            lo = robot.model.model.lowerPositionLimit
            hi = robot.model.model.upperPositionLimit
            gen = np.random.default_rng(0)
            batches = {
                "near_home": np.clip(robot.q_home + gen.normal(0, 0.3, (args.n, robot.nq)), lo, hi),
                "uniform": gen.uniform(lo, hi, (args.n, robot.nq)),
            }
            row: dict = {"threads": args.threads, "n": args.n}
            for key, Q in batches.items():
                wall, cpu, free = rate(robot, Q)
                row[key] = {
                    "checks_per_s": round(wall),
                    "checks_per_cpu_s": round(cpu),
                    "fraction_ok": round(free, 4),
                }
            row["checks_per_s"] = min(row[k]["checks_per_s"] for k in batches)
            scene = robot.scene
            row["n_geometries"] = len(scene.info)
            row["n_pairs"] = sum(len(p) for p in scene._pair_sets.values())
            out[name] = row
            tqdm.write(
                f"{name:8s} {row['checks_per_s']:7d} checks/s "
                f"(near home {row['near_home']}, uniform {row['uniform']})"
            )
    io.write_json(ROOT / "reports/benchmarks/collision.json", out)
    print(json.dumps({r: v["checks_per_s"] for r, v in out.items()}))


if __name__ == "__main__":
    main()
