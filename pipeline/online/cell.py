"""A robot x object's cell and a task's cell (pure).

A :class:`Cell` is what planning where the robot stands needs, built once per robot x object:
the robot in the scene's cell (its table, the scene's obstacles) with the object registered for
collision checks, the object's placements and grasps (:class:`ObjectGrasps`), its convex parts
(object frame, to register it in another cell) and the IK schedule of the offline stages
(:class:`~pipeline.feasibility.grips.KeyPoseParams`). The offline graphs are environment-free and
searched in any cell.

A task may bring obstacles of its own (the clutter runs' random boxes): :func:`in_cell` is the
task's cell, the same robot (model and IK shared) among the scene's obstacles plus the task's,
with the object registered again. G_i, G_g, motion and validation of that task run in it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TypeVar

import numpy as np

from pipeline.feasibility.grips import KeyPoseParams
from pipeline.regrasp.task_graphs import ObjectGrasps
from pipeline.robot.obstacles import Obstacle
from pipeline.robot.robot import Robot

Parts = list[tuple[np.ndarray, np.ndarray]]  # convex parts: (vertices (v, 3) m, faces (f, 3))


@dataclass
class Cell:
    """robot: in the scene's cell, the object registered as ``obj.name``; parts: the object's
    convex parts; params: the IK schedule of table grips."""

    robot: Robot
    obj: ObjectGrasps
    params: KeyPoseParams
    parts: Parts


C = TypeVar("C", bound=Cell)


def in_cell(cell: C, boxes: tuple[Obstacle, ...]) -> C:
    """``cell`` with its robot among the scene's obstacles plus ``boxes`` (world frame)."""
    robot = cell.robot.in_scene(None, cell.robot.obstacles + boxes)
    robot.add_object(cell.obj.name, cell.parts)
    return replace(cell, robot=robot)
