"""What ``python -m pipeline stage=<name>`` runs: the pipeline's stages and its tools.

``STAGES`` are exactly the stages of ``dvc.yaml`` (a test keeps them equal), in build order;
``TOOLS`` are commands a user runs by hand (plan one task, view, draw, generate inputs). Each
entry names its module, which defines ``run(cfg: Config) -> None`` for one combination of its
axes (``cfg.object`` / ``cfg.robot`` / ``cfg.gripper`` composed), and the config groups it
iterates over: a run without ``object=`` (``robot=``, ``gripper=``) runs for every name in
``dataset.objects`` (...). A stage's module has a pure ``compute(...)`` that tests call directly.
Add a stage: write ``pipeline/stages/<name>.py``, add a line here, ``conf/stage/<name>.yaml``
(its parameters) and the ``dvc.yaml`` entry.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType


@dataclass(frozen=True)
class Command:
    module: str
    axes: tuple[str, ...]
    doc: str

    def load(self) -> ModuleType:
        return importlib.import_module(self.module)


def _stage(name: str, axes: tuple[str, ...], doc: str) -> Command:
    return Command(f"pipeline.stages.{name}", axes, doc)


def _tool(name: str, axes: tuple[str, ...], doc: str) -> Command:
    return Command(f"pipeline.tools.{name}", axes, doc)


RO = ("robot", "object")
STAGES: dict[str, Command] = {
    "mesh": _stage("mesh", ("object",), "clean meshes, mass, convex parts"),
    "placements": _stage("placements", ("object",), "stable placements on a table"),
    "grasps": _stage("grasps", ("gripper", "object"), "force-closure grasps per gripper"),
    "poses": _stage("poses", RO, "table poses, table clearance"),
    "ikcd": _stage("ikcd", RO, "IK + collision of table grasps"),
    "handover": _stage("handover", RO, "hand-over poses, grasps and pairs"),
    "graph": _stage("graph", RO, "the super regrasp graph (nodes, edges)"),
    "queries": _stage("queries", RO, "tasks per condition x planners, validated motion"),
    "execution": _stage("execution", RO, "validated trajectories timed, limits checked"),
    "render": _stage("render", RO, "keyframe strip PNG + GIF of a plan"),
    "report": _stage("report", (), "Tables I and II, figures, metrics"),
}
TOOLS: dict[str, Command] = {
    "make_objects": _tool("make_objects", ("object",), "generate the parametric objects' STLs"),
    "make_robots": _tool("make_robots", ("robot",), "author the project's robot URDFs"),
    "plan": _tool("plan", RO, "plan one task (task.init, task.goal)"),
    "export": _tool("export", RO, "one validated plan, timed, as JointTrajectory JSON + CSV"),
    "view": _tool("view", RO, "interactive 3-D replay of a plan (viser)"),
    "show_robot": _tool("show_robot", ("robot",), "PNG of a robot at home with its table"),
    "robot_setup": _tool("robot_setup", ("robot",), "write a robot's collision filter"),
    "show": _tool("show", ("gripper", "object"), "PNG of an object's grasps/placements"),
    "experiment": _tool("experiment", (), "the paper's experiment and scenes as one DVC run"),
    "cells_report": _tool(
        "cells_report", (), "Table II of the empty table and scenes side by side"
    ),
}
COMMANDS: dict[str, Command] = {**STAGES, **TOOLS}
