"""Feasibility of grips (pure): IK and collision checks, the offline work of the paper's Sec. III.

=============================================  ===========================================
paper                                          module
=============================================  ===========================================
key poses (grasp, pre-grasp, lift), IK + CD    :mod:`~pipeline.feasibility.grips`
of one grip at a table or hand-over pose
the table grips of an arm, IK warm-started     :mod:`~pipeline.feasibility.waves`
over the table cells (the ``ikcd`` stage)
hand-over grips, gripper-pair clearance and    :mod:`~pipeline.feasibility.handover`
the (left, right) pairs (``handover``)
=============================================  ===========================================
"""

from pipeline.feasibility.grips import (
    KeyPoseParams,
    TableFeasibility,
    handover_feasibility,
    table_feasibility,
)
from pipeline.feasibility.handover import HandoverSpec, gripper_pair_clear, solve_poses
from pipeline.feasibility.waves import table_feasibility_in_waves

__all__ = [
    "HandoverSpec",
    "KeyPoseParams",
    "TableFeasibility",
    "gripper_pair_clear",
    "handover_feasibility",
    "solve_poses",
    "table_feasibility",
    "table_feasibility_in_waves",
]
