"""Arm motion for a regrasp plan (pure): the paper's Section V and Alg. 1.

=============================================  ===========================================
paper                                          module
=============================================  ===========================================
key configurations and the segments between    :mod:`~pipeline.motion.segments`
DD-RRT-Connect (ours) and OMPL RRTConnect      :mod:`~pipeline.motion.ddrrt`
one segment's motion, a whole plan's motion    :mod:`~pipeline.motion.planner`
Alg. 1: block the failed edge, search again    :mod:`~pipeline.motion.replanning`
the motion config (resolutions, limits)        :mod:`~pipeline.motion.params`
the validator every counted trajectory passes  :mod:`~pipeline.motion.validator` (a package:
                                               its own URDF model, the walk, the verdict)
=============================================  ===========================================
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pipeline.motion.params import MotionParams
    from pipeline.motion.planner import MotionResult, plan_motion, plan_segment
    from pipeline.motion.replanning import (
        ReplanOutcome,
        TaskMotion,
        plan_task_motion,
        plan_with_replanning,
    )
    from pipeline.motion.segments import Grip, KeyStep, Segment, expand, key_steps
    from pipeline.motion.validator.trajectory import Trajectory
    from pipeline.motion.validator.verdict import Validation

# Loaded on first use, so that ``pipeline.config`` can import ``motion.params`` without
# pinocchio and coal (the command line's help and errors stay fast).
_EXPORTS = {
    "MotionParams": "params",
    "MotionResult": "planner",
    "plan_motion": "planner",
    "plan_segment": "planner",
    "ReplanOutcome": "replanning",
    "TaskMotion": "replanning",
    "plan_task_motion": "replanning",
    "plan_with_replanning": "replanning",
    "Grip": "segments",
    "KeyStep": "segments",
    "Segment": "segments",
    "expand": "segments",
    "key_steps": "segments",
    "Trajectory": "validator.trajectory",
    "Validation": "validator.verdict",
}
# the validator is pipeline.motion.validator.verdict.validate
__all__ = [
    "Grip",
    "KeyStep",
    "MotionParams",
    "MotionResult",
    "ReplanOutcome",
    "Segment",
    "TaskMotion",
    "Trajectory",
    "Validation",
    "expand",
    "key_steps",
    "plan_motion",
    "plan_segment",
    "plan_task_motion",
    "plan_with_replanning",
]


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value
