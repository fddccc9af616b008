"""Cartesian segments of a redundant arm: hrp2kai's 7-dof arms, whose grip configurations (grasp,
pre-grasp, lift: separate IK solves) lie apart in the null space."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
import trimesh

import pipeline.motion.planner as planner
from pipeline.feasibility.grips import table_feasibility
from pipeline.motion.segments import Grip, KeyStep, Segment, expand
from tests.motion.conftest import BLOCK, FAST, JAW, KEY, grasp_table, mark
from tests.robot.helpers import load

CARTESIAN = ("approach", "lift", "descend", "retreat")
# object poses (x, y, yaw) where a grip's straight moves jumped with home-pulled IK solutions
POSES = ((0.4, 0.0, 2.4), (0.5, -0.15, 1.6))


@lru_cache(maxsize=1)
def hrp2kai():  # noqa: ANN201 - Robot
    robot = load("hrp2kai")
    mesh = trimesh.creation.box(extents=BLOCK)
    robot.add_object("block", [(mesh.vertices, mesh.faces)])
    return robot


def cartesian_segments() -> list[Segment]:
    """Approach, lift, descend and retreat of every feasible right-arm grip at POSES (pick,
    carry in place, place)."""
    robot, G = hrp2kai(), grasp_table()
    n, out = len(G), []
    for x, y, yaw in POSES:
        T = np.eye(4)
        c, s = np.cos(yaw), np.sin(yaw)
        T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        T[:3, 3] = (x, y, robot.table.height_m + BLOCK[2] / 2)
        f = table_feasibility(
            robot, "right", "block", np.repeat(T[None], n, 0), G, np.full(n, JAW),
            np.full(n, JAW + 0.004), KEY,
        )  # fmt: skip
        for g in np.flatnonzero(f.status == "ok"):
            grip = Grip(
                "right", int(g), T, G[g], JAW, JAW + 0.004, f.q_grasp[g], f.q_pregrasp[g],
                f.q_lift[g],
            )  # fmt: skip
            steps = [KeyStep(k, grip, mark(i)) for i, k in enumerate(("pick", "transfer", "place"))]
            out += [s for s in expand(robot, steps) if s.kind in CARTESIAN]
    return out


@pytest.mark.slow  # ~30 s: a redundant arm's straight moves at many grasps
def test_straight_moves_of_a_redundant_arm_follow_the_line() -> None:
    robot, segs = hrp2kai(), cartesian_segments()
    assert len(segs) >= 16
    idx = robot.arm("right").q_idx
    for seg in segs:
        res = planner.plan_segment(robot, "block", seg, FAST)
        assert res.ok and res.planner == "cartesian", (seg.kind, res.cause)
        q = res.path[:, idx]
        assert np.abs(np.diff(q, axis=0)).max() <= FAST.max_joint_step_rad
        assert np.allclose(q[0], seg.q_start[idx]) and np.allclose(q[-1], seg.q_goal[idx])
        tcp = robot.fk("right", q)[:, :3, 3]
        line = (tcp[-1] - tcp[0]) / np.linalg.norm(tcp[-1] - tcp[0])
        assert np.abs(np.cross(tcp - tcp[0], line)).max() < 1e-3


def test_home_pulled_solutions_jump_on_those_moves(monkeypatch: pytest.MonkeyPatch) -> None:
    """Why :func:`tracking_ik`: with the solver's null-space pull towards home, IK along the
    line leaves the seeds and some of these moves fail as discontinuous."""
    robot, segs = hrp2kai(), cartesian_segments()
    monkeypatch.setattr(planner, "tracking_ik", lambda params: params)
    causes = [planner.plan_segment(robot, "block", s, FAST).cause for s in segs]
    assert causes.count("cartesian_discontinuity") >= 2
