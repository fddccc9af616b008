"""Pictures of one plan: a keyframe strip (one 3-D panel per keyframe) and animation frames.

The robot from its collision shapes, the table, the object (gold), its start pose in red and
its goal pose in green, as in the paper's figures. Pure: a :class:`~pipeline.report.scene.
PlanView` in, a matplotlib figure or an array of RGB frames out; the caller saves them.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pipeline.motion.validate import Trajectory
from pipeline.report.scene import PlanView, draw, scene_limits, states_along

GHOST_ALPHA = {"start": 0.35, "goal": 0.35, "table": 0.9}
VIEW = {"elev": 28.0, "azim": 22.0}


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


def strip_figure(view: PlanView, rows: np.ndarray) -> Figure:
    """One 3-D panel per keyframe row (k,), numbered, with the segment kind and moving arm."""
    t, limits = view.traj, scene_limits(view.model, view.traj)
    fig = Figure(figsize=(2.9 * len(rows), 3.3))
    for k, i in enumerate(rows):
        ax = fig.add_subplot(1, len(rows), k + 1, projection="3d")
        parts = view.model.parts(t.q[i], view.jaws(t.jaw_m[i]), t.world_T_obj[i], view.ghosts)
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
    return fig


def animation_frames(view: PlanView, n_frames: int) -> np.ndarray:
    """``n_frames`` evenly timed states drawn at 4.4 x 4.0 in, 100 dpi: (n, h, w, 3) uint8."""
    t, limits = view.traj, scene_limits(view.model, view.traj)
    st = states_along(view.robot, t, n_frames)
    fig = Figure(figsize=(4.4, 4.0))
    canvas = FigureCanvasAgg(fig)
    frames = []
    for k in range(len(st.q)):
        fig.clf()
        ax = fig.add_subplot(1, 1, 1, projection="3d")
        parts = view.model.parts(st.q[k], view.jaws(st.jaw[k]), st.world_T_obj[k], view.ghosts)
        draw(ax, parts, limits, GHOST_ALPHA)
        ax.view_init(**VIEW)
        i = int(st.row[k])
        ax.set_title(f"{view.label}\nsegment {t.segment[i]}: {t.kind[i]}", fontsize=8)
        fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.9)
        canvas.draw()
        frames.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    return np.stack(frames)
