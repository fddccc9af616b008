"""Time the ``grasps`` and ``placements`` computations -> ``reports/benchmarks/grasps.json``.

Run (after the mesh stage): ``python benchmarks/grasps.py [scale=paper ...]``. Targets
(issue 3): >= 200 distinct force-closure grasps on ttube with robotiq85; grasps <= 10 s per
object and gripper; placements <= 1 s per object. Times exclude reading the mesh outputs;
every grasp is also re-checked for force closure.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from machine import machine

from pipeline import io
from pipeline.config import CONF_DIR, register_configs
from pipeline.geometry.grasps import force_closure
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.robot.gripper import Gripper
from pipeline.runner import to_config
from pipeline.seeds import rng
from pipeline.stages import grasps, placements

ROOT = Path(__file__).resolve().parent.parent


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


def main(overrides: list[str]) -> None:
    register_configs()
    out: dict[str, dict] = {"grasps": {}, "placements": {}}
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        base = compose(config_name="config", overrides=overrides)
        objects, grippers = list(base.dataset.objects), list(base.dataset.grippers)
        for name in objects:
            cfg = to_config(compose(config_name="config", overrides=[*overrides, f"object={name}"]))
            data = load_mesh_outputs(cfg, name)
            t0 = time.perf_counter()
            pl_result = placements.compute(data.mesh, data.com_m, cfg.placements, name)
            dt = time.perf_counter() - t0
            out["placements"][name] = {
                "seconds": round(dt, 4),
                "n_placements": len(pl_result.placements),
            }
            print(f"placements {name:10s} {dt:6.3f} s {len(pl_result.placements):3d} placements")
            for gname in grippers:
                gcfg = to_config(
                    compose(
                        config_name="config",
                        overrides=[*overrides, f"object={name}", f"gripper={gname}"],
                    )
                )
                row = bench_grasps(gcfg, data)
                out["grasps"].setdefault(gname, {})[name] = row
                print(
                    f"grasps {gname:10s} {name:10s} {row['seconds']:6.2f} s "
                    f"{row['n_grasps']:5d} grasps ({row['n_contact_pairs']} contact pairs)"
                )
        scale = base.scale.name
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
    out["config"] = {"scale": scale, "overrides": overrides}
    out["machine"] = machine()
    io.write_json(ROOT / "reports/benchmarks/grasps.json", out)
    print(json.dumps(out["targets"]))


if __name__ == "__main__":
    main(sys.argv[1:])
