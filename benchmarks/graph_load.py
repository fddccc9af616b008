"""Loading a pair's search graphs (what ``queries`` and ``plan`` do first) -> graph_load.json.

Usage (writes ``reports/benchmarks/graph_load.json``)::

    python benchmarks/graph_load.py --pair nextage/workpiece --scale paper \\
        --processed data/paper --code /path/to/old/checkout . --repeat 2

Each run is a fresh process that imports the pipeline from one ``--code`` checkout (its
``PYTHONPATH``), rebuilds every planner's search graph from the ``graph`` stage's tables
(:func:`~pipeline.inputs.online.load_search_graphs`) and reports its wall and CPU seconds, its
peak RSS and a hash of every array of every graph; the checkouts alternate ``--repeat`` times in
the same invocation, so old and new code see the same machine, and equal hashes show that they
build the same graphs.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from machine import load, machine

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import dataclasses, hashlib, json, resource, sys, time
import numpy as np
from hydra import compose, initialize_config_dir
from pipeline.config import CONF_DIR, register_configs
from pipeline.inputs.online import load_search_graphs
from pipeline.runner import to_config

register_configs()
with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
    cfg = to_config(compose(config_name="config", overrides=sys.argv[1:]))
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
    env = {**os.environ, "PYTHONPATH": str(code)}
    out = subprocess.run(
        [sys.executable, "-c", CHILD, *overrides],
        cwd=code,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    rev = ["git", "-C", str(code), "describe", "--always", "--dirty"]
    commit = subprocess.run(rev, capture_output=True, text=True).stdout.strip()
    got = json.loads(out.stdout.strip().splitlines()[-1])
    return {"code": str(code), "commit": commit, **got, "load": load()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pair", default="nextage/workpiece", help="robot/object")
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--processed", default="data/paper", help="paths.processed of the graph")
    ap.add_argument("--code", nargs="+", type=Path, default=[ROOT], help="checkouts to compare")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "reports/benchmarks/graph_load.json")
    args = ap.parse_args()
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
    start = load()
    runs = []
    for _ in range(args.repeat):
        for code in args.code:
            runs.append(run(code.resolve(), overrides))
            print(json.dumps(runs[-1]), flush=True)
    result = {
        "pair": args.pair,
        "scale": args.scale,
        "processed": str(processed),
        "runs": runs,
        "same_graphs": len({r["hash"] for r in runs}) == 1,
        "machine": machine(start),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
