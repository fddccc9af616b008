"""``render`` stage: a keyframe strip PNG and an animated GIF of one plan's trajectory.

``python -m pipeline stage=render robot=nextage object=ttube render.task_id=3
[render.planner=auto] [render.condition=ir-gl]`` reads
``data/processed/queries/<robot>/<object>/trajectories.parquet`` (and ``tasks.parquet`` for the
initial and goal poses when present; else the trajectory's first and last object poses) and
writes ``reports/figures/plans/<robot>_<object>_task<id>_<planner>_<condition>.png`` and
``.gif``: the robot drawn from its collision shapes, the table, the object (gold), its start pose
in red and its goal pose in green, as in the paper's figures.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import polars as pl  # noqa: E402

from pipeline import io  # noqa: E402
from pipeline.config import Config  # noqa: E402
from pipeline.errors import InputError  # noqa: E402
from pipeline.motion.validate import Trajectory, trajectory_from_frame  # noqa: E402
from pipeline.report.scene import SceneModel, draw, scene_limits, states_along  # noqa: E402
from pipeline.robot.robot import Robot  # noqa: E402
from pipeline.robots import load_robot  # noqa: E402
from pipeline.stages.common import load_mesh_outputs, processed_dir, timed  # noqa: E402

log = logging.getLogger(__name__)
GHOST_ALPHA = {"start": 0.35, "goal": 0.35, "table": 0.9}
VIEW = {"elev": 28.0, "azim": 22.0}


@dataclass
class PlanView:
    """What the views draw: one plan's trajectory and the scene around it."""

    robot: Robot
    model: SceneModel
    traj: Trajectory
    world_T_init: np.ndarray
    world_T_goal: np.ndarray
    label: str  # "<robot>_<object>_task<id>_<planner>_<condition>"


def load_plan(cfg: Config) -> PlanView:
    """The trajectory selected by ``render.task_id / planner / condition``, robot and meshes."""
    assert cfg.robot is not None and cfg.object is not None
    r, obj, sel = cfg.robot.name, cfg.object.name, cfg.render
    d = processed_dir(cfg, "queries", r, obj)
    df = io.read_table(d / "trajectories.parquet", "trajectories")
    task_id = sel.task_id if sel.task_id is not None else example_task(df, sel.planner)
    mine = df.filter((pl.col("task_id") == task_id) & (pl.col("planner") == sel.planner))
    if sel.condition is not None:
        mine = mine.filter(pl.col("condition") == sel.condition)
    if mine.is_empty():
        have = df.select("task_id", "planner", "condition").unique().sort(pl.all()).rows()
        listed = ", ".join(f"{t}/{p}/{c}" for t, p, c in have[:20]) or "none"
        raise InputError(
            f"{d / 'trajectories.parquet'}: no trajectory for task {task_id}, planner "
            f"'{sel.planner}', condition '{sel.condition or 'any'}'; (task/planner/condition) "
            f"with one: {listed}"
        )
    condition = sorted(mine["condition"].unique().to_list())[0]
    mine = mine.filter(pl.col("condition") == condition)
    robot = load_robot(cfg.robot)
    traj = trajectory_from_frame(mine, robot.arm_names)
    init, goal = traj.world_T_obj[0], traj.world_T_obj[-1]
    tasks = d / "tasks.parquet"
    if tasks.exists():
        row = io.read_table(tasks, "tasks").filter(pl.col("task_id") == task_id)
        if len(row):
            init = np.asarray(row["init_world_T_obj"].to_list()[0], dtype=np.float64)
            goal = np.asarray(row["goal_world_T_obj"].to_list()[0], dtype=np.float64)
    model = SceneModel(robot, load_mesh_outputs(cfg, obj).mesh)
    label = (
        f"{r}_{obj}_task{task_id}_{sel.planner}_{condition}"
        if sel.task_id is not None
        else f"{r}_{obj}_example"
    )
    return PlanView(robot, model, traj, init, goal, label)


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


def keyframe_rows(traj: Trajectory, n: int) -> np.ndarray:
    """Up to n rows: the first, the state after every grasp and release, the last; evenly
    thinned when there are more, filled with evenly spaced rows when fewer."""
    after = (np.isin(traj.kind, ("grasp", "release"))) & (traj.index == 1)
    rows = np.unique(np.r_[0, np.flatnonzero(after), len(traj) - 1])
    if len(rows) > n:
        rows = rows[np.unique(np.linspace(0, len(rows) - 1, n).round().astype(int))]
    elif len(rows) < n:
        fill = np.unique(np.linspace(0, len(traj) - 1, n + 2).round().astype(int))
        extra = [r for r in fill if r not in rows][: n - len(rows)]
        rows = np.unique(np.r_[rows, extra])
    return rows.astype(int)


def _jaws(view: PlanView, jaw: np.ndarray) -> dict[str, float]:
    return {a: float(jaw[k]) for k, a in enumerate(view.traj.arm_names)}


def draw_strip(view: PlanView, rows: np.ndarray, path: Path, dpi: int) -> None:
    """One 3-D panel per keyframe row, numbered, with the segment kind and moving arm."""
    t, limits = view.traj, scene_limits(view.model, view.traj)
    ghosts = {"start": view.world_T_init, "goal": view.world_T_goal}
    fig = plt.figure(figsize=(2.9 * len(rows), 3.3))
    for k, i in enumerate(rows):
        ax = fig.add_subplot(1, len(rows), k + 1, projection="3d")
        parts = view.model.parts(t.q[i], _jaws(view, t.jaw_m[i]), t.world_T_obj[i], ghosts)
        draw(ax, parts, limits, GHOST_ALPHA)
        ax.view_init(**VIEW)
        who = t.arm[i] if t.arm[i] != "none" else t.attached[i]
        ax.set_title(f"({k + 1}) {t.kind[i]} [{who}]", fontsize=9, y=0.92)
    fig.suptitle(
        f"{view.label}: {t.segment.max() + 1} segments, {len(t)} waypoints "
        "(start pose red, goal green)",
        fontsize=10,
    )
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.9, wspace=0.0)
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)
    plt.close(fig)


def write_gif(view: PlanView, n_frames: int, fps: int, path: Path, dpi: int) -> int:
    """An animated GIF of ``n_frames`` evenly timed states; returns the frame count."""
    import imageio.v3 as iio

    t, limits = view.traj, scene_limits(view.model, view.traj)
    st = states_along(view.robot, t, n_frames)
    ghosts = {"start": view.world_T_init, "goal": view.world_T_goal}
    fig = plt.figure(figsize=(4.4, 4.0))
    frames = []
    for k in range(len(st.q)):
        fig.clf()
        ax = fig.add_subplot(1, 1, 1, projection="3d")
        parts = view.model.parts(st.q[k], _jaws(view, st.jaw[k]), st.world_T_obj[k], ghosts)
        draw(ax, parts, limits, GHOST_ALPHA)
        ax.view_init(**VIEW)
        i = int(st.row[k])
        ax.set_title(f"{view.label}\nsegment {t.segment[i]}: {t.kind[i]}", fontsize=8)
        fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.9)
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())  # type: ignore[attr-defined]
    plt.close(fig)
    with io.atomic_path(path) as tmp:
        iio.imwrite(tmp, np.stack(frames), extension=".gif", duration=1000.0 / fps, loop=0)
    return len(frames)


def compute(view: PlanView, out_dir: Path, n_keyframes: int, n_frames: int, fps: int, dpi: int):
    """Write ``<label>.png`` (keyframe strip) and ``<label>.gif``; returns both paths."""
    png, gif = out_dir / f"{view.label}.png", out_dir / f"{view.label}.gif"
    draw_strip(view, keyframe_rows(view.traj, n_keyframes), png, dpi)
    write_gif(view, n_frames, fps, gif, dpi)
    return png, gif


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    key = (cfg.robot.name, cfg.object.name)
    with timed(cfg, "render", *key, task_id=cfg.render.task_id or -1) as info:
        view = load_plan(cfg)
        out = Path(cfg.paths.reports, "figures", "plans")
        p = cfg.render
        png, gif = compute(view, out, p.n_keyframes, p.gif_frames, p.fps, p.dpi)
        info.update(rows=len(view.traj), png=str(png), gif=str(gif))
    log.info("render: wrote %s and %s", png, gif)
