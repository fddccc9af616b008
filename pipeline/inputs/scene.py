"""The cell at query time: ``cfg.scene`` as a table and obstacles, and the robot placed in it.

``scene=empty`` (the default) is the robot's own table and nothing else, so the online stages
behave exactly as without scenes. Obstacle poses are in the table frame (the table top's centre,
axes of the world, z up) unless ``frame: world``. Bad input is one line and exit code 2
(:class:`~pipeline.errors.ConfigError`): an unknown shape, a missing size, a mesh file that does
not exist or does not load, an obstacle that intersects the robot at its home configuration.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from pipeline import io
from pipeline.config import Config, ObstacleConfig, SceneConfig
from pipeline.errors import ConfigError, InputError
from pipeline.paths import project_path
from pipeline.robot.collision_scene import TableSpec, obstacle_shape
from pipeline.robot.gjk import tight_gjk
from pipeline.robot.gripper import convex_shape
from pipeline.robot.obstacles import KINDS, Obstacle, pose
from pipeline.robot.robot import Robot

UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2}


@dataclass(frozen=True)
class Scene:
    """table: the scene's table (the robot's with the scene's changes); obstacles: world frame."""

    name: str
    table: TableSpec
    obstacles: tuple[Obstacle, ...]

    @property
    def empty(self) -> bool:
        return not self.obstacles


def load_scene(cfg: Config, base_table: TableSpec) -> Scene:
    """``cfg.scene`` against the robot's table ``base_table``."""
    sc: SceneConfig = cfg.scene
    t = sc.table
    if t.height_m is not None and abs(t.height_m - base_table.height_m) > 1e-9:
        raise ConfigError(
            f"scene '{sc.name}': table.height_m {t.height_m} differs from the robot's "
            f"{base_table.height_m}; the offline poses lie on the robot's table: rerun the "
            "offline stages with robot.table.height_m instead"
        )
    table = TableSpec(
        float(base_table.height_m if t.height_m is None else t.height_m),
        tuple(base_table.center_xy_m if t.center_xy_m is None else t.center_xy_m),  # type: ignore[arg-type]
        tuple(base_table.size_xy_m if t.size_xy_m is None else t.size_xy_m),  # type: ignore[arg-type]
        base_table.thickness_m,
    )
    names = [o.name for o in sc.obstacles]
    if len(set(names)) != len(names):
        raise ConfigError(f"scene '{sc.name}': obstacle names repeat ({names}); give each its own")
    obstacles = tuple(obstacle(sc.name, o, table) for o in sc.obstacles)
    return Scene(sc.name, table, obstacles)


def obstacle(scene: str, o: ObstacleConfig, table: TableSpec) -> Obstacle:
    """One obstacle of a scene config in the world frame."""
    where = f"scene '{scene}', obstacle '{o.name}'"
    if o.shape not in KINDS:
        raise ConfigError(f"{where}: shape '{o.shape}' is not one of {', '.join(KINDS)}")
    if o.frame not in ("table", "world"):
        raise ConfigError(f"{where}: frame '{o.frame}' is not 'table' or 'world'")
    xyz = np.asarray(o.xyz, dtype=np.float64)
    if o.frame == "table":
        xyz = xyz + np.array([*table.center_xy_m, table.height_m])
    T = pose(xyz, o.rpy)
    if o.shape == "box":
        if o.size_m is None or len(o.size_m) != 3 or min(o.size_m) <= 0:
            raise ConfigError(f"{where}: a box needs size_m: [x, y, z] > 0 (metres)")
        return Obstacle(o.name, "box", T, tuple(float(v) for v in o.size_m))  # type: ignore[arg-type]
    if o.shape == "cylinder":
        if not o.radius_m or not o.length_m or o.radius_m <= 0 or o.length_m <= 0:
            raise ConfigError(f"{where}: a cylinder needs radius_m and length_m > 0 (metres)")
        return Obstacle(
            o.name, "cylinder", T, radius_m=float(o.radius_m), length_m=float(o.length_m)
        )
    if not o.path:
        raise ConfigError(f"{where}: a mesh needs path: <file> (any format trimesh reads)")
    if o.units not in UNITS:
        raise ConfigError(f"{where}: units '{o.units}' is not one of {', '.join(UNITS)}")
    path = project_path(o.path)
    if not path.is_file():
        raise ConfigError(f"{where}: mesh file {path} not found; check obstacles[].path")
    try:
        mesh = io.load_mesh_file(path)
    except InputError as e:
        raise ConfigError(f"{where}: {e}") from e
    v = np.asarray(mesh.vertices, dtype=np.float64) * UNITS[o.units]
    return Obstacle(o.name, "mesh", T, vertices=v, faces=np.asarray(mesh.faces, dtype=np.int64))


def robot_in_scene(robot: Robot, scene: Scene) -> Robot:
    """The robot in the scene's cell; the same robot for an empty scene on its own table.

    Raises ConfigError when an obstacle intersects the robot (body, arms or grippers) at its
    home configuration, or the table no longer clears the robot's body.
    """
    if scene.empty and scene.table == robot.table:
        return robot
    out = robot.in_scene(scene.table, scene.obstacles)
    s = out.scene
    hits = s.environment_overlaps(s.q_default)
    if hits:
        listed = ", ".join(f"{a} / {b}" for a, b in hits[:4])
        raise ConfigError(
            f"scene '{scene.name}': the robot at home intersects the cell ({listed}); "
            "move the obstacle or change the table"
        )
    return out


def blocking_obstacle(
    scene: Scene, parts: list[tuple[np.ndarray, np.ndarray]], world_T_obj: np.ndarray
) -> str | None:
    """The first obstacle that the object (its convex parts, object frame) at ``world_T_obj``
    (4, 4) intersects, or None."""
    if not scene.obstacles:
        return None
    shapes = [convex_shape(v, f) for v, f in parts]
    T_obj = coal.Transform3s(np.asarray(world_T_obj[:3, :3]), np.asarray(world_T_obj[:3, 3]))
    req = tight_gjk(coal.CollisionRequest())
    for ob in scene.obstacles:
        geom = obstacle_shape(ob)
        T_ob = coal.Transform3s(np.asarray(ob.world_T[:3, :3]), np.asarray(ob.world_T[:3, 3]))
        for part in shapes:
            res = coal.CollisionResult()
            if coal.collide(part, T_obj, geom, T_ob, req, res):
                return ob.name
    return None
