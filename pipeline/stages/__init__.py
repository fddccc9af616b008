"""The stage registry: stage name -> (module, axes).

Each stage module defines ``run(cfg: Config) -> None`` for one combination of its axes (the
composed ``cfg.object`` / ``cfg.robot`` / ``cfg.gripper`` are set) and a pure ``compute(...)``
that tests call directly. ``axes`` name the config groups a stage iterates over: a run without
``object=`` (``robot=``, ``gripper=``) runs for every name in ``dataset.objects`` (...).
Add a stage: write its module, add a line here, add ``conf/stage/<name>.yaml``.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType


@dataclass(frozen=True)
class StageSpec:
    module: str
    axes: tuple[str, ...]
    doc: str

    def load(self) -> ModuleType:
        return importlib.import_module(self.module)


STAGES: dict[str, StageSpec] = {
    "make_objects": StageSpec(
        "pipeline.stages.make_objects", ("object",), "generate the parametric objects' STL files"
    ),
    "mesh": StageSpec("pipeline.stages.mesh", ("object",), "clean meshes, mass, convex parts"),
    "grasps": StageSpec(
        "pipeline.stages.grasps", ("gripper", "object"), "force-closure grasps per gripper"
    ),
    "placements": StageSpec(
        "pipeline.stages.placements", ("object",), "stable placements on a table"
    ),
    "poses": StageSpec(
        "pipeline.stages.poses", ("robot", "object"), "table poses, table clearance"
    ),
    "ikcd": StageSpec(
        "pipeline.stages.ikcd", ("robot", "object"), "IK + collision of table grasps"
    ),
    "handover": StageSpec(
        "pipeline.stages.handover", ("robot", "object"), "hand-over poses, grasps and pairs"
    ),
    "graph": StageSpec(
        "pipeline.stages.graph", ("robot", "object"), "the super regrasp graph (nodes, edges)"
    ),
    "plan": StageSpec(
        "pipeline.stages.plan", ("robot", "object"), "plan one task (task.init, task.goal)"
    ),
    "queries": StageSpec(
        "pipeline.stages.queries", ("robot", "object"), "random tasks x planners x conditions"
    ),
    "report": StageSpec("pipeline.stages.report", (), "Tables I and II, figures, metrics"),
    "render": StageSpec(
        "pipeline.stages.render", ("robot", "object"), "keyframe strip PNG + GIF of a plan"
    ),
    "view": StageSpec(
        "pipeline.stages.view", ("robot", "object"), "interactive 3-D replay of a plan (viser)"
    ),
    "show_robot": StageSpec(
        "pipeline.stages.show_robot", ("robot",), "PNG of a robot at home with its table"
    ),
    "show": StageSpec("pipeline.stages.show", ("object",), "PNG of an object's grasps/placements"),
}
