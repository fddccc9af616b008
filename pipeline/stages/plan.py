"""``plan`` stage: plan one task and print it.

    python -m pipeline stage=plan robot=nextage object=ttube \\
        task.init=[0,0.40,-0.10,0.0] task.goal=[1,0.45,0.12,1.57] task.planner=auto

A task pose is ``[placement_id, x, y, yaw]`` (metres, radians, world frame), anywhere on the
table. ``task.planner``: single | dual | auto; ``task.condition``: ir-gr | il-gl | ir-gl | il-gr
or null (any arms). Reads the graph (``graph/<robot>/<object>``), the placements, the grasps
and their table clearance (``poses``), the table and hand-over poses; computes G_i and G_g online
and searches. Prints the plan (pick / transfer / regrasp / hand-over / place, arm, grasp, pose)
and writes ``data/processed/plan/<robot>/<object>/plan.parquet``.

Outcomes: a plan (exit 0); no plan (``no plan: <reason>`` on stdout, exit 0: an unreachable task
is data, not an error; an older ``plan.parquet`` is removed so none is mistaken for this task's);
a bad task (placement id out of range, pose off the table, unknown planner/condition): one line
``error: ...`` and exit 2.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import polars as pl

from pipeline import io, schemas
from pipeline.config import Config, TableConfig
from pipeline.errors import ConfigError
from pipeline.feasibility.grips import KeyPoseParams
from pipeline.regrasp.contract import SearchGraph
from pipeline.regrasp.partial import (
    ObjectGrasps,
    TaskPlan,
    TaskPose,
    partial_graph,
    solve,
    step_poses,
)
from pipeline.regrasp.search import CONDITIONS
from pipeline.regrasp.steps import Step, format_plan
from pipeline.regrasp.super_graph import ARM_NAMES
from pipeline.robot.gripper import Gripper
from pipeline.robot.robot import Robot
from pipeline.robots import load_robot
from pipeline.stages.common import load_mesh_outputs, processed_dir
from pipeline.stages.graph import load_search_graphs
from pipeline.stages.poses import robot_gripper

log = logging.getLogger(__name__)
PLANNERS = ("single", "dual", "auto")


@dataclass
class OnlineInputs:
    """Everything online planning of one robot x object needs, loaded once."""

    robot: Robot
    graphs: dict[str, SearchGraph]
    obj: ObjectGrasps
    params: KeyPoseParams
    table: TableConfig
    pose_T: np.ndarray  # (n, 4, 4) the graph's table poses (poses.world_T_obj)
    handover_T: np.ndarray  # (h, 4, 4) hand-over poses


def load_online(cfg: Config) -> OnlineInputs:
    """Read the graph and the small upstream tables; build the robot with the object."""
    assert cfg.robot is not None and cfg.object is not None
    robot_name, name = cfg.robot.name, cfg.object.name
    gripper = Gripper.from_config(robot_gripper(cfg.robot))
    graphs = load_search_graphs(cfg, robot_name, name)
    pdir = processed_dir(cfg, "poses", robot_name, name)
    poses = io.read_table(pdir / "poses.parquet", "poses")
    pg = io.read_table(pdir / "placement_grasps.parquet", "placement_grasps")
    placements = io.read_table(
        processed_dir(cfg, "placements", name) / "placements.parquet", "placements"
    )
    grasps = io.read_table(
        processed_dir(cfg, "grasps", gripper.name, name) / "grasps.parquet", "grasps"
    )
    hposes = io.read_table(
        processed_dir(cfg, "handover", robot_name, name) / "handover_poses.parquet",
        "handover_poses",
    )
    accessible = np.zeros((placements.height, grasps.height), dtype=bool)
    ok = pg.filter(pl.col("status") == "ok")
    accessible[ok["placement_id"].to_numpy(), ok["grasp_id"].to_numpy()] = True
    jaw = grasps["jaw_width_m"].to_numpy()
    obj = ObjectGrasps(
        name=name,
        table_T_obj=placements["table_T_obj"].to_numpy().reshape(-1, 4, 4),
        obj_T_grasp=grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4),
        jaw_m=jaw,
        open_jaw_m=np.minimum(jaw + gripper.clearance_m, gripper.stroke_max_m),
        accessible=accessible,
        table_height_m=cfg.robot.table.height_m,
    )
    robot = load_robot(cfg.robot)
    robot.add_object(name, load_mesh_outputs(cfg, name).parts)
    params = KeyPoseParams(cfg.ikcd.pregrasp_m, cfg.ikcd.lift_m, cfg.ikcd.ik_attempts)
    warm_up(robot, obj, params, cfg.robot.table.center_xy_m)
    return OnlineInputs(
        robot=robot,
        graphs=graphs,
        obj=obj,
        params=params,
        table=cfg.robot.table,
        pose_T=poses["world_T_obj"].to_numpy().reshape(-1, 4, 4),
        handover_T=hposes["world_T_obj"].to_numpy().reshape(-1, 4, 4),
    )


def warm_up(robot: Robot, obj: ObjectGrasps, params: KeyPoseParams, xy: list[float]) -> None:
    """One tiny IK + collision call per arm, so that the robot's lazily built collision pools
    and IK tables are not billed to the first task's online time."""
    for pid in np.flatnonzero(obj.accessible.any(axis=1))[:1]:
        g = np.flatnonzero(obj.accessible[pid])[:8]
        tiny = replace(obj, accessible=np.isin(np.arange(obj.accessible.shape[1]), g)[None])
        pose = TaskPose(0, float(xy[0]), float(xy[1]), 0.0)
        partial_graph(robot, replace(tiny, table_T_obj=obj.table_T_obj[[pid]]), pose, params)


def table_bounds(table: TableConfig, margin_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) xy corners of the table top inset by ``margin_m``: (2,) each, metres."""
    centre, half = np.asarray(table.center_xy_m), np.asarray(table.size_xy_m) / 2.0 - margin_m
    return centre - half, centre + half


def parse_task_pose(
    values: list[float] | None, which: str, n_placements: int, table: TableConfig
) -> TaskPose:
    """``task.<which>`` as a TaskPose; a :class:`ConfigError` naming what is wrong."""
    if values is None:
        raise ConfigError(f"task.{which} is not set; give task.{which}=[placement_id,x,y,yaw]")
    if len(values) != 4 or not all(math.isfinite(float(v)) for v in values):
        raise ConfigError(f"task.{which}={list(values)}: expected [placement_id, x, y, yaw]")
    pid, x, y, yaw = (float(v) for v in values)
    if pid != int(pid) or not 0 <= pid < n_placements:
        raise ConfigError(f"task.{which}: placement id {pid:g} is not one of 0..{n_placements - 1}")
    lo, hi = table_bounds(table)
    if not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]):
        raise ConfigError(
            f"task.{which}: ({x}, {y}) m is off the table, x in [{lo[0]:.3f}, {hi[0]:.3f}], "
            f"y in [{lo[1]:.3f}, {hi[1]:.3f}]"
        )
    return TaskPose(int(pid), x, y, yaw)


def check_planner(planner: str, condition: str | None) -> None:
    if planner not in PLANNERS:
        raise ConfigError(f"unknown planner '{planner}'; planners are: {', '.join(PLANNERS)}")
    if condition is not None and condition not in CONDITIONS:
        valid = ", ".join(CONDITIONS)
        raise ConfigError(f"unknown condition '{condition}'; conditions are: {valid}, null")


def steps_frame(steps: tuple[Step, ...] | list[Step], world_T_obj: np.ndarray) -> pl.DataFrame:
    """The ``plan`` table of a plan's steps; world_T_obj (k, 4, 4) the object pose at each."""
    cols = schemas.PLAN.columns
    names = np.array(ARM_NAMES)

    def ids(values: list[int]) -> pl.Series:
        return pl.Series(values, dtype=pl.Int32)

    return pl.DataFrame(
        {
            "step": ids(list(range(len(steps)))),
            "kind": [s.kind for s in steps],
            "arm": [str(names[s.arm]) for s in steps],
            "grasp_id": ids([s.grasp_id for s in steps]),
            "at": [s.at for s in steps],
            "pose_id": ids([s.pose_id for s in steps]),
            "handover_id": ids([s.handover_id for s in steps]),
            "next_arm": pl.Series(
                [str(names[s.next_arm]) if s.next_arm >= 0 else None for s in steps],
                dtype=pl.String,
            ),
            "next_grasp_id": ids([s.next_grasp_id for s in steps]),
            "world_T_obj": pl.Series(
                np.asarray(world_T_obj).reshape(-1, 4, 4), dtype=cols["world_T_obj"]
            ),
        },
        schema=cols,
    )


def summary(tp: TaskPlan) -> str:
    """One line: planner, condition, counts, arms, cost."""
    r = tp.result
    head = f"{tp.planner} planner, condition {tp.condition or 'any'}"
    if not r.success:
        return f"{head}: no plan"
    arms = "+".join(ARM_NAMES[a] for a in r.arms_used)
    return (
        f"{head}: {r.n_regrasp} table regrasp(s), {r.n_handover} hand-over(s), arms {arms}, "
        f"cost {r.path_cost:.3f}"
    )


def timing_line(t: dict[str, float]) -> str:
    return (
        f"online {t['online_s']:.3f} s: IK,CD(G_i) {t['ikcd_init_s']:.3f} s, IK,CD(G_g) "
        f"{t['ikcd_goal_s']:.3f} s, SG {t['sg_s'] * 1e3:.1f} ms, "
        f"search {t['search_s'] * 1e3:.1f} ms"
    )


def plan_path(cfg: Config, robot: str, obj: str) -> Path:
    return processed_dir(cfg, "plan", robot, obj) / "plan.parquet"


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    task = cfg.task
    check_planner(task.planner, task.condition)
    inputs = load_online(cfg)
    init = parse_task_pose(task.init, "init", inputs.obj.n_placements, inputs.table)
    goal = parse_task_pose(task.goal, "goal", inputs.obj.n_placements, inputs.table)
    gi = partial_graph(inputs.robot, inputs.obj, init, inputs.params)
    gg = partial_graph(inputs.robot, inputs.obj, goal, inputs.params)
    tp = solve(inputs.graphs, gi, gg, task.planner, task.condition)
    out = plan_path(cfg, cfg.robot.name, cfg.object.name)
    print(f"task {cfg.robot.name}/{cfg.object.name}: from {init.describe()} to {goal.describe()}")
    print(
        f"G_i: {gi.count(0)} right / {gi.count(1)} left grasps; "
        f"G_g: {gg.count(0)} right / {gg.count(1)} left grasps"
    )
    print(summary(tp))
    if not tp.success:
        print(f"no plan: {tp.reason}")
        print(timing_line(tp.timings))
        out.unlink(missing_ok=True)
        return
    print(format_plan(tp.steps))
    print(timing_line(tp.timings))
    poses = step_poses(tp.steps, gi.world_T_obj, gg.world_T_obj, inputs.pose_T, inputs.handover_T)
    meta = {
        "robot": cfg.robot.name,
        "object": cfg.object.name,
        "init": list(task.init or []),
        "goal": list(task.goal or []),
        "planner": task.planner,
        "condition": task.condition,
        "n_regrasp": tp.result.n_regrasp,
        "n_handover": tp.result.n_handover,
        "path_cost": tp.result.path_cost,
        "timings": tp.timings,
    }
    io.write_table(steps_frame(tp.steps, poses), "plan", out, meta)
    print(f"wrote {out}")
