"""What the hand-over stage's IK costs by outcome -> reports/benchmarks/handover_ik.json.

``python benchmarks/handover_ik.py`` builds the ``mesh`` and ``grasps`` of one object at
``scale=paper`` in a scratch folder, then for each robot takes the hand-over targets of one
lattice point (the centre of its hand-over box: 42 directions x 8 rolls x every grasp, the rows
inside the approach cone for each arm, as the ``handover`` stage does) and times the product's
solver (``IKSolver.solve``, from the home seed, one thread) on three batches: all rows, the rows
it solved, the rows it failed. A row's result does not depend on its batch (checked: the
subsets return the same bytes), so the split says what the unreachable rows cost, and what a
perfect reachability test could at most save. ``cut`` counts the rows the exact wrist bound
(:class:`~pipeline.robot.ik.WristBound`) skips without iterating.

Only the grasp IK from home is timed: the stage also solves the pre-grasp of each solved row
(seeded from its grasp) and retries colliding rows once from another seed.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
from machine import load, machine

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "reports/benchmarks/handover_ik.json"


def cpu_solve(solver, targets: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:  # noqa: ANN001
    c0 = time.process_time()
    q, ok = solver.solve(targets)
    return time.process_time() - c0, q, ok


def per_row(cpu_s: float, n: int) -> float | None:
    """Microseconds of CPU per row (None for no rows: the time is the call's overhead)."""
    return round(1e6 * cpu_s / n, 1) if n else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", nargs="+", default=["nextage", "hrp2kai", "hrp5p"])
    ap.add_argument("--object", default="ttube")
    args = ap.parse_args()

    from hydra import compose, initialize_config_dir

    from pipeline import catalog
    from pipeline.config import CONF_DIR, register_configs
    from pipeline.feasibility.grips import approach_in_cone
    from pipeline.geometry import poses as gp
    from pipeline.inputs.mesh import load_mesh_outputs
    from pipeline.inputs.robot import load_robot
    from pipeline.registry import COMMANDS
    from pipeline.runner import to_config

    register_configs()
    start = load()
    result: dict[str, object] = {"object": args.object, "scale": "paper", "robots": {}}
    with (
        tempfile.TemporaryDirectory() as tmp,
        initialize_config_dir(config_dir=str(CONF_DIR), version_base=None),
    ):
        for i, name in enumerate(args.robots):
            common = [
                f"robot={name}",
                f"object={args.object}",
                "scale=paper",
                "compute=sequential",
                f"paths.processed={tmp}/processed",
                f"paths.reports={tmp}/reports",
                "progress=false",
            ]
            for stage in ("mesh", "grasps") if i == 0 else ("grasps",):  # grasps: per gripper
                cfg = to_config(
                    compose(config_name="config", overrides=[f"stage={stage}", *common])
                )
                COMMANDS[stage].load().run(cfg)
            cfg = to_config(compose(config_name="config", overrides=["stage=handover", *common]))
            assert cfg.robot is not None and cfg.gripper is not None
            robot = load_robot(cfg.robot, cfg.gripper)
            grasps = catalog.read(cfg, "grasps")
            obj_T_grasp = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
            box = cfg.robot.handover_box
            centre = gp.lattice_positions(np.asarray(box.min_m), np.asarray(box.max_m), (1, 1, 1))
            ori = gp.handover_orientations(cfg.scale.icosphere_level, cfg.scale.n_rolls)
            hp = gp.handover_poses(centre, ori, load_mesh_outputs(cfg, args.object).com_m)
            W = (hp.world_T_obj[:, None] @ obj_T_grasp[None]).reshape(-1, 4, 4)
            per_arm = {}
            for arm in ("left", "right"):
                cone = cfg.handover.approach_cone_deg
                targets = np.ascontiguousarray(
                    W if cone is None else W[approach_in_cone(W, arm, float(cone))]
                )
                solver = robot.ik_solver(arm)
                solver.solve(targets[:64])  # compile, build the seed table
                cut = int((~solver.bound.may_reach(targets)).sum())
                t_all, q, ok = cpu_solve(solver, targets)
                t_ok, q_ok, ok_ok = cpu_solve(solver, targets[ok])
                t_fail, q_fail, ok_fail = cpu_solve(solver, targets[~ok])
                same = (
                    q_ok.tobytes() == q[ok].tobytes()
                    and q_fail.tobytes() == q[~ok].tobytes()
                    and bool(ok_ok.all())
                    and not bool(ok_fail.any())
                )
                row = {
                    "rows": len(targets),
                    "cut_by_wrist_bound": cut,
                    "solved": int(ok.sum()),
                    "failed": int((~ok).sum()),
                    "cpu_s_all": round(t_all, 3),
                    "cpu_s_solved_rows": round(t_ok, 3),
                    "cpu_s_failed_rows": round(t_fail, 3),
                    "failed_share_of_cpu": round(t_fail / max(t_ok + t_fail, 1e-9), 3),
                    "us_per_solved_row": per_row(t_ok, int(ok.sum())),
                    "us_per_failed_row": per_row(t_fail, int((~ok).sum())),
                    "subsets_equal_the_whole": same,
                }
                per_arm[arm] = row
                print(name, arm, json.dumps(row), flush=True)
            result["robots"][name] = per_arm  # type: ignore[index]
    result["machine"] = machine(start)
    OUT.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    print(f"-> {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
