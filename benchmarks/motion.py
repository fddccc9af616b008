"""Motion planning time and success, RRTConnect (OMPL) vs our DD-RRT-Connect, same inputs.

    python benchmarks/motion.py [--robot nextage] [--object ttube] [--plans 30] [--segments 40]

Until the ``queries`` stage writes real plans this measures *synthetic* ones, built like the
queries stage will build them but without the graph search: random stable placements of the
object at random positions and yaws on the robot's table, the grasps feasible there from
:func:`pipeline.feasibility.grips.table_feasibility` (and ``handover_feasibility`` at random
hand-over poses), chained into three plan shapes in turn -- ``transfer`` (pick, carry, place
with one arm), ``regrasp`` (put down at a middle pose, grasp again with the other grasp or arm)
and ``handover`` (right picks, hands over to the left, left places). Each plan is expanded,
planned (:func:`pipeline.motion.planner.plan_motion`) and validated; ``median_motion_s`` is the
full-plan wall time, ``success_rate`` the fraction planned *and* validated. There is no graph, so
no replanning (``replans_per_task`` 0). ``segments`` also plans random pairs of collision-free
right-arm configurations with the object on the table (one joint-space segment each).

Needs ``data/processed/{mesh,grasps,placements}`` of the object (``--processed``). Writes
``reports/benchmarks/motion.json`` (merged per ``<robot>/<object>`` key); wall seconds here.
``--smoke``: one plan and one segment (RRTConnect) on the smoke-scale outputs
(:func:`harness.smoke_data`).
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from harness import ROOT, Bench, compose, parser, smoke_data

from pipeline import catalog, io
from pipeline.feasibility.grips import KeyPoseParams, handover_feasibility, table_feasibility
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.robot import load_robot
from pipeline.motion.planner import SegmentChecker, plan_motion
from pipeline.motion.segments import Grip, KeyStep, Segment
from pipeline.motion.validator.verdict import validate
from pipeline.regrasp.blacklist import Transition
from pipeline.vocab import MOTION_PLANNERS as PLANNERS

SHAPES = ("transfer", "regrasp", "handover")


class Inputs:
    def __init__(self, robot_name: str, obj: str, processed: Path, scale: str) -> None:
        over = [f"robot={robot_name}", f"object={obj}", f"scale={scale}", "progress=false"]
        cfg = compose(*over, f"paths.processed={processed}")
        assert cfg.robot is not None
        self.cfg, self.obj = cfg, obj
        self.robot = load_robot(cfg.robot, cfg.gripper)
        self.mesh = load_mesh_outputs(cfg, obj)
        self.robot.add_object(obj, self.mesh.parts)
        grasps = catalog.read(cfg, "grasps")
        self.G = np.asarray(grasps["obj_T_grasp"].to_list(), dtype=np.float64).reshape(-1, 4, 4)
        self.jaw = grasps["jaw_width_m"].to_numpy()
        self.open = self.robot.grippers["right"].open_jaw(self.jaw)
        pl_ = io.read_table(catalog.path(cfg, "placements", object=obj), "placements")
        self.placements = np.asarray(pl_["table_T_obj"].to_list()).reshape(-1, 4, 4)
        self.key = KeyPoseParams(cfg.ikcd.pregrasp_m, cfg.ikcd.lift_m, cfg.ikcd.ik_attempts)

    def table_pose(self, rng: np.random.Generator) -> np.ndarray:
        t = self.robot.table
        assert t is not None
        half = np.asarray(t.size_xy_m) / 2.0 - 0.08
        xy = np.asarray(t.center_xy_m) + rng.uniform(-half, half)
        c, s = np.cos(yaw := rng.uniform(-np.pi, np.pi)), np.sin(yaw)
        T = np.eye(4)
        T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        T[:3, 3] = (*xy, t.height_m)
        return T @ self.placements[rng.integers(len(self.placements))]

    def table_grips(self, arm: str, world_T_obj: np.ndarray) -> dict[int, Grip]:
        return self._grips(table_feasibility, arm, world_T_obj, on_table=True)

    def air_grips(self, arm: str, world_T_obj: np.ndarray) -> dict[int, Grip]:
        return self._grips(handover_feasibility, arm, world_T_obj, on_table=False)

    def _grips(
        self, feasibility, arm: str, world_T_obj: np.ndarray, on_table: bool
    ) -> dict[int, Grip]:
        """Feasible grips of every grasp at one pose (table: with the lift configuration)."""
        n = len(self.G)
        f = feasibility(
            self.robot,
            arm,
            self.obj,
            np.repeat(world_T_obj[None], n, 0),
            self.G,
            self.jaw,
            self.open,
            self.key,
        )
        return {
            int(g): Grip(
                arm,
                int(g),
                world_T_obj,
                self.G[g],
                float(self.jaw[g]),
                float(self.open[g]),
                f.q_grasp[g],
                f.q_pregrasp[g],
                f.q_lift[g] if on_table else None,
            )
            for g in np.flatnonzero(f.status == "ok")
        }

    def air_pose(self, rng: np.random.Generator) -> np.ndarray:
        from scipy.spatial.transform import Rotation

        box = self.robot.handover_box
        assert box is not None
        T = np.eye(4)
        T[:3, :3] = Rotation.random(random_state=int(rng.integers(2**31))).as_matrix()
        T[:3, 3] = rng.uniform(box.min_m, box.max_m)
        return T

    def pair_ok(self, gl: Grip, gr: Grip) -> bool:
        r = self.robot
        q = r.full_q({"left": gl.q_grasp, "right": gr.q_grasp})
        st = r.check(
            q,
            jaw_m={"left": gl.jaw_m, "right": gr.jaw_m},
            obj=self.obj,
            held_by="right",
            tcp_T_obj=np.linalg.inv(gr.obj_T_grasp),
        )
        return bool(st[0] == "ok")


def key_steps(steps: list[tuple[str, Grip]]) -> list[KeyStep]:
    """The plan's key steps with the :class:`Transition` each would block, numbered as
    :func:`pipeline.regrasp.blacklist.step_transitions` numbers a path's: node ``i`` is the
    path's i-th, edge ``i`` joins nodes ``i`` and ``i + 1``. The pick blocks its start (a
    source), a transfer and a table regrasp the turn at their hub (two edges), a hand-over the
    exit from the giver's hold hub (one edge), the place its goal (a target). There is no graph
    here, so nothing is blacklisted; the numbers only keep the steps' transitions apart."""
    out, node = [], 0
    for kind, grip in steps:
        if kind == "pick":
            block = Transition(sources=(node,))
        elif kind == "place":
            block = Transition(targets=(node,))
        elif kind == "hand-over":
            block, node = Transition(exits=((node - 1, node),)), node + 1
        else:  # transfer, regrasp-on-table: grip -> hub -> grip
            block, node = Transition(turns=((node + 1, node, node + 1),)), node + 2
        out.append(KeyStep(kind, grip, block))
    return out


def synthetic_plan(inp: Inputs, shape: str, rng: np.random.Generator, tries: int = 200):
    """(steps, world_T_init, world_T_goal) of one plan shape, or None after ``tries`` draws."""
    for _ in range(tries):
        arm = "right" if rng.random() < 0.5 else "left"
        p1, p3 = inp.table_pose(rng), inp.table_pose(rng)
        if shape == "transfer":
            a, b = inp.table_grips(arm, p1), inp.table_grips(arm, p3)
            common = sorted(set(a) & set(b))
            if common:
                g = common[int(rng.integers(len(common)))]
                steps = key_steps(
                    [
                        ("pick", a[g]),
                        ("transfer", b[g]),
                        ("place", b[g]),
                    ]
                )
                return steps, p1, p3
        elif shape == "regrasp":
            other = "left" if arm == "right" else "right"
            p2 = inp.table_pose(rng)
            a, b = inp.table_grips(arm, p1), inp.table_grips(arm, p2)
            b2, c = inp.table_grips(other, p2), inp.table_grips(other, p3)
            g1s, g2s = sorted(set(a) & set(b)), sorted(set(b2) & set(c))
            if g1s and g2s:
                g1, g2 = g1s[int(rng.integers(len(g1s)))], g2s[int(rng.integers(len(g2s)))]
                steps = key_steps(
                    [
                        ("pick", a[g1]),
                        ("transfer", b[g1]),
                        ("regrasp-on-table", b2[g2]),
                        ("transfer", c[g2]),
                        ("place", c[g2]),
                    ]
                )
                return steps, p1, p3
        else:
            h = inp.air_pose(rng)
            a, hr = inp.table_grips("right", p1), inp.air_grips("right", h)
            hl, c = inp.air_grips("left", h), inp.table_grips("left", p3)
            g1s, g2s = sorted(set(a) & set(hr)), sorted(set(hl) & set(c))
            pairs = [(x, y) for x in g1s for y in g2s if x != y]
            rng.shuffle(pairs)  # type: ignore[arg-type]
            for g1, g2 in pairs[:20]:
                if inp.pair_ok(hl[g2], hr[g1]):
                    steps = key_steps(
                        [
                            ("pick", a[g1]),
                            ("transfer", hr[g1]),
                            ("hand-over", hl[g2]),
                            ("transfer", c[g2]),
                            ("place", c[g2]),
                        ]
                    )
                    return steps, p1, p3
    return None


def random_segment(inp: Inputs, rng: np.random.Generator) -> Segment:
    """A right-arm transit between two random collision-free configurations, the object
    resting at a random table pose (left arm at home)."""
    r = inp.robot
    arm = r.arm("right")
    T = inp.table_pose(rng)
    names = r.arm_names
    base = Segment(
        "transit", 0, ("right",), r.q_home, r.q_home, (0.085,) * 2, (-1, -1), (None, None), T
    )
    check = SegmentChecker(r, inp.obj, base, 0.02)
    ends = []
    while len(ends) < 2:
        x = rng.uniform(arm.lower, arm.upper, (64, arm.dof))
        ends += list(x[check.valid(x)][: 2 - len(ends)])
    q0, q1 = r.full_q({"right": ends[0]})[0], r.full_q({"right": ends[1]})[0]
    assert names
    return replace(base, q_start=q0, q_goal=q1)


def run(
    robot: str,
    obj: str,
    n_plans: int,
    n_segments: int,
    seed: int,
    processed: Path,
    scale: str,
    planners: list[str],
) -> dict[str, Any]:
    from pipeline.motion.planner import plan_segment, segment_seed

    inp = Inputs(robot, obj, processed, scale)
    rng = np.random.default_rng(seed)
    plans = []
    t0 = time.perf_counter()
    while len(plans) < n_plans:
        shape = SHAPES[len(plans) % len(SHAPES)]
        got = synthetic_plan(inp, shape, rng)
        if got is not None:
            plans.append((shape, *got))
    print(f"{len(plans)} synthetic plans in {time.perf_counter() - t0:.1f} s", flush=True)
    segs = [random_segment(inp, rng) for _ in range(n_segments)]
    tables = {a: inp.G for a in inp.robot.arm_names}
    out: dict[str, Any] = {}
    for planner in planners:
        params = replace(inp.cfg.motion, planner=planner)
        times, ok, valid, by_shape, causes = [], 0, 0, {s: [] for s in SHAPES}, {}
        for k, (shape, steps, init, goal) in enumerate(plans):
            res = plan_motion(inp.robot, obj, steps, params, seed=k)
            times.append(res.time_s)
            by_shape[shape].append(res.time_s)
            if res.success:
                ok += 1
                assert res.trajectory is not None
                v = validate(
                    inp.robot,
                    obj,
                    res.trajectory,
                    tables,
                    inp.mesh.mesh.vertices,
                    inp.placements,
                    init,
                    goal,
                    motion=params,
                    object_faces=inp.mesh.mesh.faces,  # the tube's own shape, not its hull
                )
                valid += v.ok
                if not v.ok:
                    print(f"  {planner} plan {k} ({shape}) rejected: {v.reasons[0]}", flush=True)
            else:
                causes[res.cause] = causes.get(res.cause, 0) + 1
        seg_t, seg_ok = [], 0
        for k, seg in enumerate(segs):
            r = plan_segment(inp.robot, obj, seg, params, segment_seed(seed, k))
            seg_t.append(r.time_s)
            seg_ok += r.ok
        out[planner] = {
            "median_motion_s": round(float(np.median(times)), 4),
            "p90_motion_s": round(float(np.percentile(times, 90)), 4),
            "success_rate": round(valid / len(plans), 4),
            "planned_rate": round(ok / len(plans), 4),
            "validated_of_planned": round(valid / max(ok, 1), 4),
            "replans_per_task": 0.0,
            "median_motion_s_by_shape": {
                s: round(float(np.median(v)), 4) for s, v in by_shape.items()
            },
            "failures_by_cause": causes,
            "segments": {
                "n": len(segs),
                "median_s": round(float(np.median(seg_t)), 4),
                "p90_s": round(float(np.percentile(seg_t, 90)), 4),
                "success_rate": round(seg_ok / len(segs), 4),
            },
        }
        print(planner, json.dumps(out[planner]), flush=True)
    out["source"] = (
        f"synthetic: {len(plans)} plans ({', '.join(SHAPES)} in turn) from random table and "
        f"hand-over poses, and {len(segs)} random right-arm segments; no graph search, so no "
        "replanning; rerun on the queries stage's plans"
    )
    return out


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--robot", default="nextage")
    ap.add_argument("--object", default="ttube")
    ap.add_argument("--plans", type=int, default=30)
    ap.add_argument("--segments", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--processed", type=Path, default=ROOT / "data/processed")
    ap.add_argument("--scale", default="default")
    ap.add_argument("--planners", nargs="+", default=list(PLANNERS), choices=PLANNERS)
    args = ap.parse_args()
    if args.smoke:
        args.plans, args.segments, args.scale, args.planners = 1, 1, "smoke", ["rrtconnect"]
        args.processed = smoke_data(("mesh", "grasps", "placements"))
    bench = Bench("motion", args)
    key = f"{args.robot}/{args.object}"
    result = run(
        args.robot,
        args.object,
        args.plans,
        args.segments,
        args.seed,
        args.processed,
        args.scale,
        args.planners,
    )
    bench.write({key: result}, merge=True)


if __name__ == "__main__":
    main()
