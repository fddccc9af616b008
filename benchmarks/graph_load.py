"""Loading a pair's search graphs (what ``queries`` and ``plan`` do first) -> graph_load.json.

Usage (writes ``reports/benchmarks/graph_load.json``)::

    python benchmarks/graph_load.py --pair nextage/workpiece --scale paper \\
        --processed data/paper --code /path/to/old/checkout . --repeat 2

Each run is a fresh process that imports the pipeline from one ``--code`` checkout (its
``PYTHONPATH``), rebuilds every planner's search graph from the ``graph`` stage's tables
(:func:`~pipeline.inputs.online.load_search_graphs`) and reports its wall and CPU seconds, its
peak RSS and a hash of every array of every graph; the checkouts alternate ``--repeat`` times in
the same invocation, so old and new code see the same machine, and equal hashes show that they
build the same graphs. A ``--code`` entry that is not a folder is a git ref, checked out as a
temporary worktree (:func:`harness.checkout`). ``--smoke``: the smoke-scale graph of nextage x
ttube (:func:`harness.smoke_data`), this checkout once.
"""

from __future__ import annotations

import contextlib
import json
import subprocess
import sys
from pathlib import Path

from harness import ROOT, Bench, checkout, code_env, commit, load, parser, smoke_data

# run with the checkout's pipeline on PYTHONPATH; the harness (this folder) only composes
CHILD = r"""
import dataclasses, hashlib, json, resource, sys, time
sys.path.insert(0, sys.argv[1])
import numpy as np
from harness import compose
from pipeline.inputs.online import load_search_graphs

cfg = compose(*sys.argv[2:])
t0, c0 = time.perf_counter(), time.process_time()
graphs = load_search_graphs(cfg)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
h = hashlib.sha256()

def feed(x):
    for f in dataclasses.fields(x):
        v = getattr(x, f.name)
        if dataclasses.is_dataclass(v):
            feed(v)
        elif isinstance(v, np.ndarray):
            h.update(f"{f.name} {v.dtype} {v.shape}".encode())
            h.update(np.ascontiguousarray(v).tobytes())
        else:
            h.update(f"{f.name} {v!r}".encode())

for name in sorted(graphs):
    h.update(name.encode())
    feed(graphs[name])
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
print(json.dumps({"wall_s": round(wall, 2), "cpu_s": round(cpu, 2), "peak_gb": round(peak, 2),
                  "hash": h.hexdigest()[:16]}))
"""


def run(code: Path, overrides: list[str]) -> dict[str, object]:
    here = str(Path(__file__).resolve().parent)
    out = subprocess.run(
        [sys.executable, "-c", CHILD, here, *overrides],
        cwd=code,
        env=code_env(code),
        check=True,
        capture_output=True,
        text=True,
    )
    got = json.loads(out.stdout.strip().splitlines()[-1])
    return {"code": str(code), "commit": commit(code), **got, "load": load()}


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--pair", default="nextage/workpiece", help="robot/object")
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--processed", default="data/paper", help="paths.processed of the graph")
    ap.add_argument("--code", nargs="+", default=[str(ROOT)], help="checkouts (or git refs)")
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    if args.smoke:
        args.pair, args.scale, args.repeat = "nextage/ttube", "smoke", 1
        args.processed = str(smoke_data())
    bench = Bench("graph_load", args)
    robot, obj = args.pair.split("/")
    processed = Path(args.processed).resolve()
    overrides = [
        "stage=queries",
        f"robot={robot}",
        f"object={obj}",
        f"scale={args.scale}",
        f"paths.processed={processed}",
        "progress=false",
    ]
    runs = []
    with contextlib.ExitStack() as stack:
        codes = [stack.enter_context(checkout(c)) for c in args.code]
        for _ in range(args.repeat):
            for code in codes:
                runs.append(run(code, overrides))
                print(json.dumps(runs[-1]), flush=True)
    bench.write(
        {
            "pair": args.pair,
            "scale": args.scale,
            "processed": str(processed),
            "runs": runs,
            "same_graphs": len({r["hash"] for r in runs}) == 1,
        }
    )


if __name__ == "__main__":
    main()
