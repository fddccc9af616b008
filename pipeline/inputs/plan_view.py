"""One plan's trajectory and its scene, as the views of a plan draw it (``render``, ``view``).

:func:`load_plan` selects a trajectory of the ``queries`` stage by ``render.task_id /
planner / condition`` and returns a :class:`~pipeline.report.scene.PlanView`: the robot, the
low-poly scene model with the object's mesh, the trajectory, and the task's start and goal
poses (from ``tasks`` when it has the task, else the trajectory's first and last object
poses), and when the timed plan is at each waypoint (its time law, :mod:`pipeline.motion.timing`,
so that the views play it in real time). Reads through :mod:`pipeline.catalog`; draws nothing.
"""

from __future__ import annotations

import numpy as np
import polars as pl

from pipeline import catalog
from pipeline.config import Config
from pipeline.errors import ConfigError, InputError
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.robot import load_robot
from pipeline.inputs.scene import load_scene, robot_in_scene
from pipeline.motion.timing import robot_limits, waypoint_times
from pipeline.motion.validator.trajectory import trajectory_from_frame
from pipeline.report.scene import PlanView, SceneModel


def load_plan(cfg: Config) -> PlanView:
    """The trajectory selected by ``render.task_id / planner / condition``, robot and meshes."""
    assert cfg.robot is not None and cfg.object is not None
    r, obj, sel = cfg.robot.name, cfg.object.name, cfg.render
    df = catalog.read(cfg, "trajectories")
    task_id, mine = chosen_trajectory(cfg, df, sel.task_id, sel.planner, sel.condition, "render")
    condition = str(mine["condition"][0])
    robot = load_robot(cfg.robot, cfg.gripper)
    assert robot.table is not None
    robot = robot_in_scene(robot, load_scene(cfg, robot.table))  # scene=...: its obstacles drawn
    traj = trajectory_from_frame(mine, robot.arm_names)
    init, goal = traj.world_T_obj[0], traj.world_T_obj[-1]
    if catalog.path(cfg, "tasks").exists():
        row = catalog.read(cfg, "tasks").filter(pl.col("task_id") == task_id)
        if len(row):
            init = np.asarray(row["init_world_T_obj"].to_list()[0], dtype=np.float64)
            goal = np.asarray(row["goal_world_T_obj"].to_list()[0], dtype=np.float64)
    model = SceneModel(robot, load_mesh_outputs(cfg, obj).mesh)
    label = (
        f"{r}_{obj}_task{task_id}_{sel.planner}_{condition}"
        if sel.task_id is not None
        else f"{r}_{obj}_example"
    )
    m = cfg.motion
    try:  # the plan's own time law: the views play it in real time
        limits = robot_limits(robot, m.velocity_rad_s, m.acceleration_rad_s2, m.gripper_speed_m_s)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    return PlanView(robot, model, traj, init, goal, label, waypoint_times(traj, limits))


def chosen_trajectory(
    cfg: Config,
    df: pl.DataFrame,
    task_id: int | None,
    planner: str,
    condition: str | None,
    section: str,
) -> tuple[int, pl.DataFrame]:
    """(task id, rows) of the trajectory ``<section>.task_id / planner / condition`` selects
    (task None: :func:`example_task`); an :class:`InputError` naming the plans there are when
    there is none."""
    task = task_id if task_id is not None else example_task(df, planner)
    mine = select_trajectory(df, task, planner, condition)
    if mine.is_empty():
        have = df.select("task_id", "planner", "condition").unique().sort(pl.all()).rows()
        listed = ", ".join(f"{t}/{p}/{c}" for t, p, c in have[:20]) or "none"
        raise InputError(
            f"{catalog.path(cfg, 'trajectories')}: no validated trajectory for task {task}, "
            f"planner '{planner}', condition '{condition or 'any'}'; give {section}.task_id, "
            f"{section}.planner, {section}.condition of one of (task/planner/condition): {listed}"
        )
    return task, mine


def select_trajectory(
    df: pl.DataFrame, task_id: int, planner: str, condition: str | None
) -> pl.DataFrame:
    """The rows of one trajectory: ``condition``, or the first condition (sorted) with rows;
    empty when there is none."""
    mine = df.filter((pl.col("task_id") == task_id) & (pl.col("planner") == planner))
    if condition is not None:
        mine = mine.filter(pl.col("condition") == condition)
    if mine.is_empty():
        return mine
    first = sorted(mine["condition"].unique().to_list())[0]
    return mine.filter(pl.col("condition") == first)


def example_task(df: pl.DataFrame, planner: str) -> int:
    """The task to show when none is named: the first whose plan has a hand-over, else the
    first with the most steps (-1 when there is no trajectory at all)."""
    mine = df.filter(pl.col("planner") == planner)
    if mine.is_empty():
        return -1
    per_task = (
        mine.group_by("task_id")
        .agg(
            (pl.col("kind") == "handover").any().alias("handover"),
            pl.col("step").max().alias("steps"),
        )
        .sort(["handover", "steps", "task_id"], descending=[True, True, False])
    )
    return int(per_task["task_id"][0])
