"""``render`` stage: a keyframe strip PNG and an animated GIF of one plan's trajectory.

``python -m pipeline stage=render robot=nextage object=ttube render.task_id=3
[render.planner=auto] [render.condition=ir-gl]`` reads
``data/processed/queries/<robot>/<object>/trajectories.parquet`` (and ``tasks.parquet`` for the
initial and goal poses when present; else the trajectory's first and last object poses) and
writes ``reports/figures/plans/<robot>_<object>_task<id>_<planner>_<condition>.png`` and
``.gif``: the robot drawn from its collision shapes, the table, the scene's obstacles, the object
(gold), its start pose in red and its goal pose in green, the right arm blue and the left purple;
per keyframe (GIF frame) the workspace and a close-up on the object and the grippers at it, and
a legend (:mod:`pipeline.report.strips`). Without ``render.task_id`` the files are
``<robot>_<object>_example.*``. ``render.dpi`` sets the PNG's resolution; the GIF's frames are
drawn at 100 dpi.
"""

from __future__ import annotations

import logging
from pathlib import Path

import imageio.v3 as iio
import numpy as np
from matplotlib.figure import Figure

from pipeline import catalog, io
from pipeline.config import Config
from pipeline.inputs.plan_view import load_plan
from pipeline.report.scene import PlanView
from pipeline.report.strips import animation_frames, keyframe_rows, strip_figure
from pipeline.timing import timed

log = logging.getLogger(__name__)


def compute(view: PlanView, n_keyframes: int, n_frames: int) -> tuple[Figure, np.ndarray]:
    """The keyframe strip and the animation's RGB frames (n, h, w, 3) uint8."""
    strip = strip_figure(view, keyframe_rows(view.traj, n_keyframes))
    return strip, animation_frames(view, n_frames)


def frame_ms(view: PlanView, n_frames: int, fps: float) -> float:
    """How long the GIF shows each frame (ms): the plan's duration over the frames (real time;
    the frames are evenly spread in time), or 1000 / ``fps`` for a view without times."""
    T = view.duration_s
    return 1000.0 * T / max(n_frames, 1) if T else 1000.0 / fps


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    scene = catalog.scene_key(cfg)  # another cell's plans: their figures go beside, by scene
    key = (cfg.robot.name, catalog.scene_object(cfg))
    p = cfg.render
    with timed(cfg, "render", *key, task_id=-1 if p.task_id is None else p.task_id) as info:
        view = load_plan(cfg)
        strip, frames = compute(view, p.n_keyframes, p.gif_frames)
        out = Path(cfg.paths.reports, *(("scenes", scene) if scene else ()), "figures", "plans")
        png, gif = out / f"{view.label}.png", out / f"{view.label}.gif"
        with io.atomic_path(png) as tmp:
            strip.savefig(tmp, format="png", dpi=p.dpi)
        with io.atomic_path(gif) as tmp:
            ms = frame_ms(view, len(frames), p.fps)
            iio.imwrite(tmp, frames, extension=".gif", duration=ms, loop=0)
        info.update(rows=len(view.traj), png=str(png), gif=str(gif))
    log.info("render: wrote %s and %s", png, gif)
