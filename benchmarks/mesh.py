"""Time the ``mesh`` stage on the five objects -> ``reports/benchmarks/mesh.json``.

Run: ``python benchmarks/mesh.py``. Target (issue 2): all five objects <= 60 s on 2 cores.
``--smoke``: the drill only (about a second).
"""

from __future__ import annotations

import time

from harness import ROOT, Bench, compose, parser

from pipeline import io
from pipeline.stages import mesh


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--objects", nargs="+", help="default: the dataset's")
    args = ap.parse_args()
    if args.smoke:
        args.objects = ["drill"]
    bench = Bench("mesh", args)
    results: dict[str, dict[str, float | int]] = {}
    for name in args.objects or list(compose().dataset.objects):
        cfg = compose(f"object={name}")
        raw = io.load_mesh_file(ROOT / cfg.object.path)
        t0 = time.perf_counter()
        result = mesh.compute(raw, cfg.object, cfg.mesh, cfg.seed, cfg.object.path)
        dt = time.perf_counter() - t0
        row = result.objects.row(0, named=True)
        results[name] = {"seconds": round(dt, 3), "n_parts": row["n_parts"]}
        print(f"{name:10s} {dt:6.2f} s  {row['n_parts']:3d} parts")
    total = round(sum(r["seconds"] for r in results.values()), 3)
    print(f"total      {total:6.2f} s (target <= 60 s)")
    bench.write({"objects": results, "total_s": total, "target_total_s": 60})


if __name__ == "__main__":
    main()
