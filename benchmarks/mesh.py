"""Time the ``mesh`` stage on the five objects and a tool-like test mesh ->
``reports/benchmarks/mesh.json``: per object the seconds, the convex parts, how far they overfill
the object (``hull_error``, mm), the coacd threshold that met ``mesh.coacd_max_hull_error_m`` and
the coacd runs it took.

Run: ``python benchmarks/mesh.py``. Target (issue 2): all five objects <= 60 s on 2 cores.
The tool (``tests/data/objects/tool_drill.stl``: a pistol-grip drill of five overlapping bodies,
as authors export one) is timed beside them but not counted in the total.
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
    names = args.objects or list(compose().dataset.objects)
    tool = "tests/data/objects/tool_drill.stl"
    runs = [(n, compose(f"object={n}")) for n in names]
    if not args.smoke:
        over = ("object=custom", f"object.path={tool}", "object.name=tool_drill")
        runs.append(("tool_drill", compose(*over)))
    for name, cfg in runs:
        raw = io.load_mesh_file(ROOT / cfg.object.path)
        t0 = time.perf_counter()
        result = mesh.compute(raw, cfg.object, cfg.mesh, cfg.seed, str(cfg.object.path))
        dt = time.perf_counter() - t0
        row = result.objects.row(0, named=True)
        found = result.decomposition
        results[name] = {
            "seconds": round(dt, 3),
            "n_parts": row["n_parts"],
            "hull_error_mm": round(found.hull_error_m * 1e3, 2),
            "coacd_threshold": found.threshold,
            "coacd_runs": found.tries,
            "extent_mm": round(max(row["extents_m"]) * 1e3, 1),
        }
        print(
            f"{name:10s} {dt:6.2f} s  {row['n_parts']:3d} parts  overfill "
            f"{found.hull_error_m * 1e3:5.2f} mm  threshold {found.threshold:.3g} "
            f"({found.tries} coacd runs)"
        )
    total = round(sum(r["seconds"] for n, r in results.items() if n in names), 3)
    print(f"total      {total:6.2f} s for the {len(names)} objects (target <= 60 s)")
    bench.write(
        {
            "objects": results,
            "total_s": total,
            "target_total_s": 60,
            "max_hull_error_mm": compose().mesh.coacd_max_hull_error_m * 1e3,
        }
    )


if __name__ == "__main__":
    main()
