"""Time the ``grasps`` and ``placements`` computations -> ``reports/benchmarks/grasps.json``.

Run (after the mesh stage): ``python benchmarks/grasps.py [scale=paper ...]``. Targets
(issue 3): >= 200 distinct force-closure grasps on ttube with robotiq85; grasps <= 10 s per
object and gripper; placements <= 1 s per object. Times exclude reading the mesh outputs;
every grasp is also re-checked for force closure. ``--processed`` names the mesh outputs
(default ``data/processed``). ``--smoke``: ttube x robotiq85 at ``scale=smoke``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from harness import ROOT, Bench, compose, parser, smoke_data

from pipeline.geometry.grasps import force_closure
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.robot.gripper import Gripper
from pipeline.seeds import rng
from pipeline.stages import grasps, placements


def bench_grasps(cfg, data) -> dict[str, float | int]:
    assert cfg.object is not None and cfg.gripper is not None
    params = grasps.grasp_params(cfg.grasps, cfg.scale, cfg.object.mu, cfg.object.name)
    gripper = Gripper.from_config(cfg.gripper)
    generator = rng(cfg, "grasps", cfg.gripper.name, cfg.object.name)
    t0 = time.perf_counter()
    result = grasps.compute(data.mesh, data.parts, data.com_m, gripper, params, generator)
    dt = time.perf_counter() - t0
    gs = result.grasps
    ok, _ = force_closure(gs.contact_a, gs.contact_b, gs.normal_a, gs.normal_b, params.mu)
    pairs = np.unique(np.round(np.hstack([gs.contact_a, gs.contact_b]), 6), axis=0)
    return {
        "seconds": round(dt, 3),
        "n_grasps": len(gs),
        "n_grasps_rechecked_force_closure": int(ok.sum()),
        "n_contact_pairs": len(pairs),
        "mean_quality": round(float(gs.quality.mean()), 4) if len(gs) else 0.0,
        "funnel": {k: v for k, v in gs.stats.items() if k.startswith("n_")},
    }


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--processed", type=Path, default=ROOT / "data/processed")
    ap.add_argument("--objects", nargs="+", help="default: the dataset's")
    ap.add_argument("--grippers", nargs="+", help="default: the dataset's")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. scale=paper")
    args = ap.parse_args()
    if args.smoke:
        args.processed = smoke_data(("mesh",))
        args.objects, args.grippers, args.overrides = ["ttube"], ["robotiq85"], ["scale=smoke"]
    bench = Bench("grasps", args)
    overrides = [*args.overrides, f"paths.processed={args.processed}"]
    out: dict[str, dict] = {"grasps": {}, "placements": {}}
    base = compose(*overrides)
    objects = args.objects or list(base.dataset.objects)
    for name in objects:
        cfg = compose(*overrides, f"object={name}")
        data = load_mesh_outputs(cfg, name)
        t0 = time.perf_counter()
        pl_result = placements.compute(data.mesh, data.com_m, cfg.placements, name)
        dt = time.perf_counter() - t0
        out["placements"][name] = {
            "seconds": round(dt, 4),
            "n_placements": len(pl_result.placements),
        }
        print(f"placements {name:10s} {dt:6.3f} s {len(pl_result.placements):3d} placements")
        for gname in args.grippers or list(base.dataset.grippers):
            row = bench_grasps(compose(*overrides, f"object={name}", f"gripper={gname}"), data)
            out["grasps"].setdefault(gname, {})[name] = row
            print(
                f"grasps {gname:10s} {name:10s} {row['seconds']:6.2f} s "
                f"{row['n_grasps']:5d} grasps ({row['n_contact_pairs']} contact pairs)"
            )
    ttube = out["grasps"].get("robotiq85", {}).get("ttube", {})
    out["targets"] = {
        "ttube_robotiq85_min_grasps": 200,
        "ttube_robotiq85_grasps": ttube.get("n_grasps_rechecked_force_closure"),
        "ttube_robotiq85_contact_pairs": ttube.get("n_contact_pairs"),
        "grasps_max_s": 10.0,
        "grasps_worst_s": max(r["seconds"] for g in out["grasps"].values() for r in g.values()),
        "placements_max_s": 1.0,
        "placements_worst_s": max(r["seconds"] for r in out["placements"].values()),
    }
    out["config"] = {"scale": base.scale.name, "overrides": args.overrides}
    bench.write(out)


if __name__ == "__main__":
    main()
