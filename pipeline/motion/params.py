"""The parameters of motion planning (light: no heavy imports, the config schema uses it)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class MotionParams:
    """Motion planning parameters: the ``motion:`` config section (values in ``conf/motion/``).

    No defaults here: the values live in one place, the config file.
    """

    planner: str  # rrtconnect | ddrrt
    resolution_rad: float  # max joint step between checked states while searching
    verify_resolution_rad: float  # ... of the final paths (validate at this or coarser)
    # ... and no point of the moving arms, grippers or held object moves farther than this
    # between two checked states of a final path (a bound from joint levers; 0: off)
    verify_step_m: float
    # a conservative sphere proxy answers first (pipeline.motion.proxy): states it proves free
    # skip coal; the answers are coal's either way (false: coal checks every state)
    proxy: bool
    verify_retries: int  # searches again when a path fails verification
    jaw_step_m: float  # jaw states checked at a grasp / release
    # RRTConnect stops after this many motion checks per joint-space segment (deterministic;
    # a search that succeeds needs at most a few hundred), or at time_limit_s, a safety net
    max_motion_checks: int
    time_limit_s: float  # per joint-space segment
    range_rad: float  # RRTConnect extension length; 0: OMPL's default (20 % of extent)
    shortcut: bool
    shortcut_iters: int
    ddrrt_step_deg: float  # one arm (the authors' value)
    ddrrt_step_dual_deg: float  # both arms
    ddrrt_max_iter: int
    cartesian_step_m: float  # IK points along straight TCP lines
    max_joint_step_rad: float  # joint continuity between consecutive Cartesian points
    return_home: bool  # the last arm goes back to its start posture
    dual_arm_handover: bool  # giver's carry and receiver's reach planned together
    max_replans: int  # Alg. 1: blocked-edge removals per task
    # time parameterisation (pipeline.motion.timing) and the validator's timing check
    velocity_rad_s: float  # a joint's velocity limit where the URDF gives none
    acceleration_rad_s2: float  # every joint's acceleration limit (URDFs carry none)
    gripper_speed_m_s: float  # jaw opening / closing speed at grasps, releases, preshapes
    timing_dt_s: float  # the timed trajectory's sample step
