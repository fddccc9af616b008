"""Time the ``mesh`` stage on the five objects -> ``reports/benchmarks/mesh.json``.

Run: ``python benchmarks/mesh.py``. Target (issue 2): all five objects <= 60 s on 2 cores.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from hydra import compose, initialize_config_dir
from machine import machine

from pipeline import io
from pipeline.config import CONF_DIR, register_configs
from pipeline.runner import to_config
from pipeline.stages import mesh

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    register_configs()
    results: dict[str, dict[str, float | int]] = {}
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        names = list(compose(config_name="config").dataset.objects)
        for name in names:
            cfg = to_config(compose(config_name="config", overrides=[f"object={name}"]))
            raw = io.load_mesh_file(ROOT / cfg.object.path)
            t0 = time.perf_counter()
            result = mesh.compute(raw, cfg.object, cfg.mesh, cfg.seed, cfg.object.path)
            dt = time.perf_counter() - t0
            row = result.objects.row(0, named=True)
            results[name] = {"seconds": round(dt, 3), "n_parts": row["n_parts"]}
            print(f"{name:10s} {dt:6.2f} s  {row['n_parts']:3d} parts")
    total = round(sum(r["seconds"] for r in results.values()), 3)
    print(f"total      {total:6.2f} s (target <= 60 s)")
    out = {
        "objects": results,
        "total_s": total,
        "target_total_s": 60,
        "machine": machine(),
    }
    io.write_json(ROOT / "reports/benchmarks/mesh.json", out)
    print(json.dumps(out["objects"]))


if __name__ == "__main__":
    main()
