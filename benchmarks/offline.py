"""Offline feasibility cost of poses, ikcd and handover -> reports/benchmarks/offline.json.

``python benchmarks/offline.py`` measures ``scale=paper`` for the three robots x ``ttube`` (the
paper's Table I: IK,CD(G_x) + IK,CD(G_o) took 3,200 s on nextage). ``--scale default --all``
measures the default scale for every robot x object pair. Each stage runs as a user runs it
(``python -m pipeline ...``, all cores) into a scratch folder; mesh, grasps and placements are
computed there first and not counted. ``--keep DIR`` builds into ``DIR`` instead and keeps it, so
that ``online.py --processed DIR/processed`` (after the ``graph`` stage) measures the same data.
``--before DIR`` also measures the code of another checkout (``git worktree add DIR <commit>``)
right before each pair, in its own scratch folder, as ``<pair> [before <label>]``: old and new
code in one run on one machine state (``--before REF``: a git ref, checked out as a temporary
worktree). ``--label`` names the current code's entries the same way. ``--smoke``: nextage x
ttube at ``scale=smoke`` from the smoke-scale mesh, grasps and placements.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

import polars as pl
from harness import (
    ROOT,
    Bench,
    add_before,
    checkout,
    code_env,
    commit,
    compose,
    copy_data,
    load,
    machine,
    parser,
    smoke_data,
)


def gripper_of(robot: str) -> str:
    """The gripper the robot's config composes (conf/robot/<robot>.yaml defaults)."""
    return str(compose(f"robot={robot}").gripper.name)


def stage(name: str, tmp: Path, *args: str, src: Path = ROOT) -> dict:
    cmd = [
        sys.executable,
        "-m",
        "pipeline",
        f"stage={name}",
        *args,
        f"paths.processed={tmp}/processed",
        f"paths.reports={tmp}/reports",
        "progress=false",
    ]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, cwd=src, check=True, stdout=subprocess.DEVNULL, env=code_env(src))
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    key = [a.split("=", 1)[1] for a in args if a.split("=")[0] in ("robot", "gripper", "object")]
    timing = json.loads(
        (tmp / "reports/timings" / name / Path(*key[:-1], f"{key[-1]}.json")).read_text()
    )
    # CPU seconds of the stage process and the workers it reaped (user + system)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {**timing, "cpu_s": round(cpu, 2)}


def measure(robot: str, obj: str, scale: str, tmp: Path, src: Path = ROOT) -> dict:
    common = [f"object={obj}", f"scale={scale}"]
    gripper = gripper_of(robot)
    start = load()
    if not (tmp / "processed/grasps" / gripper / obj).exists():
        stage("mesh", tmp, *common, src=src)
        stage("grasps", tmp, f"gripper={gripper}", *common, src=src)
        stage("placements", tmp, *common, src=src)
    t_poses = stage("poses", tmp, f"robot={robot}", *common, src=src)
    t_ikcd = stage("ikcd", tmp, f"robot={robot}", *common, src=src)
    t_ho = stage("handover", tmp, f"robot={robot}", *common, src=src)
    ho_rows = pl.read_parquet(tmp / f"processed/handover/{robot}/{obj}/handover_grasps.parquet")
    ho_solves = int(ho_rows.filter(pl.col("status") != "approach_cone").height)
    result = {
        "scale": scale,
        "poses_s": t_poses["wall_s"],
        "ikcd_s": t_ikcd["wall_s"],
        "handover_s": t_ho["wall_s"],
        "cpu_s": {k: t.get("cpu_s") for k, t in (("ikcd", t_ikcd), ("handover", t_ho))},
        "total_s": round(t_poses["wall_s"] + t_ikcd["wall_s"] + t_ho["wall_s"], 3),
        "n_poses": t_poses["n_poses"],
        "ikcd_rows": t_ikcd["rows"],
        "ik_solves": t_ikcd["ik_solves"] + ho_solves,
        "feasible": t_ikcd["feasible"] + t_ho["feasible"],
        "handover_poses": t_ho["n_poses"],
        "handover_pairs": t_ho["pairs"],
        "machine": machine(start),  # CPU count and load average, start and end
        "src": str(src),
        "commit": commit(src),
        "tables_md5": {  # to tell whether two checkouts wrote the same tables
            f.name: hashlib.md5(f.read_bytes()).hexdigest()
            for stage in ("ikcd", "handover")
            for f in sorted((tmp / "processed" / stage / robot / obj).glob("*.parquet"))
        },
    }
    print(f"{robot}/{obj} [{scale}]: {json.dumps(result)}", flush=True)
    return result


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--all", action="store_true", help="every robot x object, not just ttube")
    ap.add_argument("--robots", nargs="*", default=["nextage", "hrp2kai", "hrp5p"])
    ap.add_argument(
        "--keep",
        type=Path,
        help="build into this folder and keep it (<keep>/processed feeds online.py --processed)",
    )
    add_before(ap)
    ap.add_argument("--label", default="", help="names the current code's entries")
    args = ap.parse_args()
    if args.smoke:
        args.scale, args.robots, args.all = "smoke", ["nextage"], False
    bench = Bench("offline", args)
    objects = ["ttube", "drill", "workpiece", "connector", "planerear"] if args.all else ["ttube"]
    results: dict = {}
    with tempfile.TemporaryDirectory() as d, contextlib.ExitStack() as stack:
        tmp = args.keep or Path(d)
        runs = [(args.label, ROOT, tmp)]
        if args.before:
            before = stack.enter_context(checkout(args.before))
            runs.insert(0, (f"before {args.before_label}".strip(), before, tmp / "before"))
        if args.smoke:  # the upstream stages, not measured, from the smoke data
            for _, _, folder in runs:
                copy_data(smoke_data(), folder / "processed", ("mesh", "grasps", "placements"))
        for obj in objects:
            for robot in args.robots:
                key = f"{robot}/{obj}" if args.scale == "paper" else f"{robot}/{obj}@{args.scale}"
                for label, src, folder in runs:
                    name = f"{key} [{label}]" if label else key
                    results[name] = measure(robot, obj, args.scale, folder, src.resolve())
                    bench.write(results, merge=True)


if __name__ == "__main__":
    main()
