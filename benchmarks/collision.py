"""Time batched full-robot collision checks -> ``reports/benchmarks/collision.json``.

Run: ``python benchmarks/collision.py [--n 50000] [--threads 2] [--no-meshes]``. A full-robot
check is one configuration of both arms, grippers mounted, against itself (minus disabled
pairs), the table and the other arm. Two batches per robot: ``near_home`` (home + N(0, 0.3 rad)
noise: mostly free, so every pair runs the broad and often the narrow phase: the slow case) and
``uniform`` (uniform in the joint limits: mostly colliding, early exit). ``checks_per_s`` is the
slower. Target (issue 4): >= 20,000 checks/s on 2 cores.

``mesh_robot``: the same on a robot with mesh collision geometry, once per
``robot.collision.mesh_mode`` (hull, coacd, bvh; target for hull, issue 17: >= 20,000/s), plus
``hull_exact``: hull mode with exact hulls (``meshes.HULL_TOLERANCE_M = 0``, hull mode before the
simplified hulls) in the same run; both hull rows record ``hull``, the shapes' vertices, sphere
radius and volume growth against the exact hulls. The robot is the TALOS humanoid of
``example-robot-data`` when installed, as ``conf/robot/talos.yaml`` configures it (its URDF as
published, 14 arm joints, its SRDF's and robot_setup's disabled pairs, Robotiq grippers mounted
pointing out of the wrists, its own grippers' links dropped), else the mesh version of the test
robot (``tests/robot/meshy.py``). ``--smoke``: 200 checks of nextage, no mesh robot.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

import coal
import numpy as np
import trimesh
from harness import ROOT, Bench, compose, parser
from tqdm import tqdm

from pipeline.inputs.robot import build_from_config, description_path, full_geometry, load_robot
from pipeline.robot import meshes
from pipeline.robot.pairs import collision_filter, srdf_pairs

HULL_TOLERANCE_M = meshes.HULL_TOLERANCE_M


def rate(robot, Q: np.ndarray) -> tuple[float, float, float]:
    """(checks per wall second, per CPU second, fraction ok)."""
    robot.check(Q[:100])
    c0, t0 = time.process_time(), time.perf_counter()
    status = robot.check(Q)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return len(Q) / wall, len(Q) / cpu, float((status == "ok").mean())


def talos_config() -> tuple[dict, dict] | None:
    """TALOS as conf/robot/talos.yaml has it (mounted Robotiq grippers, its own dropped), robot
    and gripper as plain dicts, or None when example-robot-data is missing."""
    cfg = compose("robot=talos")
    assert cfg.robot is not None and cfg.gripper is not None
    robot = asdict(cfg.robot)
    try:
        description_path(robot, robot["urdf"])
    except Exception:
        return None
    return robot, asdict(cfg.gripper)


def meshy_config(tmp: Path) -> dict:
    sys.path.insert(0, str(ROOT))
    from tests.robot.meshy import meshy_config as mc
    from tests.robot.meshy import write_meshy

    return asdict(mc(write_meshy(tmp)))


def mesh_robot_rows(n: int, threads: int, gripper: dict) -> dict:
    """Checks/s of the mesh robot per mesh mode, with the time to build its filter."""
    tmp = Path(tempfile.mkdtemp())
    cfg, grip = talos_config() or (meshy_config(tmp), gripper)
    out: dict = {"robot": cfg["name"], "urdf": cfg["urdf"], "modes": {}}
    for mode in ("hull", "hull_exact", "coacd", "bvh"):
        cfg["collision"] = {"mesh_mode": mode.removesuffix("_exact")}
        meshes.HULL_TOLERANCE_M = 0.0 if mode == "hull_exact" else HULL_TOLERANCE_M
        t0 = time.perf_counter()
        model, geom, xml, _ = full_geometry(cfg)
        build_s = time.perf_counter() - t0
        srdf = []
        if cfg.get("srdf"):
            text = description_path(cfg, cfg["srdf"]).read_text()
            srdf = srdf_pairs(text, {f.name for f in model.frames}, "srdf")
        t0 = time.perf_counter()
        filt = collision_filter(model, geom, xml, srdf, 10_000, 0.95, 0)
        setup_s = time.perf_counter() - t0
        pairs = tmp / f"pairs_{mode}.txt"
        pairs.write_text(filt.text(0.95))
        robot = build_from_config({**cfg, "disabled_pairs": str(pairs)}, grip, threads)
        row = {
            "geometry_build_s": round(build_s, 2),
            "robot_setup_s": round(setup_s, 2),
            "disabled": {
                "adjacent": len(filt.adjacent),
                "srdf": len(filt.srdf),
                "always": len(filt.always),
                "never": len(filt.never),
            },
            "pairs_sampled": filt.n_checked,
            "home_collisions": [list(h) for h in robot.colliding_links()],
        }
        if mode.startswith("hull"):
            row["hull"] = hull_bound(cfg, meshes.HULL_TOLERANCE_M)
        row |= bench_robot(robot, n, threads)
        out["modes"][mode] = row
        tqdm.write(f"mesh robot {cfg['name']} {mode:5s} {row['checks_per_s']:7d} checks/s")
    return out


def hull_bound(cfg: dict, tol_m: float) -> dict:
    """How far hull mode's shapes exceed the exact hulls, over the robot's distinct mesh files:
    hull vertices before and after, the largest sphere radius (mm) and the largest volume growth
    (%, Steiner's formula for a polytope swept by a sphere)."""
    _, geom, _, _ = full_geometry({**cfg, "collision": {"mesh_mode": "bvh"}})
    out = {"exact_vertices": 0, "vertices": 0, "max_radius_mm": 0.0, "max_volume_growth_pct": 0.0}
    files = {
        go.meshPath: go.geometry
        for go in geom.geometryObjects
        if isinstance(go.geometry, coal.BVHModelBase)
    }
    for bvh in files.values():
        v = np.asarray(bvh.vertices())
        exact = trimesh.Trimesh(*meshes.hull(v))
        sv, sf, r = meshes.simplified_hull(v, tol_m)
        simple = trimesh.Trimesh(sv, sf)
        edges = simple.face_adjacency_edges
        lengths = np.linalg.norm(sv[edges[:, 0]] - sv[edges[:, 1]], axis=1)
        bend = 0.5 * (lengths * simple.face_adjacency_angles).sum()
        swept = simple.volume + simple.area * r + bend * r**2 + 4 / 3 * np.pi * r**3
        out["exact_vertices"] += len(exact.vertices)
        out["vertices"] += len(sv)
        out["max_radius_mm"] = max(out["max_radius_mm"], round(r * 1e3, 3))
        growth = round(float(100 * (swept / exact.volume - 1)), 2)
        out["max_volume_growth_pct"] = max(out["max_volume_growth_pct"], growth)
    out["meshes"] = len(files)
    return out


def bench_robot(robot, n: int, threads: int) -> dict:
    lo = robot.model.model.lowerPositionLimit
    hi = robot.model.model.upperPositionLimit
    gen = np.random.default_rng(0)
    batches = {
        "near_home": np.clip(robot.q_home + gen.normal(0, 0.3, (n, robot.nq)), lo, hi),
        "uniform": gen.uniform(lo, hi, (n, robot.nq)),
    }
    row: dict = {"threads": threads, "n": n}
    for key, Q in batches.items():
        wall, cpu, free = rate(robot, Q)
        row[key] = {
            "checks_per_s": round(wall),
            "checks_per_cpu_s": round(cpu),
            "fraction_ok": round(free, 4),
        }
    row["checks_per_s"] = min(row[k]["checks_per_s"] for k in batches)
    scene = robot.scene
    row["n_geometries"] = len(scene.info)
    row["n_pairs"] = sum(len(p) for p in scene._pair_sets.values())
    return row


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--n", type=int, default=50_000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--robots", nargs="+", help="default: the dataset's")
    ap.add_argument("--no-meshes", action="store_true", help="skip the mesh robot")
    args = ap.parse_args()
    if args.smoke:
        args.n, args.robots, args.no_meshes = 200, ["nextage"], True
    bench = Bench("collision", args)
    os.chdir(ROOT)
    out: dict[str, dict] = {}
    for name in tqdm(args.robots or list(compose().dataset.robots), desc="collision", disable=None):
        cfg = compose(f"robot={name}")
        assert cfg.robot is not None
        robot = load_robot(cfg.robot, cfg.gripper, n_threads=args.threads)
        row = bench_robot(robot, args.n, args.threads)
        out[name] = row
        tqdm.write(
            f"{name:8s} {row['checks_per_s']:7d} checks/s "
            f"(near home {row['near_home']}, uniform {row['uniform']})"
        )
    if not args.no_meshes:
        grip = asdict(compose("gripper=robotiq85").gripper)
        out["mesh_robot"] = mesh_robot_rows(args.n, args.threads, grip)
    bench.write(out)
    summary = {r: v["checks_per_s"] for r, v in out.items() if "checks_per_s" in v}
    if "mesh_robot" in out:
        summary |= {f"mesh_{m}": v["checks_per_s"] for m, v in out["mesh_robot"]["modes"].items()}
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
