"""Robot, table and object scenes for views of plans and robots (matplotlib figures, viser).

The robot is drawn from its collision geometry (boxes, capsules, cylinders, the grippers'
boxes), as low-poly meshes (:func:`pipeline.report.geometry.shape_mesh`) built once per shape;
:class:`SceneModel` places them, the table and the object at one state, :func:`draw` puts them
into a 3-D axis coloured by :data:`pipeline.report.geometry.COLOURS`. :func:`states_along`
resamples a trajectory into evenly timed states (joint-space lines between waypoints, a held
object following its TCP) for animations. Pure: models and arrays in, figures out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh
from matplotlib.figure import Figure

from pipeline.motion.validator.trajectory import Trajectory
from pipeline.report.geometry import colour, legend_handles, legend_keys, shape_mesh
from pipeline.robot.robot import Robot

LIGHT = np.array([0.35, 0.25, 0.9]) / np.linalg.norm([0.35, 0.25, 0.9])


@dataclass
class Part:
    """One drawable: a mesh in its own frame, its owner (colour key) and world pose (4, 4)."""

    name: str
    owner: str
    mesh: trimesh.Trimesh
    world_T: np.ndarray

    def world_vertices(self) -> np.ndarray:
        """The mesh's vertices in the world frame: (v, 3) float64, metres."""
        return self.mesh.vertices @ self.world_T[:3, :3].T + self.world_T[:3, 3]


class SceneModel:
    """Low-poly meshes of a robot's shapes (built once) and of an object (optional)."""

    def __init__(
        self, robot: Robot, object_mesh: trimesh.Trimesh | None = None, max_faces: int = 3000
    ):
        self.robot = robot
        self._mesh: dict[str, trimesh.Trimesh] = {}
        self.object = object_mesh
        if object_mesh is not None and len(object_mesh.faces) > max_faces:
            self.object = object_mesh.convex_hull  # draw the hull of a big mesh

    def robot_parts(self, q: np.ndarray, jaw_m: dict[str, Any] | None = None) -> list[Part]:
        """Every collision shape of the robot and its table at q (nq,) rad."""
        out = []
        for name, owner, shape, world_T_shape in self.robot.scene.shapes_at(q, jaw_m):
            if name not in self._mesh:
                self._mesh[name] = shape_mesh(shape)
            out.append(Part(name, owner, self._mesh[name], world_T_shape))
        return out

    def parts(
        self,
        q: np.ndarray,
        jaw_m: dict[str, Any] | None,
        world_T_obj: np.ndarray | None,
        ghosts: dict[str, np.ndarray] | None = None,
    ) -> list[Part]:
        """Robot + table at q (nq,), the object at world_T_obj and ghost objects by colour key
        (a ghost where the object is, within 1 mm, is left out: it would only tint it)."""
        out = self.robot_parts(q, jaw_m)
        if self.object is None:
            return out
        for key, T in (ghosts or {}).items():
            if world_T_obj is None or not np.allclose(T, world_T_obj, atol=1e-3):
                out.append(Part(key, key, self.object, T))
        if world_T_obj is not None:
            out.append(Part("object", "object", self.object, world_T_obj))
        return out


@dataclass
class PlanView:
    """What the views of a plan draw: its trajectory and the scene around it."""

    robot: Robot
    model: SceneModel
    traj: Trajectory
    world_T_init: np.ndarray  # (4, 4) the task's start pose of the object
    world_T_goal: np.ndarray  # (4, 4) its goal pose
    label: str  # "<robot>_<object>_task<id>_<planner>_<condition>" or "<robot>_<object>_example"
    # when the timed plan is at each waypoint (s, :func:`pipeline.motion.timing.waypoint_times`):
    # the views then play in real time; None: a pseudo-time (see :func:`states_along`)
    times: np.ndarray | None = None

    @property
    def duration_s(self) -> float | None:
        """How long the timed plan takes (None when the view has no times)."""
        return float(self.times[-1]) if self.times is not None and len(self.times) else None

    @property
    def ghosts(self) -> dict[str, np.ndarray]:
        """The start and goal poses by colour key."""
        return {"start": self.world_T_init, "goal": self.world_T_goal}

    def jaws(self, jaw_m: np.ndarray) -> dict[str, float]:
        """Jaw openings (n_arms,) metres by arm name."""
        return {a: float(jaw_m[k]) for k, a in enumerate(self.traj.arm_names)}


def triangles(
    parts: list[Part], alpha: dict[str, float] | None = None, eye: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """All parts as world triangles (t, 3, 3) and shaded RGBA colours (t, 4); with ``eye``
    (3,), the direction towards the viewer, only the triangles facing it (outward normals)."""
    tris, cols = [np.zeros((0, 3, 3))], [np.zeros((0, 4))]
    for p in parts:
        tri = p.world_vertices()[p.mesh.faces]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        if eye is not None:
            tri, n = tri[n @ eye > 0.0], n[n @ eye > 0.0]
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
        shade = 0.5 + 0.5 * np.abs(n @ LIGHT)
        rgb = np.asarray(colour(p.owner))[None] * shade[:, None]
        a = (alpha or {}).get(p.owner, 1.0)
        tris.append(tri)
        cols.append(np.column_stack([rgb, np.full(len(tri), a)]))
    return np.concatenate(tris), np.concatenate(cols)


def cube(limits: np.ndarray) -> np.ndarray:
    """The cube (2, 3) metres centred on the box ``limits`` (2, 3), with its largest edge."""
    centre, half = limits.mean(axis=0), float(np.max(limits[1] - limits[0])) / 2.0
    return np.stack([centre - half, centre + half])


def clip_parts(parts: list[Part], box: np.ndarray) -> list[Part]:
    """The parts cut to the box (2, 3) metres (a close-up draws nothing outside its limits):
    world-frame meshes, a part wholly outside dropped."""
    out = []
    planes = [(n, box[0]) for n in np.eye(3)] + [(-n, box[1]) for n in np.eye(3)]
    for p in parts:
        v, f = p.world_vertices(), p.mesh.faces
        if np.any(v.max(axis=0) < box[0]) or np.any(v.min(axis=0) > box[1]):
            continue
        for normal, origin in planes:
            if len(f) and np.any((v - origin) @ normal < 0.0):
                v, f = trimesh.intersections.slice_faces_plane(v, f, normal, origin)[:2]
        if len(f):
            mesh = trimesh.Trimesh(v, f, process=False)
            out.append(Part(p.name, p.owner, mesh, np.eye(4)))
    return out


def draw(
    ax: Any,
    parts: list[Part],
    limits: np.ndarray,
    alpha: dict[str, float] | None = None,
    axis_labels: bool = False,
    clip: bool = False,
) -> None:
    """Draw parts into a matplotlib 3-D axis with fixed cubic limits (:func:`cube` of
    ``limits`` (2, 3) m), one depth-sorted collection; if ``clip``, the parts cut to the cube
    and only the faces towards the axis' view (set it first), so no cut shows an inside;
    no axes unless ``axis_labels``."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    box = cube(limits)
    if clip:
        elev, azim = np.radians(ax.elev), np.radians(ax.azim)
        eye = np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])
        tris, cols = triangles(clip_parts(parts, box), alpha, eye)
    else:
        tris, cols = triangles(parts, alpha)
    coll = Poly3DCollection(tris, facecolors=cols, edgecolors=cols, linewidths=0.2)
    coll.set_clip_on(True)
    ax.add_collection3d(coll)
    ax.set_xlim(*box[:, 0])
    ax.set_ylim(*box[:, 1])
    ax.set_zlim(*box[:, 2])
    ax.set_box_aspect((1, 1, 1))
    if not axis_labels:
        ax.set_axis_off()
        return
    for axis in "xyz":
        getattr(ax, f"set_{axis}label")(f"{axis} [m]")


def draw_box(ax: Any, box: np.ndarray, color: str = "0.15") -> None:
    """The 12 edges of the box (2, 3) metres as thin dashed lines (where a close-up looks)."""
    for a in range(3):
        b, c = [k for k in range(3) if k != a]
        for lo_b in box[:, b]:
            for lo_c in box[:, c]:
                seg = np.empty((2, 3))
                seg[:, a], seg[:, b], seg[:, c] = box[:, a], lo_b, lo_c
                ax.plot(*seg.T, color=color, lw=0.8, ls="--")


def parts_limits(parts: list[Part]) -> np.ndarray:
    """(2, 3) bounds of the parts' world vertices, metres."""
    allp = np.concatenate([p.world_vertices() for p in parts])
    return np.stack([allp.min(axis=0), allp.max(axis=0)])


def scene_limits(model: SceneModel, traj: Trajectory, n: int = 8) -> np.ndarray:
    """(2, 3) bounds of the workspace: the table top, the arms at ``n`` rows of the trajectory
    and the object poses (the robot's body below and behind is left to the clipping)."""
    pts = [traj.world_T_obj[:, :3, 3]]
    for i in np.unique(np.linspace(0, len(traj) - 1, n).round().astype(int)):
        for p in model.robot_parts(traj.q[i]):
            if p.owner in ("right", "left", "table"):
                pts.append(p.world_vertices())
    allp = np.concatenate(pts)
    return np.stack([allp.min(axis=0), allp.max(axis=0)])


def robot_figure(
    model: SceneModel,
    q: np.ndarray,
    title: str,
    views: tuple[tuple[float, float], ...] = ((22.0, 35.0), (22.0, -55.0)),
) -> Figure:
    """The robot and its table at q (nq,) rad, one panel per (elevation, azimuth) in degrees
    (oblique views, so no axis is seen edge-on), four ticks per axis, a legend of the owners."""
    from matplotlib.ticker import MaxNLocator

    parts = model.robot_parts(q)
    limits = parts_limits(parts)
    fig = Figure(figsize=(5.2 * len(views), 5.6))
    for i, (elev, azim) in enumerate(views):
        ax = fig.add_subplot(1, len(views), i + 1, projection="3d")
        draw(ax, parts, limits, {"table": 0.9}, axis_labels=True)
        ax.view_init(elev=elev, azim=azim)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
            axis.label.set_size(10)
        ax.tick_params(labelsize=8, pad=1)
        ax.set_title(f"elevation {elev:.0f}°, azimuth {azim:.0f}°", fontsize=10)
    keys = legend_keys({p.owner for p in parts})
    fig.legend(handles=legend_handles(keys), loc="lower center", ncols=len(keys), frameon=False)
    fig.suptitle(title)
    fig.subplots_adjust(left=0.02, right=0.95, bottom=0.08, top=0.9, wspace=0.15)
    return fig


@dataclass
class States:
    """Evenly timed states of a trajectory: q (n, nq), jaw (n, n_arms), world_T_obj (n, 4, 4),
    row (n,) the waypoint each state leaves from."""

    q: np.ndarray
    jaw: np.ndarray
    world_T_obj: np.ndarray
    row: np.ndarray


def states_along(
    robot: Robot,
    traj: Trajectory,
    n: int,
    event_rad: float = 0.3,
    times: np.ndarray | None = None,
) -> States:
    """``n`` states evenly spread in time. ``times``: when the timed plan is at each waypoint
    (s; the states are then the plan in real time, linear between waypoints); None: a
    pseudo-time, a row-to-row move taking its max joint change (rad) and a grasp / release the
    time of ``event_rad``."""
    if times is not None:
        t = np.asarray(times, dtype=np.float64)
        dt = np.diff(t)
    else:
        dq = np.abs(np.diff(traj.q, axis=0)).max(axis=1) if len(traj) > 1 else np.zeros(0)
        event = np.any(np.diff(traj.grasp, axis=0) != 0, axis=1) | np.any(
            np.abs(np.diff(traj.jaw_m, axis=0)) > 1e-9, axis=1
        )
        dt = np.where(event, np.maximum(dq, event_rad), dq)
        t = np.r_[0.0, np.cumsum(dt)]
    samples = np.linspace(0.0, t[-1], max(n, 2))
    row = np.clip(np.searchsorted(t, samples, side="right") - 1, 0, max(len(traj) - 2, 0))
    if len(traj) == 1:
        return States(traj.q.copy(), traj.jaw_m.copy(), traj.world_T_obj.copy(), np.zeros(1, int))
    f = np.clip((samples - t[row]) / np.maximum(dt[row], 1e-12), 0.0, 1.0)
    q = traj.q[row] + f[:, None] * (traj.q[row + 1] - traj.q[row])
    jaw = traj.jaw_m[row] + f[:, None] * (traj.jaw_m[row + 1] - traj.jaw_m[row])
    T = traj.world_T_obj[row].copy()
    names = traj.arm_names
    for k, a in enumerate(names):  # a held object follows the TCP of its (first) holder
        held = (traj.grasp[row, k] >= 0) & (traj.grasp[row + 1, k] >= 0)
        if k > 0:
            held &= ~np.any(traj.grasp[row][:, :k] >= 0, axis=1)
        rows = np.flatnonzero(held)
        if not len(rows):
            continue
        idx = robot.arm(a).q_idx
        tcp0 = robot.fk(a, traj.q[row[rows]][:, idx]).reshape(-1, 4, 4)
        tcp_T_obj = np.linalg.inv(tcp0) @ traj.world_T_obj[row[rows]]
        T[rows] = robot.fk(a, q[rows][:, idx]).reshape(-1, 4, 4) @ tcp_T_obj
    return States(q, jaw, T, row)
