"""Table feasibility in waves: IK warm-started from a neighbouring table cell's solution (pure).

The ``ikcd`` stage checks every (pose, grasp) of an arm. Poses that differ only by their table
cell form a *family* (placement, yaw); IK runs in waves over the cells, and each row of a wave
starts from the solution of the same family and grasp at the latest earlier wave that solved,
instead of the arm's home. Neighbouring cells need small joint changes, so most rows converge on
the first try.
"""

from __future__ import annotations

import numpy as np

from pipeline.feasibility.grips import KeyPoseParams, TableFeasibility, table_feasibility
from pipeline.robot.collision import OK
from pipeline.robot.robot import Robot


def table_feasibility_in_waves(
    robot: Robot,
    arm: str,
    obj: str,
    world_T_obj: np.ndarray,
    obj_T_grasp: np.ndarray,
    jaw_m: np.ndarray,
    open_jaw_m: np.ndarray,
    params: KeyPoseParams,
    wave: np.ndarray,
    family: np.ndarray,
) -> TableFeasibility:
    """:func:`~pipeline.feasibility.grips.table_feasibility` of n rows, wave by wave.

    world_T_obj, obj_T_grasp: (n, 4, 4) metres; jaw_m, open_jaw_m: (n,) metres; wave: (n,) int,
    the row's table cell in visiting order; family: (n,) int64, equal for rows whose solutions
    seed each other (same grasp, same placement and yaw), one row per wave in each family.
    """
    n, dof = len(world_T_obj), robot.arm(arm).dof
    status = np.empty(n, dtype="<U20")
    qs = {k: np.full((n, dof), np.nan) for k in ("q_grasp", "q_pregrasp", "q_lift")}
    seeds = np.broadcast_to(robot.arm(arm).home, (n, dof)).copy()
    _, group = np.unique(family, return_inverse=True)
    last_q = np.zeros((int(group.max(initial=-1)) + 1, dof))
    have = np.zeros(len(last_q), dtype=bool)
    for w in np.unique(wave):
        rows = np.flatnonzero(wave == w)
        warm = rows[have[group[rows]]]
        seeds[warm] = last_q[group[warm]]
        res = table_feasibility(
            robot,
            arm,
            obj,
            world_T_obj[rows],
            obj_T_grasp[rows],
            jaw_m[rows],
            open_jaw_m[rows],
            params,
            seeds[rows],
        )
        status[rows] = res.status
        for k in qs:
            qs[k][rows] = getattr(res, k)
        solved = rows[res.status == OK]
        last_q[group[solved]] = qs["q_grasp"][solved]
        have[group[solved]] = True
    return TableFeasibility(status, qs["q_grasp"], qs["q_pregrasp"], qs["q_lift"])
