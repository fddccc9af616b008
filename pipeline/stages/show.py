"""``show`` stage: draw an object's grasps or placements into a PNG (matplotlib, Agg).

``python -m pipeline stage=show object=ttube show.what=grasps [gripper=robotiq85]`` writes
``reports/figures/grasps_<gripper>_<object>.png`` (every gripper of the dataset whose grasps
exist when ``gripper`` is not given); ``show.what=placements`` writes
``reports/figures/placements_<object>.png``, a grid of the placements on the table.
"""

from __future__ import annotations

import logging
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import trimesh  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402

from pipeline import io  # noqa: E402
from pipeline.config import Config, GripperConfig, load_group  # noqa: E402
from pipeline.errors import ConfigError  # noqa: E402
from pipeline.robot.gripper import Gripper, shape_sizes, tcp_T_shapes  # noqa: E402
from pipeline.stages.common import load_mesh_outputs, processed_dir  # noqa: E402

log = logging.getLogger(__name__)
WHAT = ("grasps", "placements")
_BOX_EDGES = [(0, 1), (0, 2), (1, 3), (2, 3), (4, 5), (4, 6), (5, 7), (6, 7)] + [
    (i, i + 4) for i in range(4)
]


def _draw_mesh(ax, vertices: np.ndarray, faces: np.ndarray, alpha: float = 0.35) -> None:
    light = np.array([0.4, 0.3, 0.85]) / np.linalg.norm([0.4, 0.3, 0.85])
    tri = vertices[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    shade = 0.45 + 0.5 * np.abs(normals @ light)
    colors = np.column_stack([shade * 0.75, shade * 0.78, shade * 0.85, np.full(len(shade), alpha)])
    ax.add_collection3d(Poly3DCollection(tri, facecolors=colors, edgecolors="none"))


def _set_equal(ax, points: np.ndarray, pad: float = 0.05) -> None:
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = (lo + hi) / 2.0, (hi - lo).max() / 2.0 * (1.0 + pad)
    for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
        set_lim(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]", fontsize=7)
    ax.set_ylabel("y [m]", fontsize=7)
    ax.set_zlabel("z [m]", fontsize=7)
    ax.tick_params(labelsize=6)


def _box_segments(size: np.ndarray, obj_T_box: np.ndarray) -> np.ndarray:
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * size / 2
    world = corners @ obj_T_box[:3, :3].T + obj_T_box[:3, 3]
    return np.array([[world[i], world[j]] for i, j in _BOX_EDGES])


def draw_grasps(
    mesh: trimesh.Trimesh, gripper: Gripper, table, title: str, path: Path, dpi: int, n_max: int
) -> None:
    """Object + ``n_max`` grasps spread over the ranking (segments, approaches, best gripper)."""
    pick = np.unique(np.linspace(0, len(table) - 1, min(n_max, len(table))).round().astype(int))
    top = table[pick.tolist()] if len(table) else table
    obj_T_grasp = np.asarray(top["obj_T_grasp"].to_list(), dtype=np.float64).reshape(-1, 4, 4)
    a = np.asarray(top["contact_a"].to_list(), dtype=np.float64).reshape(-1, 3)
    b = np.asarray(top["contact_b"].to_list(), dtype=np.float64).reshape(-1, 3)
    quality = top["quality"].to_numpy()
    fig = plt.figure(figsize=(11, 5.5))
    cmap = plt.get_cmap("viridis")
    colors = cmap(quality) if len(quality) else "k"
    extent = float(np.max(mesh.extents))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    _draw_mesh(ax, mesh.vertices, mesh.faces)
    ax.add_collection3d(Line3DCollection(np.stack([a, b], axis=1), colors=colors, lw=1.5))
    tcp = obj_T_grasp[:, :3, 3]
    palm = tcp - obj_T_grasp[:, :3, 2] * 0.25 * extent
    ax.add_collection3d(Line3DCollection(np.stack([palm, tcp], axis=1), colors=colors, lw=0.7))
    ax.scatter(*np.vstack([a, b, np.zeros((0, 3))]).T, s=4, c="k", depthshade=False)
    _set_equal(ax, np.vstack([mesh.vertices, palm]))
    ax.view_init(elev=25, azim=-60)
    ax.set_title("contact segments + approach strokes (from the palm side)", fontsize=8)
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    _draw_mesh(ax, mesh.vertices, mesh.faces, alpha=0.6)
    pts = [mesh.vertices]
    if len(top):
        sizes = shape_sizes(gripper)
        boxes = obj_T_grasp[0] @ tcp_T_shapes(gripper, float(top["jaw_width_m"][0]))
        segs = np.concatenate([_box_segments(s, T) for s, T in zip(sizes, boxes, strict=True)])
        ax.add_collection3d(Line3DCollection(segs, colors="tab:red", lw=0.8))
        ax.plot(*np.stack([a[0], b[0]]).T, color="k", lw=2)
        pts.append(segs.reshape(-1, 3))
        ax.set_title(
            f"best grasp: quality {quality[0]:.3f}, jaw {top['jaw_width_m'][0] * 1000:.1f} mm",
            fontsize=8,
        )
    _set_equal(ax, np.vstack(pts))
    ax.view_init(elev=25, azim=-60)
    fig.suptitle(
        f"{title}: {len(table)} grasps, {len(top)} spread over the ranking (colour = quality)",
        fontsize=9,
    )
    _save(fig, path, dpi)


def draw_placements(mesh: trimesh.Trimesh, com: np.ndarray, table, title: str, path, dpi) -> None:
    """A grid: the object resting on z = 0 in each placement, support polygon and COM."""
    n = max(len(table), 1)
    cols = min(n, 4)
    rows = int(np.ceil(n / cols))
    fig = plt.figure(figsize=(3.2 * cols, 3.2 * rows + 0.4))
    for k, row in enumerate(table.iter_rows(named=True)):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        table_T_obj = np.asarray(row["table_T_obj"], dtype=np.float64)
        verts = mesh.vertices @ table_T_obj[:3, :3].T + table_T_obj[:3, 3]
        _draw_mesh(ax, verts, mesh.faces, alpha=0.5)
        poly = np.asarray(row["support_polygon"], dtype=np.float64)
        poly3 = np.column_stack([poly, np.zeros(len(poly))])
        ax.add_collection3d(Poly3DCollection([poly3], facecolors=(0.9, 0.4, 0.1, 0.6)))
        c = table_T_obj[:3, :3] @ com + table_T_obj[:3, 3]
        ax.plot([c[0], c[0]], [c[1], c[1]], [c[2], 0.0], "k--", lw=0.8)
        ax.scatter([c[0]], [c[1]], [c[2]], c="k", s=8)
        _set_equal(ax, np.vstack([verts, poly3]))
        ax.set_title(
            f"#{row['placement_id']}  stability {row['stability']:.2f}  "
            f"h {row['com_height_m'] * 1000:.0f} mm",
            fontsize=8,
        )
        ax.view_init(elev=20, azim=-60)
    fig.suptitle(f"{title}: {len(table)} stable placements (orange = support polygon)", fontsize=9)
    _save(fig, path, dpi)


def _save(fig, path: Path, dpi: int) -> None:
    fig.tight_layout()
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)
    plt.close(fig)
    log.info("show: wrote %s", path)


def _gripper_config(cfg: Config, name: str) -> GripperConfig:
    if cfg.gripper is not None and cfg.gripper.name == name:
        return cfg.gripper
    return load_group("gripper", name, GripperConfig)  # type: ignore[no-any-return]


def run(cfg: Config) -> None:
    assert cfg.object is not None
    obj = cfg.object.name
    what = cfg.show.what
    if what not in WHAT:
        raise ConfigError(f"unknown show.what '{what}'; valid values are: {', '.join(WHAT)}")
    figures = Path(cfg.paths.reports, "figures")
    data = load_mesh_outputs(cfg, obj)
    if what == "placements":
        path = processed_dir(cfg, "placements", obj) / "placements.parquet"
        table = io.read_table(path, "placements")
        draw_placements(
            data.mesh, data.com_m, table, obj, figures / f"placements_{obj}.png", cfg.show.dpi
        )
        return
    names = [cfg.gripper.name] if cfg.gripper is not None else list(cfg.dataset.grippers)
    for name in names:
        path = processed_dir(cfg, "grasps", name, obj) / "grasps.parquet"
        if cfg.gripper is None and not path.exists():
            log.info("show: no grasps for %s/%s yet, skipped", name, obj)
            continue
        table = io.read_table(path, "grasps")
        gripper = Gripper.from_config(_gripper_config(cfg, name))
        out = figures / f"grasps_{name}_{obj}.png"
        draw_grasps(
            data.mesh, gripper, table, f"{obj} / {name}", out, cfg.show.dpi, cfg.show.max_grasps
        )
