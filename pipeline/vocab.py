"""The pipeline's vocabulary: arm names and codes, planners, conditions, statuses.

Tables store an arm as its name (``right`` / ``left``) in every table but the graph's
``nodes``, where it is the code below (0 right, 1 left, -1 shared), the index of
:data:`ARM_NAMES`. Statuses are strings in a table's ``status`` column; ``ok`` means feasible.
"""

from __future__ import annotations

from typing import Literal

RIGHT, LEFT = 0, 1
ARM_CODES = (RIGHT, LEFT)
ARM_NAMES = ("right", "left")  # ARM_NAMES[code]

Planner = Literal["single", "dual", "auto"]
PLANNERS: tuple[Planner, ...] = ("single", "dual", "auto")
CONDITIONS = ("ir-gr", "il-gl", "ir-gl", "il-gr")  # (start arm, goal arm): the paper's Table II
MOTION_PLANNERS = ("rrtconnect", "ddrrt")

# feasibility statuses (the ``status`` column of ikcd, handover_grasps, handover_pairs, ...)
OK = "ok"
IK_FAIL = "ik_fail"
OUT_OF_REACH = "out_of_reach"
COLLISIONS = ("self_collision", "table_collision", "arm_collision", "object_collision")
PREGRASP_IK_FAIL = "pregrasp_ik_fail"
LIFT_IK_FAIL = "lift_ik_fail"
PREGRASP_COLLISION = "pregrasp_collision"
LIFT_COLLISION = "lift_collision"
APPROACH_CONE = "approach_cone"
GRIPPER_COLLISION = "gripper_collision"
ARM_COLLISION = "arm_collision"
APPROACH_COLLISION = "approach_collision"  # a hand-over pair: an arm at its pre-grasp hits the
# other arm holding the object at its grasp (the receiver's approach, the giver's retreat)
RELEASE_COLLISION = "release_collision"  # a hand-over pair: an arm's fingers, open at its grasp,
# hit the other arm holding the object at its grasp (the giver's release, the receiver's grasp)
NOT_CHECKED = "not_checked"  # a hand-over pair left out by handover.max_pairs_per_pose

# why a task has no plan (the ``failure`` column of results)
NOT_APPLICABLE = "not_applicable"  # e.g. the single planner under ir-gl
NO_START_GRASP = "no_start_grasp"  # no feasible grasp of the start arm(s) at the initial pose
NO_GOAL_GRASP = "no_goal_grasp"  # no feasible grasp of the goal arm(s) at the goal pose
DISCONNECTED = "disconnected"  # G_i and G_g are not connected in this planner's graph
# why a plan's motion fails before any planning (``motion: <failure>`` in results)
START_IN_COLLISION = "start_in_collision"  # the object at the initial pose touches the robot
GOAL_IN_COLLISION = "goal_in_collision"  # ... at the goal pose; both: the robot at rest (home)
