"""Arm motion for a regrasp plan (pure): the paper's Section V and Alg. 1.

=============================================  ===========================================
paper                                          module
=============================================  ===========================================
key configurations and the segments between    :mod:`~pipeline.motion.segments`
DD-RRT-Connect (ours) and OMPL RRTConnect      :mod:`~pipeline.motion.ddrrt`
one segment's motion, a whole plan's motion    :mod:`~pipeline.motion.planner`
Alg. 1: block the failed edge, search again    :mod:`~pipeline.motion.replanning`
the validator every counted trajectory passes  :mod:`~pipeline.motion.validate`
=============================================  ===========================================
"""

from pipeline.motion.planner import MotionParams, MotionResult, plan_motion, plan_segment
from pipeline.motion.replanning import (
    ReplanOutcome,
    TaskMotion,
    plan_task_motion,
    plan_with_replanning,
)
from pipeline.motion.segments import Grip, KeyStep, Segment, expand, key_steps
from pipeline.motion.validate import Trajectory, Validation, validate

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
    "validate",
]
