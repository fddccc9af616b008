"""``plan`` tool: plan one task, print it and draw it.

    python -m pipeline stage=plan robot=nextage object=ttube \\
        task.init=[0,0.40,-0.10,0.0] task.goal=[1,0.45,0.12,1.57] task.planner=auto

A task pose is ``[placement_id, x, y, yaw]`` (metres, radians, world frame), anywhere on the
table. ``task.planner``: single | dual | auto; ``task.condition``: ir-gr | il-gl | ir-gl | il-gr
or null (any arms). Reads the graph (``graph/<robot>/<object>``), the placements, the grasps
and their table clearance (``poses``), the table and hand-over poses, and solves the task as the
``queries`` stage solves each of its tasks (:func:`pipeline.online.solve.solve`): G_i and G_g
online, the search, and with ``task.motion`` (on by default) the motion of the plan (Alg. 1:
a blocked segment removes its edge and the graph is searched again) and its validation; with it
off and a scene with obstacles, the plan's grips are checked against them instead.

Prints the plan (pick / transfer / regrasp / hand-over / place, arm, grasp, pose), the online
timings and the motion's verdict (and the plan Alg. 1 ended with, when it replanned), and writes
``data/processed/plan/<robot>/<object>/<task>/``: ``plan.parquet`` (the executed plan's steps)
and, for a validated trajectory, ``plan.png`` (its keyframe strip, drawn as the ``render``
stage draws one: :mod:`pipeline.report.strips`, ``render.n_keyframes`` and ``render.dpi``).
``<task>`` names the task (:func:`task_key`: planner, condition, both poses, and the scene
unless empty), so planning another task never overwrites this one's outputs, and planning the
same task again replaces them.

Outcomes: a plan (exit 0); no plan (``no plan: <reason>`` on stdout, exit 0: an unreachable task,
or one whose object touches the robot at rest at either pose, is data, not an error; the task's
older outputs are removed so none is mistaken for this run's); a bad task (placement id out of
range, pose off the table, unknown planner/condition): one line ``error: ...`` and exit 2.
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import trimesh

from pipeline import catalog, io
from pipeline.columns import steps_frame
from pipeline.config import Config, TaskConfig
from pipeline.errors import ConfigError
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.online import OnlineInputs, grip_index, load_online
from pipeline.inputs.scene import blocking_obstacle
from pipeline.motion.timing import (
    TimedTrajectory,
    joint_names,
    joint_trajectory,
    robot_limits,
    time_trajectory,
    trajectory_csv,
)
from pipeline.motion.validator.dynamics import timing_reasons
from pipeline.motion.validator.trajectory import Trajectory
from pipeline.online.search import TaskPlan, step_poses
from pipeline.online.solve import MotionInputs, Row, Solved, solve
from pipeline.online.tasks import Task, table_bounds
from pipeline.regrasp.search import PlanResult
from pipeline.regrasp.steps import format_plan
from pipeline.regrasp.task_graphs import TaskPose, rest_failure
from pipeline.report.scene import PlanView, SceneModel
from pipeline.report.strips import keyframe_rows, strip_figure
from pipeline.robot.collision_scene import TableSpec
from pipeline.robot.robot import Robot
from pipeline.vocab import ARM_NAMES, CONDITIONS, PLANNERS, START_IN_COLLISION

log = logging.getLogger(__name__)


def parse_task_pose(
    values: list[float] | None, which: str, n_placements: int, table: TableSpec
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


def task_key(task: TaskConfig, scene: str = "empty") -> str:
    """The folder of a task's outputs: ``<planner>_<condition|any>_<init>_to_<goal>`` with a
    pose as ``<placement>_<x>_<y>_<yaw>`` (shortest round-trip decimals), then ``_in_<scene>``
    unless the scene is empty; e.g. ``auto_ir-gl_3_0.4_-0.1_0.0_to_2_0.45_0.12_1.57``."""

    def pose(values: list[float] | None) -> str:
        pid, *rest = values or [0.0, 0.0, 0.0, 0.0]
        return "_".join([str(int(pid)), *(repr(float(v)) for v in rest)])

    key = f"{task.planner}_{task.condition or 'any'}_{pose(task.init)}_to_{pose(task.goal)}"
    return key if scene == "empty" else f"{key}_in_{scene}"


def summary(tp: TaskPlan | PlanResult, planner: str, condition: str | None) -> str:
    """One line: planner, condition, counts, arms, cost."""
    r = tp.result if isinstance(tp, TaskPlan) else tp
    head = f"{planner} planner, condition {condition or 'any'}"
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


def motion_line(row: Row) -> str:
    """One line: the motion's verdict (validated, replans, duration, clearance) or its failure."""
    m = row.motion
    assert m is not None
    out = m.outcome
    if not m.success:
        return f"motion: {row.failure()}"
    assert out.motion is not None and out.motion.trajectory is not None and m.validation
    traj = out.motion.trajectory
    return (
        f"motion: validated, {out.n_replans} replan(s), {traj.segment.max() + 1} segments, "
        f"{len(traj)} waypoints, planned in {out.motion_s:.2f} s; "
        f"clearance {m.validation.min_clearance_m * 1e3:.1f} mm"
    )


def blocked(inputs: OnlineInputs, init: TaskPose, goal: TaskPose) -> str | None:
    """Why the task cannot start or end (an obstacle at a pose, the object touching the robot
    at rest), or None."""
    if inputs.scene is not None and inputs.scene.obstacles:
        for name, pose in (("initial", init), ("goal", goal)):
            hit = blocking_obstacle(inputs.scene, inputs.parts, inputs.obj.world_T_obj(pose))
            if hit is not None:
                return f"{name} pose blocked by {hit}"
    T_init, T_goal = (inputs.obj.world_T_obj(p) for p in (init, goal))
    failure = rest_failure(inputs.robot, inputs.obj.name, T_init, T_goal)
    if failure is not None:  # every plan starts and ends at rest: no motion could
        name = "initial" if failure == START_IN_COLLISION else "goal"
        return f"the object at the {name} pose touches the robot at rest"
    return None


def solve_task(cfg: Config, inputs: OnlineInputs, task: Task) -> tuple[Solved, trimesh.Trimesh]:
    """The task solved with ``cfg.task.planner`` (and its motion with ``task.motion``); the
    object's mesh, for drawing."""
    assert cfg.object is not None
    scene = inputs.scene is not None and bool(inputs.scene.obstacles)
    mesh = load_mesh_outputs(cfg, cfg.object.name).mesh
    index = grip_index(cfg, inputs) if cfg.task.motion or scene else None
    motion = None
    if cfg.task.motion and index is not None:
        vertices = np.asarray(mesh.vertices, dtype=np.float64)
        motion = MotionInputs(index, cfg.motion, vertices, np.asarray(mesh.faces, np.int64))
    planners = [cfg.task.planner]
    solved = solve(task, inputs, inputs.graphs, planners, motion, cfg.seed, index=index)
    return solved, mesh


def draw(
    cfg: Config, inputs: OnlineInputs, solved: Solved, mesh: trimesh.Trimesh, png: Path, label: str
) -> None:
    """The keyframe strip of the validated trajectory of ``solved``'s row (as ``render``)."""
    row = solved.rows[0]
    assert row.motion is not None and row.motion.outcome.motion is not None
    traj = row.motion.outcome.motion.trajectory
    assert traj is not None
    T = (solved.init.world_T_obj, solved.goal.world_T_obj)
    view = PlanView(inputs.robot, SceneModel(inputs.robot, mesh), traj, *T, label)
    fig = strip_figure(view, keyframe_rows(traj, cfg.render.n_keyframes))
    with io.atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", dpi=cfg.render.dpi)


def report(row: Row, task: TaskConfig) -> bool:
    """Print the graph plan, the motion's verdict and the executed plan when Alg. 1 changed it;
    whether there is a plan to write."""
    tp = row.plan
    print(summary(tp, task.planner, task.condition))
    if not tp.success:
        print(f"no plan: {tp.reason}")
        print(timing_line(tp.timings))
        return False
    print(format_plan(tp.steps))
    print(timing_line(tp.timings))
    if row.motion is not None:
        print(motion_line(row))
        final = row.final()
        if final.steps != tp.steps:
            print(f"after Alg. 1: {summary(final, task.planner, task.condition)}")
            print(format_plan(final.steps))
    return True


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    task = cfg.task
    check_planner(task.planner, task.condition)
    # one task in one process: all of compute.n_jobs' threads (query_jobs splits the queries')
    inputs = load_online(replace(cfg, compute=replace(cfg.compute, query_jobs=1)))
    assert inputs.robot.table is not None
    init = parse_task_pose(task.init, "init", inputs.obj.n_placements, inputs.robot.table)
    goal = parse_task_pose(task.goal, "goal", inputs.obj.n_placements, inputs.robot.table)
    key = task_key(task, cfg.scene.name)
    out, png = catalog.path(cfg, "plan", task=key), catalog.path(cfg, "plan.png", task=key)
    timed = png.with_name("trajectory.json"), png.with_name("trajectory.csv")
    for p in timed:  # an older run's timing is never left beside this run's plan
        p.unlink(missing_ok=True)
    print(f"task {cfg.robot.name}/{cfg.object.name}: from {init.describe()} to {goal.describe()}")
    why = blocked(inputs, init, goal)
    if why is not None:
        print(f"no plan: {why}")
        out.unlink(missing_ok=True)
        png.unlink(missing_ok=True)
        return
    solved, mesh = solve_task(cfg, inputs, Task(init, goal, task.condition))
    gi, gg, row = solved.init, solved.goal, solved.rows[0]
    if row.blocked is not None and inputs.scene is not None:
        edges = f"{row.blocked} offline graph edges blocked by obstacles"
        print(f"scene '{inputs.scene.name}': {edges}")
    print(
        f"G_i: {gi.count(0)} right / {gi.count(1)} left grasps; "
        f"G_g: {gg.count(0)} right / {gg.count(1)} left grasps"
    )
    if not report(row, task):
        out.unlink(missing_ok=True)
        png.unlink(missing_ok=True)
        return
    write_plan(cfg, inputs, solved, out)
    print(f"wrote {out}")
    if row.motion is not None and row.motion.success:
        draw(cfg, inputs, solved, mesh, png, f"{cfg.robot.name}_{cfg.object.name}_{key}")
        print(f"wrote {png}")
        assert row.motion.outcome.motion is not None
        traj = row.motion.outcome.motion.trajectory
        assert traj is not None
        export_timed(cfg, inputs.robot, traj, *timed)
    else:
        png.unlink(missing_ok=True)


def export_timed(
    cfg: Config, robot: Robot, traj: Trajectory, json_path: Path, csv_path: Path
) -> TimedTrajectory:
    """A validated trajectory timed (:mod:`pipeline.motion.timing`), checked by the validator
    against the URDF's limits (:mod:`pipeline.motion.validator.dynamics`) and written as a
    JointTrajectory-shaped JSON and a CSV; a timing the validator refuses is an error (nothing
    written)."""
    m = cfg.motion
    try:
        limits = robot_limits(robot, m.velocity_rad_s, m.acceleration_rad_s2, m.gripper_speed_m_s)
    except ValueError as exc:  # a limit of zero or less in the config
        raise ConfigError(str(exc)) from None
    timed = time_trajectory(traj, limits, m.timing_dt_s)
    names = joint_names(robot)
    reasons = timing_reasons(robot, timed, traj, names, m)
    if reasons:
        raise RuntimeError(f"the timed plan fails the validator: {reasons[0]}")
    doc = joint_trajectory(timed, names, robot.arm_names)
    with io.atomic_path(json_path) as tmp:
        tmp.write_text(json.dumps(doc))
    with io.atomic_path(csv_path) as tmp:
        tmp.write_text(trajectory_csv(timed, names, robot.arm_names))
    print(
        f"timed: {timed.duration_s:.2f} s to execute ({len(timed.t)} samples every "
        f"{m.timing_dt_s * 1e3:g} ms, within the URDF's velocity and "
        f"{m.acceleration_rad_s2:g} rad/s² limits); wrote {json_path} and {csv_path.name}"
    )
    return timed


def write_plan(cfg: Config, inputs: OnlineInputs, solved: Solved, out: Path) -> None:
    """The executed plan's steps, each with the object's pose, as table ``plan``."""
    assert cfg.robot is not None and cfg.object is not None
    task, row = cfg.task, solved.rows[0]
    final, T = row.final(), (solved.init.world_T_obj, solved.goal.world_T_obj)
    poses = step_poses(final.steps, *T, inputs.pose_T, inputs.handover_T)
    meta = {
        "robot": cfg.robot.name,
        "object": cfg.object.name,
        "init": list(task.init or []),
        "goal": list(task.goal or []),
        "planner": task.planner,
        "condition": task.condition,
        "n_regrasp": final.n_regrasp,
        "n_handover": final.n_handover,
        "path_cost": final.path_cost,
        "timings": row.plan.timings,
    }
    io.write_table(steps_frame(final.steps, poses), "plan", out, meta)
