"""Pictures of one plan: a keyframe strip (a wide and a close-up 3-D panel per keyframe) and
animation frames (the same two views side by side), each with a legend.

The robot from its collision shapes, the table, the scene's obstacles, the object (gold), its
start pose in red and its goal pose in green, the right arm blue and the left purple (the
colours of :data:`pipeline.report.geometry.COLOURS`, as in every figure). The close-up is a
cube centred on the object and the grippers near it (holding it, or their TCP within
:data:`REACH_M`), with :data:`MARGIN_M` around them for the jaws and palm; one size for every
panel of a figure, so the keyframes compare; the wide view outlines it with dashed edges.
Pure: a :class:`~pipeline.report.scene.PlanView` in, a matplotlib figure or an array of RGB
frames out; the caller saves them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pipeline.motion.validator.trajectory import Trajectory
from pipeline.report.geometry import COLOURS, legend_handles, legend_keys
from pipeline.report.scene import Part, PlanView, draw, draw_box, scene_limits, states_along

GHOST_ALPHA = {"start": 0.35, "goal": 0.35, "table": 0.9}
VIEW = {"elev": 28.0, "azim": 22.0}
REACH_M = 0.12  # a gripper whose TCP is this close to the object's centre is in the close-up
MARGIN_M = 0.04  # around the object and those TCPs: the jaws and the palm
MIN_HALF_M = 0.06  # the smallest close-up: a cube of 12 cm
CLOSE_ALPHA = {**GHOST_ALPHA, "table": 1.0}  # a cut table is open below: draw its top opaque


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


def closeup_points(
    view: PlanView, q: np.ndarray, world_T_obj: np.ndarray, grasp: np.ndarray
) -> np.ndarray:
    """What a close-up must show at one state: the object's bounding-box corners and the TCP of
    every arm holding it (grasp (n_arms,) >= 0) or within :data:`REACH_M`: (p, 3) metres."""
    obj = view.model.object
    corners = trimesh.bounds.corners(obj.bounds) if obj is not None else np.zeros((1, 3))
    pts = [corners @ world_T_obj[:3, :3].T + world_T_obj[:3, 3]]
    for k, a in enumerate(view.traj.arm_names):
        tcp = view.robot.fk(a, q[view.robot.arm(a).q_idx]).reshape(4, 4)[:3, 3]
        if grasp[k] >= 0 or np.linalg.norm(tcp - world_T_obj[:3, 3]) < REACH_M:
            pts.append(tcp[None])
    return np.concatenate(pts)


def closeups(points: list[np.ndarray]) -> np.ndarray:
    """One close-up cube (k, 2, 3) metres per state's points (p_i, 3): centred on them, all of
    the largest half edge needed (+ :data:`MARGIN_M`, at least :data:`MIN_HALF_M`)."""
    lo = np.stack([p.min(axis=0) for p in points])
    hi = np.stack([p.max(axis=0) for p in points])
    half = max(float(np.max(hi - lo)) / 2.0 + MARGIN_M, MIN_HALF_M)
    centre = (lo + hi) / 2.0
    return np.stack([centre - half, centre + half], axis=1)


def add_legend(fig: Figure, view: PlanView, parts: list[Part], rows: int = 1) -> None:
    """A legend below the panels: every owner in ``parts``, the object and its ghosts."""
    keys = legend_keys({p.owner for p in parts} | {"object", *view.ghosts})
    fig.legend(
        handles=legend_handles(keys, GHOST_ALPHA),
        loc="lower center",
        ncols=-(-len(keys) // rows),
        fontsize=9,
        frameon=False,
        handlelength=1.4,
        columnspacing=1.2,
    )


def _panel(fig: Figure, where: Any, parts: list[Part], box: np.ndarray, clip: bool) -> Any:
    ax = fig.add_subplot(*where, projection="3d")
    ax.view_init(**VIEW)
    draw(ax, parts, box, CLOSE_ALPHA if clip else GHOST_ALPHA, clip=clip)
    return ax


def strip_figure(view: PlanView, rows: np.ndarray) -> Figure:
    """Per keyframe row (k,) a wide panel (numbered, the segment kind and moving arm, the
    close-up's cube dashed) over a close-up panel; a legend at the bottom."""
    t, wide = view.traj, scene_limits(view.model, view.traj)
    boxes = closeups([closeup_points(view, t.q[i], t.world_T_obj[i], t.grasp[i]) for i in rows])
    n = len(rows)
    fig = Figure(figsize=(3.0 * n, 6.9))
    for k, i in enumerate(rows):
        parts = view.model.parts(t.q[i], view.jaws(t.jaw_m[i]), t.world_T_obj[i], view.ghosts)
        ax = _panel(fig, (2, n, k + 1), parts, wide, clip=False)
        draw_box(ax, boxes[k])
        who = t.arm[i] if t.arm[i] != "none" else t.attached[i]
        ax.set_title(
            f"({k + 1}) {t.kind[i]} [{who}]", fontsize=10, y=0.95, color=COLOURS.get(who, "k")
        )
        ax = _panel(fig, (2, n, n + k + 1), parts, boxes[k], clip=True)
        ax.set_title(f"({k + 1}) close-up", fontsize=9, y=0.95)
    edge_cm = 100.0 * float(boxes[0, 1, 0] - boxes[0, 0, 0])
    fig.suptitle(
        f"{view.label}: {t.segment.max() + 1} segments, {len(t)} waypoints; "
        f"top: the workspace, bottom: a {edge_cm:.0f} cm close-up on the object (dashed above)",
        fontsize=11,
    )
    add_legend(fig, view, parts)
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.05, top=0.93, wspace=0.0, hspace=0.02)
    return fig


def animation_frames(view: PlanView, n_frames: int) -> np.ndarray:
    """``n_frames`` evenly timed states (in real time when the view has its plan's times), the
    wide view beside a close-up, drawn at 7.2 x 4.0 in, 100 dpi: (n, h, w, 3) uint8."""
    t, wide = view.traj, scene_limits(view.model, view.traj)
    st = states_along(view.robot, t, n_frames, times=view.times)
    clock = np.linspace(0.0, view.duration_s or 0.0, len(st.q))
    grasp = t.grasp[st.row]
    boxes = closeups(
        [closeup_points(view, st.q[k], st.world_T_obj[k], grasp[k]) for k in range(len(st.q))]
    )
    fig = Figure(figsize=(7.2, 4.0))
    canvas = FigureCanvasAgg(fig)
    frames = []
    for k in range(len(st.q)):
        fig.clf()
        parts = view.model.parts(st.q[k], view.jaws(st.jaw[k]), st.world_T_obj[k], view.ghosts)
        draw_box(_panel(fig, (1, 2, 1), parts, wide, clip=False), boxes[k])
        _panel(fig, (1, 2, 2), parts, boxes[k], clip=True)
        i = int(st.row[k])
        at = f", t = {clock[k]:.1f} s" if view.times is not None else ""
        title = f"{view.label}, segment {t.segment[i]}: {t.kind[i]} [{t.arm[i]}]{at}"
        fig.suptitle(title, fontsize=9)
        add_legend(fig, view, parts, rows=2)
        fig.subplots_adjust(left=0.0, right=1.0, bottom=0.1, top=0.95, wspace=0.0)
        canvas.draw()
        frames.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    return np.stack(frames)
