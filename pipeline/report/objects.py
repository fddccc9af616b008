"""Figures of one object: its grasps and its stable placements (the ``show`` tool).

Pure: a mesh, a gripper and the ``grasps`` / ``placements`` tables in, a matplotlib figure out;
the caller saves it.
"""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
import polars as pl
import trimesh
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from pipeline.robot.gripper import Gripper, shape_sizes, tcp_T_shapes

_BOX_EDGES = [(0, 1), (0, 2), (1, 3), (2, 3), (4, 5), (4, 6), (5, 7), (6, 7)] + [
    (i, i + 4) for i in range(4)
]
_LIGHT = np.array([0.4, 0.3, 0.85]) / np.linalg.norm([0.4, 0.3, 0.85])


def draw_mesh(ax, vertices: np.ndarray, faces: np.ndarray, alpha: float = 0.35) -> None:
    """A grey-blue, shaded, translucent mesh: vertices (v, 3) m, faces (f, 3)."""
    tri = vertices[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    shade = 0.45 + 0.5 * np.abs(normals @ _LIGHT)
    colors = np.column_stack([shade * 0.75, shade * 0.78, shade * 0.85, np.full(len(shade), alpha)])
    ax.add_collection3d(Poly3DCollection(tri, facecolors=colors, edgecolors="none"))


def set_equal(ax, points: np.ndarray, pad: float = 0.05) -> None:
    """Cubic limits around points (n, 3) m, axes labelled in metres."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = (lo + hi) / 2.0, (hi - lo).max() / 2.0 * (1.0 + pad)
    for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
        set_lim(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]", fontsize=7)
    ax.set_ylabel("y [m]", fontsize=7)
    ax.set_zlabel("z [m]", fontsize=7)
    ax.tick_params(labelsize=6)


def box_segments(size: np.ndarray, obj_T_box: np.ndarray) -> np.ndarray:
    """The 12 edges of a box of ``size`` (3,) m at ``obj_T_box`` (4, 4): (12, 2, 3) m."""
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * size / 2
    world = corners @ obj_T_box[:3, :3].T + obj_T_box[:3, 3]
    return np.array([[world[i], world[j]] for i, j in _BOX_EDGES])


def grasps_figure(
    mesh: trimesh.Trimesh, gripper: Gripper, table: pl.DataFrame, title: str, n_max: int
) -> Figure:
    """Object + ``n_max`` grasps spread over the ranking (segments, approaches, best gripper)."""
    pick = np.unique(np.linspace(0, len(table) - 1, min(n_max, len(table))).round().astype(int))
    top = table[pick.tolist()] if len(table) else table
    obj_T_grasp = np.asarray(top["obj_T_grasp"].to_list(), dtype=np.float64).reshape(-1, 4, 4)
    a = np.asarray(top["contact_a"].to_list(), dtype=np.float64).reshape(-1, 3)
    b = np.asarray(top["contact_b"].to_list(), dtype=np.float64).reshape(-1, 3)
    quality = top["quality"].to_numpy()
    fig = Figure(figsize=(11, 5.5))
    cmap = mpl.colormaps["viridis"]
    colors = cmap(quality) if len(quality) else "k"
    extent = float(np.max(mesh.extents))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    draw_mesh(ax, mesh.vertices, mesh.faces)
    ax.add_collection3d(Line3DCollection(np.stack([a, b], axis=1), colors=colors, lw=1.5))
    tcp = obj_T_grasp[:, :3, 3]
    palm = tcp - obj_T_grasp[:, :3, 2] * 0.25 * extent
    ax.add_collection3d(Line3DCollection(np.stack([palm, tcp], axis=1), colors=colors, lw=0.7))
    ax.scatter(*np.vstack([a, b, np.zeros((0, 3))]).T, s=4, c="k", depthshade=False)
    set_equal(ax, np.vstack([mesh.vertices, palm]))
    ax.view_init(elev=25, azim=-60)
    ax.set_title("contact segments + approach strokes (from the palm side)", fontsize=8)
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    draw_mesh(ax, mesh.vertices, mesh.faces, alpha=0.6)
    pts: list[np.ndarray] = [mesh.vertices]
    if len(top):
        sizes = shape_sizes(gripper)
        boxes = obj_T_grasp[0] @ tcp_T_shapes(gripper, float(top["jaw_width_m"][0]))
        segs = np.concatenate([box_segments(s, T) for s, T in zip(sizes, boxes, strict=True)])
        ax.add_collection3d(Line3DCollection(segs, colors="tab:red", lw=0.8))
        ax.plot(*np.stack([a[0], b[0]]).T, color="k", lw=2)
        pts.append(segs.reshape(-1, 3))
        ax.set_title(
            f"best grasp: quality {quality[0]:.3f}, jaw {top['jaw_width_m'][0] * 1000:.1f} mm",
            fontsize=8,
        )
    set_equal(ax, np.vstack(pts))
    ax.view_init(elev=25, azim=-60)
    fig.suptitle(
        f"{title}: {len(table)} grasps, {len(top)} spread over the ranking (colour = quality)",
        fontsize=9,
    )
    fig.tight_layout()
    return fig


def placements_figure(
    mesh: trimesh.Trimesh, com: np.ndarray, table: pl.DataFrame, title: str
) -> Figure:
    """A grid: the object resting on z = 0 in each placement, support polygon and COM (3,) m."""
    n = max(len(table), 1)
    cols = min(n, 4)
    rows = int(np.ceil(n / cols))
    fig = Figure(figsize=(3.2 * cols, 3.2 * rows + 0.4))
    for k, row in enumerate(table.iter_rows(named=True)):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        table_T_obj = np.asarray(row["table_T_obj"], dtype=np.float64)
        verts = mesh.vertices @ table_T_obj[:3, :3].T + table_T_obj[:3, 3]
        draw_mesh(ax, verts, mesh.faces, alpha=0.5)
        poly = np.asarray(row["support_polygon"], dtype=np.float64)
        poly3 = np.column_stack([poly, np.zeros(len(poly))])
        ax.add_collection3d(Poly3DCollection([poly3], facecolors=(0.9, 0.4, 0.1, 0.6)))
        c = table_T_obj[:3, :3] @ com + table_T_obj[:3, 3]
        ax.plot([c[0], c[0]], [c[1], c[1]], [c[2], 0.0], "k--", lw=0.8)
        ax.scatter([c[0]], [c[1]], [c[2]], c="k", s=8)
        set_equal(ax, np.vstack([verts, poly3]))
        ax.set_title(
            f"#{row['placement_id']}  stability {row['stability']:.2f}  "
            f"h {row['com_height_m'] * 1000:.0f} mm",
            fontsize=8,
        )
        ax.view_init(elev=20, azim=-60)
    fig.suptitle(f"{title}: {len(table)} stable placements (orange = support polygon)", fontsize=9)
    fig.tight_layout()
    return fig
