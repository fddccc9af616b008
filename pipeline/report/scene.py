"""Robot, table and object drawings for views of plans (matplotlib figures, viser scenes).

The robot is drawn from its collision geometry (boxes, capsules, cylinders, the grippers'
boxes), as low-poly meshes built once per shape; :func:`scene_parts` places them, the table and
the object at one state. :func:`states_along` resamples a trajectory into evenly timed states
(joint-space lines between waypoints, a held object following its TCP) for animations.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import coal
import numpy as np
import trimesh

from pipeline.motion.validate import Trajectory
from pipeline.robot.robot import Robot

COLOURS = {
    "body": (0.62, 0.64, 0.67),
    "right": (0.33, 0.47, 0.68),
    "left": (0.42, 0.58, 0.52),
    "table": (0.80, 0.68, 0.50),
    "object": (0.95, 0.74, 0.20),
    "start": (0.86, 0.15, 0.15),
    "goal": (0.15, 0.68, 0.25),
}
LIGHT = np.array([0.35, 0.25, 0.9]) / np.linalg.norm([0.35, 0.25, 0.9])


def low_poly(shape: coal.CollisionGeometry) -> trimesh.Trimesh:
    """A coarse mesh of one coal primitive in its own frame (metres), for drawing."""
    if isinstance(shape, coal.Box):
        return trimesh.creation.box(extents=2.0 * np.asarray(shape.halfSide))
    if isinstance(shape, coal.Capsule):
        return trimesh.creation.capsule(2.0 * shape.halfLength, shape.radius, count=[10, 6])
    if isinstance(shape, coal.Cylinder):
        return trimesh.creation.cylinder(shape.radius, 2.0 * shape.halfLength, sections=12)
    if isinstance(shape, coal.Sphere):
        return trimesh.creation.icosphere(subdivisions=1, radius=shape.radius)
    if isinstance(shape, coal.Convex):
        return trimesh.convex.convex_hull(
            np.array([shape.points(i) for i in range(shape.num_points)])
        )
    raise TypeError(f"no mesh for {type(shape).__name__}")


@dataclass
class Part:
    """One drawable: a mesh in its own frame, its owner (colour key) and world pose (4, 4)."""

    name: str
    owner: str
    mesh: trimesh.Trimesh
    world_T: np.ndarray


class SceneModel:
    """Low-poly meshes of a robot's shapes (built once) and of an object."""

    def __init__(self, robot: Robot, object_mesh: trimesh.Trimesh, max_faces: int = 3000):
        self.robot = robot
        self._mesh: dict[str, trimesh.Trimesh] = {}
        self.object = object_mesh
        if len(object_mesh.faces) > max_faces:  # draw the hull of a big mesh
            self.object = object_mesh.convex_hull

    def robot_parts(self, q: np.ndarray, jaw_m: dict[str, Any] | None = None) -> list[Part]:
        out = []
        for name, owner, shape, world_T_shape in self.robot.scene.shapes_at(q, jaw_m):
            if name not in self._mesh:
                self._mesh[name] = low_poly(shape)
            out.append(Part(name, owner, self._mesh[name], world_T_shape))
        return out

    def parts(
        self,
        q: np.ndarray,
        jaw_m: dict[str, Any] | None,
        world_T_obj: np.ndarray | None,
        ghosts: dict[str, np.ndarray] | None = None,
    ) -> list[Part]:
        """Robot + table at q (nq,), the object at world_T_obj and ghost objects by colour key."""
        out = self.robot_parts(q, jaw_m)
        for key, T in (ghosts or {}).items():
            out.append(Part(key, key, self.object, T))
        if world_T_obj is not None:
            out.append(Part("object", "object", self.object, world_T_obj))
        return out


def triangles(
    parts: list[Part], alpha: dict[str, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """All parts as world triangles (t, 3, 3) and shaded RGBA colours (t, 4)."""
    tris, cols = [], []
    for p in parts:
        v = p.mesh.vertices @ p.world_T[:3, :3].T + p.world_T[:3, 3]
        tri = v[p.mesh.faces]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
        shade = 0.5 + 0.5 * np.abs(n @ LIGHT)
        rgb = np.asarray(COLOURS.get(p.owner, (0.5, 0.3, 0.7)))[None] * shade[:, None]
        a = (alpha or {}).get(p.owner, 1.0)
        tris.append(tri)
        cols.append(np.column_stack([rgb, np.full(len(tri), a)]))
    return np.concatenate(tris), np.concatenate(cols)


def draw(
    ax: Any, parts: list[Part], limits: np.ndarray, alpha: dict[str, float] | None = None
) -> None:
    """Draw parts into a matplotlib 3-D axis with fixed limits (2, 3) and no axes, one
    depth-sorted collection."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    tris, cols = triangles(parts, alpha)
    coll = Poly3DCollection(tris, facecolors=cols, edgecolors="none")
    coll.set_clip_on(True)
    ax.add_collection3d(coll)
    centre, half = limits.mean(axis=0), float(np.max(limits[1] - limits[0])) / 2.0
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_axis_off()


def scene_limits(model: SceneModel, traj: Trajectory, n: int = 8) -> np.ndarray:
    """(2, 3) bounds of the workspace: the table top, the arms at ``n`` rows of the trajectory
    and the object poses (the robot's body below and behind is left to the clipping)."""
    pts = [traj.world_T_obj[:, :3, 3]]
    for i in np.unique(np.linspace(0, len(traj) - 1, n).round().astype(int)):
        for p in model.robot_parts(traj.q[i]):
            if p.owner in ("right", "left", "table"):
                pts.append(p.mesh.vertices @ p.world_T[:3, :3].T + p.world_T[:3, 3])
    allp = np.concatenate(pts)
    return np.stack([allp.min(axis=0), allp.max(axis=0)])


@dataclass
class States:
    """Evenly timed states of a trajectory: q (n, nq), jaw (n, n_arms), world_T_obj (n, 4, 4),
    row (n,) the waypoint each state leaves from."""

    q: np.ndarray
    jaw: np.ndarray
    world_T_obj: np.ndarray
    row: np.ndarray


def states_along(robot: Robot, traj: Trajectory, n: int, event_rad: float = 0.3) -> States:
    """``n`` states spread by time, a row-to-row move taking its max joint change (rad) and a
    grasp / release the time of ``event_rad``."""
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
