"""``plan`` stage: plan one task and print it.

    python -m pipeline stage=plan robot=nextage object=ttube \\
        task.init=[0,0.40,-0.10,0.0] task.goal=[1,0.45,0.12,1.57] task.planner=auto

A task pose is ``[placement_id, x, y, yaw]`` (metres, radians, world frame), anywhere on the
table. ``task.planner``: single | dual | auto; ``task.condition``: ir-gr | il-gl | ir-gl | il-gr
or null (any arms). Reads the graph (``graph/<robot>/<object>``), the placements, the grasps
and their table clearance (``poses``), the table and hand-over poses; computes G_i and G_g online
and searches. Prints the plan (pick / transfer / regrasp / hand-over / place, arm, grasp, pose)
and writes ``data/processed/plan/<robot>/<object>/plan.parquet``.

Outcomes: a plan (exit 0); no plan (``no plan: <reason>`` on stdout, exit 0: an unreachable task,
or one whose object touches the robot at rest at either pose, is data, not an error; an older
``plan.parquet`` is removed so none is mistaken for this task's); a bad task (placement id out
of range, pose off the table, unknown planner/condition): one line ``error: ...`` and exit 2.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace

from pipeline import catalog, io
from pipeline.columns import steps_frame
from pipeline.config import Config, TableConfig
from pipeline.errors import ConfigError
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.online import grip_index, load_online, table_bounds
from pipeline.inputs.scene import blocking_obstacle
from pipeline.motion.replanning import search_in_scene
from pipeline.regrasp.partial import (
    TaskPlan,
    TaskPose,
    partial_graphs,
    rest_failure,
    solve,
    step_poses,
)
from pipeline.regrasp.search import graph_key
from pipeline.regrasp.steps import format_plan
from pipeline.vocab import ARM_NAMES, CONDITIONS, PLANNERS, START_IN_COLLISION

log = logging.getLogger(__name__)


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


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    task = cfg.task
    check_planner(task.planner, task.condition)
    inputs = load_online(cfg)
    init = parse_task_pose(task.init, "init", inputs.obj.n_placements, inputs.table)
    goal = parse_task_pose(task.goal, "goal", inputs.obj.n_placements, inputs.table)
    out = catalog.path(cfg, "plan")
    print(f"task {cfg.robot.name}/{cfg.object.name}: from {init.describe()} to {goal.describe()}")
    if inputs.scene is not None and inputs.scene.obstacles:
        parts = load_mesh_outputs(cfg, cfg.object.name).parts
        for name, pose in (("initial", init), ("goal", goal)):
            hit = blocking_obstacle(inputs.scene, parts, inputs.obj.world_T_obj(pose))
            if hit is not None:
                print(f"no plan: {name} pose blocked by {hit}")
                out.unlink(missing_ok=True)
                return
    T_init, T_goal = (inputs.obj.world_T_obj(p) for p in (init, goal))
    failure = rest_failure(inputs.robot, inputs.obj.name, T_init, T_goal)
    if failure is not None:  # every plan starts and ends at rest: no motion could
        name = "initial" if failure == START_IN_COLLISION else "goal"
        print(f"no plan: the object at the {name} pose touches the robot at rest")
        out.unlink(missing_ok=True)
        return
    gi, gg = partial_graphs(inputs.robot, inputs.obj, [init, goal], inputs.params)
    tp = solve(inputs.graphs, gi, gg, task.planner, task.condition)
    if tp.success and inputs.scene is not None and inputs.scene.obstacles:
        key = graph_key(task.planner, task.condition) if task.condition else task.planner
        if task.planner == "single" and task.condition is None:
            key = f"single-{ARM_NAMES[tp.result.arms_used[0]]}"
        res, removed = search_in_scene(
            inputs.robot,
            inputs.obj,
            inputs.graphs[key],
            grip_index(cfg, inputs),
            gi,
            gg,
            tp.result,
            task.condition,
        )
        print(f"scene '{inputs.scene.name}': {removed} offline graph edges blocked by obstacles")
        reason = "" if res.success else f"every plan's grips hit the scene ({res.failure})"
        tp = replace(tp, result=res, reason=reason)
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
