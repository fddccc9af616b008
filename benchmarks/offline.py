"""Offline feasibility cost of poses, ikcd and handover -> reports/benchmarks/offline.json.

``python benchmarks/offline.py`` measures ``scale=paper`` for the three robots x ``ttube`` (the
paper's Table I: IK,CD(G_x) + IK,CD(G_o) took 3,200 s on nextage). ``--scale default --all``
measures the default scale for every robot x object pair. Each stage runs as a user runs it
(``python -m pipeline ...``, all cores) into a scratch folder; mesh, grasps and placements are
computed there first and not counted. ``--keep DIR`` builds into ``DIR`` instead and keeps it, so
that ``online.py --processed DIR/processed`` (after the ``graph`` stage) measures the same data.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import polars as pl
from machine import load, machine

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "reports/benchmarks/offline.json"


def gripper_of(robot: str) -> str:
    """The gripper the robot's config composes (conf/robot/<robot>.yaml defaults)."""
    from hydra import compose, initialize_config_dir

    from pipeline.config import CONF_DIR, register_configs

    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        return str(compose(config_name="config", overrides=[f"robot={robot}"]).gripper.name)


def stage(name: str, tmp: Path, *args: str) -> dict:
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
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    key = [a.split("=", 1)[1] for a in args if a.split("=")[0] in ("robot", "gripper", "object")]
    return json.loads(
        (tmp / "reports/timings" / name / Path(*key[:-1], f"{key[-1]}.json")).read_text()
    )


def measure(robot: str, obj: str, scale: str, tmp: Path) -> dict:
    common = [f"object={obj}", f"scale={scale}"]
    gripper = gripper_of(robot)
    start = load()
    if not (tmp / "processed/grasps" / gripper / obj).exists():
        stage("mesh", tmp, *common)
        stage("grasps", tmp, f"gripper={gripper}", *common)
        stage("placements", tmp, *common)
    t_poses = stage("poses", tmp, f"robot={robot}", *common)
    t_ikcd = stage("ikcd", tmp, f"robot={robot}", *common)
    t_ho = stage("handover", tmp, f"robot={robot}", *common)
    ho_rows = pl.read_parquet(tmp / f"processed/handover/{robot}/{obj}/handover_grasps.parquet")
    ho_solves = int(ho_rows.filter(pl.col("status") != "approach_cone").height)
    result = {
        "scale": scale,
        "poses_s": t_poses["wall_s"],
        "ikcd_s": t_ikcd["wall_s"],
        "handover_s": t_ho["wall_s"],
        "total_s": round(t_poses["wall_s"] + t_ikcd["wall_s"] + t_ho["wall_s"], 3),
        "n_poses": t_poses["n_poses"],
        "ikcd_rows": t_ikcd["rows"],
        "ik_solves": t_ikcd["ik_solves"] + ho_solves,
        "feasible": t_ikcd["feasible"] + t_ho["feasible"],
        "handover_poses": t_ho["n_poses"],
        "handover_pairs": t_ho["pairs"],
        "machine": machine(start),  # CPU count and load average, start and end
    }
    print(f"{robot}/{obj} [{scale}]: {json.dumps(result)}", flush=True)
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--all", action="store_true", help="every robot x object, not just ttube")
    ap.add_argument("--robots", nargs="*", default=["nextage", "hrp2kai", "hrp5p"])
    ap.add_argument(
        "--keep",
        type=Path,
        help="build into this folder and keep it (<keep>/processed feeds online.py --processed)",
    )
    args = ap.parse_args()
    objects = ["ttube", "drill", "workpiece", "connector", "planerear"] if args.all else ["ttube"]
    results = json.loads(OUT.read_text()) if OUT.exists() else {}
    with tempfile.TemporaryDirectory() as d:
        tmp = args.keep or Path(d)
        for obj in objects:
            for robot in args.robots:
                key = f"{robot}/{obj}" if args.scale == "paper" else f"{robot}/{obj}@{args.scale}"
                results[key] = measure(robot, obj, args.scale, tmp)
                OUT.parent.mkdir(parents=True, exist_ok=True)
                OUT.write_text(json.dumps(results, indent=2, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
