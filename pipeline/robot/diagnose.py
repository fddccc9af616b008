"""Why nothing is feasible: the dominant status of a stage's rows, with a hint at its cause.

``ikcd`` and ``handover`` stop (unless ``<stage>.allow_empty``) when they checked rows and none
is feasible for either arm; their one-line message is :func:`why_empty`'s, e.g.
``92 % self_collision (11,020 of 12,000 rows): the home configuration collides at links
torso–arm_left_1_link (self_collision); run stage=robot_setup``.
"""

from __future__ import annotations

from pipeline.robot.robot import Robot
from pipeline.vocab import IK_FAIL, OUT_OF_REACH

HINTS = {
    "self_collision": "the arms hit the robot's own body at the grasps: check the collision "
    "filter (stage=robot_setup, robot.srdf) and the arms' home",
    "table_collision": "the arms or grippers hit the table: check robot.table (height_m, "
    "center_xy_m)",
    "object_collision": "the robot hits the object at every grasp: check the gripper's size "
    "and that the robot's own hand links are not in the way",
    "arm_collision": "the other arm is in the way: check the arms' home",
    IK_FAIL: "is the table within reach? check robot.table and the arms' joint limits",
    OUT_OF_REACH: "the targets are farther than the arms reach: move robot.table (or "
    "handover_box) closer",
}


def dominant(counts: dict[str, int]) -> tuple[str, float]:
    """The most frequent status (ties: by name) and its share of all rows."""
    total = sum(counts.values())
    status = min(counts, key=lambda s: (-counts[s], s))
    return status, counts[status] / total


def why_empty(counts: dict[str, int], robot: Robot) -> str:
    """``<pct> % <status> (<n> of <total> rows): <cause>``; the home configuration's own
    collisions come first when it has any (the usual cause of all-colliding rows)."""
    status, share = dominant(counts)
    total = sum(counts.values())
    head = f"{100 * share:.0f} % {status} ({counts[status]:,} of {total:,} rows)"
    hits = robot.colliding_links()
    if hits:
        links = ", ".join(f"{a}–{b} ({s})" for s, a, b in hits[:3])
        return (
            f"{head}: the home configuration collides at links {links}; run stage=robot_setup "
            "(or fix arms.<arm>.home)"
        )
    few = {a: robot.arm(a).dof for a in robot.arm_names if robot.arm(a).dof < 6}
    if status.endswith(IK_FAIL) and few:
        arms = ", ".join(f"the {a} arm has {n}" for a, n in few.items())
        return (
            f"{head}: {arms} DoF; a grasp fixes the gripper's position and orientation (6 "
            "numbers), which fewer joints reach only on a thin set of poses: give each arm at "
            "least 6 joints (arms.<arm>.joints)"
        )
    hint = next((h for k, h in HINTS.items() if status.endswith(k)), "see the status counts")
    return f"{head}: {hint}"
