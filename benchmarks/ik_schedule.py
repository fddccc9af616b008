"""Offline vs online IK restart schedule -> ``reports/benchmarks/ik_schedule.json``.

Run (after the ``poses`` stage): ``python benchmarks/ik_schedule.py [--targets 20000]
[robot=nextage object=ttube paths.processed=...]``. The offline stages (``ikcd``, ``handover``)
solve IK with ``ikcd.ik_table_seeds`` restarts of ``ikcd.ik_table_iters`` iterations; online IK
(the queries' G_i / G_g, :func:`pipeline.inputs.online.load_online`) uses the robot's default
:class:`~pipeline.robot.ik.IKParams` (8 restarts x 40). On a sample of table poses x
table-accessible grasps (all the poses of a random subset of grasps, so the ``ikcd`` waves run
exactly as in the stage) it measures, per arm and in total:

* ``ik``: plain IK at the grasp (``robot.ik`` from the home seed) with each schedule, and a
  far longer reference schedule (32 restarts x 150) on the targets both fail, to tell
  unreachable targets from ones the schedules give up on;
* ``feasibility``: the whole table grip (IK at grasp, pre-grasp and lift with ``ik_attempts``
  collision-free solutions tried, and the collision checks): online as the queries run it (home
  seeds, online schedule), offline as ``ikcd`` runs it (waves warm-started over the table cells,
  offline schedule) and offline from home seeds (the schedule alone).

For each: the solve rate, the targets solved online but not offline (count and % of the
targets, and of the online solves), and the wall time per target (solved or not), one process,
after a warm-up that compiles the kernels and builds the seed tables and collision pools. About
30 s for 20,000 targets at ``scale=default``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from machine import load, machine

from pipeline import catalog, io
from pipeline.config import CONF_DIR, register_configs
from pipeline.feasibility.grips import KeyPoseParams, table_feasibility
from pipeline.feasibility.waves import table_feasibility_in_waves
from pipeline.inputs.feasibility import key_pose_params
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.robot import robot_with_object
from pipeline.robot.gripper import Gripper
from pipeline.robot.ik import IKParams
from pipeline.runner import to_config
from pipeline.stages.ikcd import candidates

ROOT = Path(__file__).resolve().parent.parent
OK = "ok"
REFERENCE = IKParams(n_table_seeds=32, iters_table=150)  # far longer than either schedule


def sample_rows(grasp_id: np.ndarray, n_rows: int, seed: int) -> np.ndarray:
    """Row indices: every row of a random subset of grasps, at least ``n_rows`` in all."""
    gen = np.random.default_rng(seed)
    order = gen.permutation(np.unique(grasp_id))
    sizes = np.array([np.count_nonzero(grasp_id == g) for g in order])
    n_grasps = int(np.searchsorted(np.cumsum(sizes), n_rows) + 1)
    return np.flatnonzero(np.isin(grasp_id, order[:n_grasps]))


def compare(online_ok: np.ndarray, offline_ok: np.ndarray) -> dict[str, float | int]:
    """Counts of targets solved by one schedule and not the other."""
    only = int(np.count_nonzero(online_ok & ~offline_ok))
    return {
        "online_not_offline": only,
        "online_not_offline_pct": round(100.0 * only / max(1, len(online_ok)), 3),
        "online_not_offline_pct_of_online_solves": round(
            100.0 * only / max(1, int(online_ok.sum())), 3
        ),
        "offline_not_online": int(np.count_nonzero(offline_ok & ~online_ok)),
    }


def timed(fn, *args, **kw):
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t0


def statuses(status: np.ndarray) -> dict[str, int]:
    values, counts = np.unique(status, return_counts=True)
    return {str(v): int(c) for v, c in zip(values, counts, strict=True)}


def run_arm(robot, cfg, arm: str, rows: dict[str, np.ndarray], online: KeyPoseParams) -> dict:
    offline = key_pose_params(cfg)
    n = len(rows["world_T_obj"])
    world_T_tcp = rows["world_T_obj"] @ rows["obj_T_grasp"]
    grip = (robot, arm, cfg.object.name, rows["world_T_obj"], rows["obj_T_grasp"])
    jaws = (rows["jaw_m"], rows["open_jaw_m"])
    few = (rows["world_T_obj"][:20], rows["obj_T_grasp"][:20], *(j[:20] for j in jaws))
    for p in (offline, online):  # warm-up: numba kernels, seed tables, collision pools
        robot.ik(arm, world_T_tcp[:20], params=p.ik)
        table_feasibility(robot, arm, cfg.object.name, *few, p)
    out: dict = {"n_targets": n}
    ik = {}
    for name, p in (("offline", offline), ("online", online)):
        (_, st), dt = timed(robot.ik, arm, world_T_tcp, params=p.ik)
        ik[name] = st == OK
        out.setdefault("ik", {})[name] = {
            "solve_rate": round(float(ik[name].mean()), 5),
            "us_per_target": round(1e6 * dt / n, 2),
            "statuses": statuses(st),
        }
    out["ik"]["difference"] = compare(ik["online"], ik["offline"])
    # how many of the failures any schedule could solve: a much longer one, on the failures
    fail = np.flatnonzero(~(ik["online"] | ik["offline"]))
    (_, st), dt = timed(robot.ik, arm, world_T_tcp[fail], params=REFERENCE)
    out["ik"]["reference_on_failures"] = {
        "n_failures": len(fail),
        "solved": int(np.count_nonzero(st == OK)),
        "us_per_target": round(1e6 * dt / max(1, len(fail)), 2),
    }
    feas = {}
    runs = {
        "online": lambda: table_feasibility(*grip, *jaws, online),
        "offline_ikcd_waves": lambda: table_feasibility_in_waves(
            *grip, *jaws, offline, wave=rows["wave"], family=rows["family"]
        ),
        "offline_home_seeds": lambda: table_feasibility(*grip, *jaws, offline),
    }
    for name, fn in runs.items():
        res, dt = timed(fn)
        feas[name] = res.status
        out.setdefault("feasibility", {})[name] = {
            "ok_rate": round(float((res.status == OK).mean()), 5),
            "us_per_target": round(1e6 * dt / n, 2),
            "statuses": statuses(res.status),
        }
    on = feas["online"] == OK
    for name in ("offline_ikcd_waves", "offline_home_seeds"):
        off = feas[name] == OK
        diff = compare(on, off)
        diff["their_offline_statuses"] = statuses(feas[name][on & ~off])
        out["feasibility"][f"difference_{name}"] = diff
    return out


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--targets", type=int, default=20_000, help="targets over both arms")
    parser.add_argument("--seed", type=int, default=0, help="grasp subset draw")
    args, overrides = parser.parse_known_args(argv)
    start_load = load()
    os.chdir(ROOT)
    register_configs()
    overrides = ["robot=nextage", "object=ttube", *overrides]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = to_config(compose(config_name="config", overrides=["stage=ikcd", *overrides]))
    assert cfg.robot is not None and cfg.object is not None and cfg.gripper is not None
    try:
        poses = catalog.read(cfg, "poses")
        pg = catalog.read(cfg, "placement_grasps")
        grasps = catalog.read(cfg, "grasps")
        mesh = load_mesh_outputs(cfg, cfg.object.name)
    except FileNotFoundError as e:
        sys.exit(f"{e}: run the mesh, grasps, placements and poses stages first (same overrides)")
    robot = robot_with_object(cfg.robot, cfg.gripper, cfg.object.name, mesh.parts)
    # online IK as the queries run it (pipeline/inputs/online.py): the robot's IK defaults
    online = KeyPoseParams(cfg.ikcd.pregrasp_m, cfg.ikcd.lift_m, cfg.ikcd.ik_attempts)
    online = replace(online, ik=robot.ik_params)
    cand = candidates(poses, pg)
    pick = sample_rows(cand.grasp_id, args.targets // len(cfg.robot.arms), args.seed)
    pose_id, grasp_id = cand.pose_id[pick], cand.grasp_id[pick]
    # the ikcd stage's waves (table cells) and families (placement, yaw, grasp)
    n_cells = int(poses["cell_iy"].max() or 0) + 1
    wave = poses["cell_ix"].to_numpy() * n_cells + poses["cell_iy"].to_numpy()
    family = poses["placement_id"].to_numpy() * (cfg.scale.n_yaw + 1) + poses["yaw_idx"].to_numpy()
    jaw = grasps["jaw_width_m"].to_numpy()
    rows = {
        "world_T_obj": poses["world_T_obj"].to_numpy().reshape(-1, 4, 4)[pose_id],
        "obj_T_grasp": grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)[grasp_id],
        "jaw_m": jaw[grasp_id],
        "open_jaw_m": Gripper.from_config(cfg.gripper).open_jaw(jaw)[grasp_id],
        "wave": wave[pose_id].astype(int),
        "family": family[pose_id].astype(np.int64) * (int(grasp_id.max()) + 1) + grasp_id,
    }
    t0 = time.perf_counter()
    per_arm = {}
    for arm in cfg.robot.arms:
        per_arm[arm] = run_arm(robot, cfg, arm, rows, online)
        print(arm, json.dumps({k: v for k, v in per_arm[arm].items() if k != "feasibility"}))
    total = _pooled(per_arm)
    out = {
        "robot": cfg.robot.name,
        "object": cfg.object.name,
        "scale": cfg.scale.name,
        "n_targets": sum(a["n_targets"] for a in per_arm.values()),
        "n_grasps_sampled": int(len(np.unique(grasp_id))),
        "n_grasps": grasps.height,
        "n_poses": poses.height,
        "schedules": {
            "offline": asdict(key_pose_params(cfg).ik or robot.ik_params),
            "online": asdict(robot.ik_params),
            "reference": asdict(REFERENCE),
            "ik_attempts": cfg.ikcd.ik_attempts,
        },
        "total": total,
        "per_arm": per_arm,
        "wall_s": round(time.perf_counter() - t0, 1),
        "machine": machine(start_load),
    }
    io.write_json(ROOT / "reports/benchmarks/ik_schedule.json", out)
    print(json.dumps(total, indent=1))


def _pooled(per_arm: dict[str, dict]) -> dict[str, dict]:
    """Rates and differences over both arms (weighted by targets)."""
    n = {a: d["n_targets"] for a, d in per_arm.items()}
    n_all = sum(n.values())
    out: dict[str, dict] = {}
    for part, runs, rate in (
        ("ik", ("offline", "online"), "solve_rate"),
        ("feasibility", ("online", "offline_ikcd_waves", "offline_home_seeds"), "ok_rate"),
    ):
        for run in runs:
            out.setdefault(part, {})[run] = {
                key: round(sum(per_arm[a][part][run][key] * n[a] for a in n) / n_all, 5)
                for key in (rate, "us_per_target")
            }
        diffs = [k for k in per_arm[next(iter(n))][part] if k.startswith("difference")]
        for d in diffs:
            only = sum(per_arm[a][part][d]["online_not_offline"] for a in n)
            online = sum(per_arm[a][part]["online"][rate] * n[a] for a in n)  # solves
            out[part][d] = {
                "online_not_offline": only,
                "online_not_offline_pct": round(100.0 * only / n_all, 3),
                "online_not_offline_pct_of_online_solves": round(100.0 * only / max(1, online), 3),
                "offline_not_online": sum(per_arm[a][part][d]["offline_not_online"] for a in n),
            }
    out["ik"]["reference_on_failures"] = {
        k: sum(per_arm[a]["ik"]["reference_on_failures"][k] for a in n)
        for k in ("n_failures", "solved")
    }
    return out


if __name__ == "__main__":
    main(sys.argv[1:])
