"""Time batched IK per robot and arm -> ``reports/benchmarks/ik.json``.

Run: ``python benchmarks/ik.py [--n 20000]``. Targets are FK of uniform random in-limit
configurations (reachable by construction), solved from the home seed on one core (the numba
kernel is single-threaded; the seed table lookup runs with one worker). The seed table is built
and the kernels compiled before timing. Targets (issue 4): >= 20,000 solves/s for nextage and
hrp2kai arms, >= 10,000 for hrp5p, success >= 99 % at 0.1 mm / 1e-3 rad. ``--smoke``: 200
targets per arm of nextage.
"""

from __future__ import annotations

import json
import os
import time

import numpy as np
from harness import ROOT, Bench, compose, parser
from tqdm import tqdm

from pipeline.inputs.robot import load_robot
from pipeline.robot.chain import pose_error

TARGET = {"nextage": 20_000, "hrp2kai": 20_000, "hrp5p": 10_000}


def errors(A: np.ndarray, B: np.ndarray) -> tuple[float, float]:
    """Largest position (m) and rotation (rad) error between pose batches (n, 4, 4)."""
    e = np.empty(6)
    pos = rot = 0.0
    for a, b in zip(A, B, strict=True):
        pose_error(a, b, e)
        pos, rot = max(pos, float(np.linalg.norm(e[:3]))), max(rot, float(np.linalg.norm(e[3:])))
    return pos, rot


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--n", type=int, default=20_000, help="targets per arm")
    ap.add_argument("--robots", nargs="+", help="default: the dataset's")
    args = ap.parse_args()
    if args.smoke:
        args.n, args.robots = 200, ["nextage"]
    bench = Bench("ik", args)
    os.chdir(ROOT)
    out: dict[str, dict[str, dict[str, float | int]]] = {}
    names = args.robots or list(compose().dataset.robots)
    jobs = [(r, a) for r in names for a in ("right", "left")]
    for name, arm in tqdm(jobs, desc="ik", disable=None):
        cfg = compose(f"robot={name}")
        assert cfg.robot is not None
        robot = load_robot(cfg.robot, cfg.gripper)
        a = robot.arm(arm)
        gen = np.random.default_rng(2024)  # independent of the seed table's draws
        targets = robot.fk(arm, gen.uniform(a.lower, a.upper, (args.n, a.dof)))
        t0 = time.perf_counter()
        robot.ik(arm, targets[:50])  # compile + build the seed table
        warm = time.perf_counter() - t0
        c0, t0 = time.process_time(), time.perf_counter()
        q, status = robot.ik(arm, targets)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        ok = status == "ok"
        pos, rot = errors(robot.fk(arm, q[ok]), targets[ok])
        row = {
            "solves_per_s": round(args.n / wall),
            "success_rate": round(float(ok.mean()), 5),
            "success": round(float(ok.mean()), 5),
            "solves_per_cpu_s": round(args.n / cpu),
            "n_targets": args.n,
            "dof": a.dof,
            "max_pos_err_m": pos,
            "max_rot_err_rad": rot,
            "warmup_s": round(warm, 3),
            "target_solves_per_s": TARGET.get(name, 0),
        }
        out.setdefault(name, {})[arm] = row
        tqdm.write(
            f"{name:8s} {arm:5s} {row['solves_per_s']:7d} solves/s  "
            f"success {row['success_rate']:.4f}  (target {TARGET.get(name)})"
        )
    bench.write(out)
    print(json.dumps({r: {a: v["solves_per_s"] for a, v in d.items()} for r, d in out.items()}))


if __name__ == "__main__":
    main()
