"""The partial graphs G_i and G_g of a task (pure): a task pose's feasible grasps of both arms.

A task pose is (placement, x, y, yaw) anywhere on the table (:class:`TaskPose`). Online, for the
initial and the goal pose, :func:`partial_graph` runs IK + collision of every grasp that clears
the table in that placement, for both arms, one batched
:func:`~pipeline.feasibility.grips.table_feasibility` call per arm: the paper's partial
regrasp graphs G_i and G_g (:func:`partial_graphs` computes both in one batch, as a planner
given the task does). :func:`make_query` joins them to a search graph's start and goal nodes
(the paper's five connections, :mod:`pipeline.regrasp.search`); :func:`rest_failure` says whether
the object at either pose touches the robot at rest, where every plan starts and ends.

Searching, the reasons a task has no plan and the rest of the online phase live in
:mod:`pipeline.online`. ``elapsed_s`` of a partial graph is its share of the batch's wall time:
the paper's Table I IK,CD(G_i) and IK,CD(G_g).
"""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from pipeline.feasibility.grips import KeyPoseParams, rest_status, table_feasibility
from pipeline.geometry.poses import world_T_table_obj
from pipeline.regrasp.search import Query
from pipeline.regrasp.super_graph import ARM_NAMES, FloatArray, IntArray, arm_codes
from pipeline.robot.robot import Robot
from pipeline.vocab import GOAL_IN_COLLISION, OK, START_IN_COLLISION


@dataclass(frozen=True)
class TaskPose:
    """An object pose on the table: placement id, (x, y) metres (world frame), yaw radians."""

    placement_id: int
    x: float
    y: float
    yaw: float

    def describe(self) -> str:
        """The pose in words: placement, position (m) and yaw (rad)."""
        xy = f"({self.x:.3f}, {self.y:.3f}) m"
        return f"placement {self.placement_id} at {xy}, yaw {self.yaw:.2f} rad"


@dataclass(frozen=True)
class ObjectGrasps:
    """What online IK needs of an object and the robot's gripper.

    name: the object as registered in the robot (``Robot.add_object``). table_T_obj: (p, 4, 4)
    stable placements; obj_T_grasp: (k, 4, 4) TCP frames; jaw_m, open_jaw_m: (k,) metres;
    accessible: (p, k) bool, the grasp's open gripper clears the table in that placement;
    table_height_m: z of the table top in the world frame.
    """

    name: str
    table_T_obj: FloatArray
    obj_T_grasp: FloatArray
    jaw_m: FloatArray
    open_jaw_m: FloatArray
    accessible: np.ndarray
    table_height_m: float

    @property
    def n_placements(self) -> int:
        """p: the number of stable placements."""
        return len(self.table_T_obj)

    def world_T_obj(self, pose: TaskPose) -> FloatArray:
        """(4, 4) object pose in the world frame."""
        return world_T_table_obj(
            np.array([pose.x]),
            np.array([pose.y]),
            np.array([pose.yaw]),
            self.table_height_m,
            self.table_T_obj[[pose.placement_id]],
        )[0]


@dataclass(frozen=True)
class PartialGraph:
    """G_i or G_g: the feasible grasps of both arms at one pose.

    arm: (n,) int64 (0 right, 1 left); grasp: (n,) int64; q: (n, dof) float64 rad at the grasp;
    world_T_obj: (4, 4); statuses: per arm name, the count of each status over the accessible
    grasps; elapsed_s: wall time of the IK + collision checks.
    """

    pose: TaskPose
    world_T_obj: FloatArray
    arm: IntArray
    grasp: IntArray
    q: FloatArray
    statuses: dict[str, dict[str, int]] = field(default_factory=dict)
    elapsed_s: float = 0.0
    q_pregrasp: FloatArray | None = None  # (n, dof) rad, for motion planning
    q_lift: FloatArray | None = None  # (n, dof) rad

    def __len__(self) -> int:
        return len(self.arm)

    def count(self, arm: int) -> int:
        """Number of grasps of ``arm`` (0 right, 1 left)."""
        return int(np.sum(self.arm == arm))

    def only_arm(self, arm: int) -> PartialGraph:
        """The same partial graph with the other arm's grasps removed."""
        keep = self.arm == arm
        pre = None if self.q_pregrasp is None else self.q_pregrasp[keep]
        lift = None if self.q_lift is None else self.q_lift[keep]
        return replace(
            self,
            arm=self.arm[keep],
            grasp=self.grasp[keep],
            q=self.q[keep],
            q_pregrasp=pre,
            q_lift=lift,
        )


def partial_graph(
    robot: Robot,
    obj: ObjectGrasps,
    pose: TaskPose,
    params: KeyPoseParams,
    arms: Sequence[str] = ARM_NAMES,
) -> PartialGraph:
    """IK + collision of every table-accessible grasp at ``pose``: one batched call per arm."""
    return partial_graphs(robot, obj, [pose], params, arms)[0]


def partial_graphs(
    robot: Robot,
    obj: ObjectGrasps,
    poses: Sequence[TaskPose],
    params: KeyPoseParams,
    arms: Sequence[str] = ARM_NAMES,
) -> list[PartialGraph]:
    """:func:`partial_graph` of several poses (G_i and G_g of a task) in one batched call per
    arm, so that the IK and collision threads share one bigger batch. Every row is computed
    alone, so each graph is the one :func:`partial_graph` gives; the call's wall time is shared
    out as ``elapsed_s`` in proportion to each pose's number of rows."""
    t0 = time.perf_counter()
    world_T = [obj.world_T_obj(p) for p in poses]
    grasps = [np.flatnonzero(obj.accessible[p.placement_id]) for p in poses]
    pose_of = np.repeat(np.arange(len(poses)), [len(g) for g in grasps])
    rows = np.concatenate([np.zeros(0, np.int64), *grasps])
    all_T = np.asarray(world_T).reshape(-1, 4, 4)[pose_of]
    found: list[dict[str, list[np.ndarray]]] = [defaultdict(list) for _ in poses]
    statuses: list[dict[str, dict[str, int]]] = [{} for _ in poses]
    for name in arms:
        res = table_feasibility(
            robot,
            name,
            obj.name,
            all_T,
            obj.obj_T_grasp[rows],
            obj.jaw_m[rows],
            obj.open_jaw_m[rows],
            params,
        )
        for i, got in enumerate(found):
            mine = pose_of == i
            status = res.status[mine]
            ok = status == OK
            got["arm"].append(np.full(int(ok.sum()), arm_codes([name])[0]))
            got["grasp"].append(grasps[i][ok])
            got["q"].append(res.q_grasp[mine][ok])
            got["pre"].append(res.q_pregrasp[mine][ok])
            got["lift"].append(res.q_lift[mine][ok])
            values, counts = np.unique(status, return_counts=True)
            statuses[i][name] = {str(v): int(c) for v, c in zip(values, counts, strict=True)}
    share = (time.perf_counter() - t0) / max(1, len(rows))
    dof = robot.arm(arms[0]).dof if arms else 0
    return [
        PartialGraph(
            pose=pose,
            world_T_obj=world_T[i],
            arm=_cat_int(got["arm"]),
            grasp=_cat_int(got["grasp"]),
            q=_cat_q(got["q"], dof),
            statuses=statuses[i],
            elapsed_s=share * len(grasps[i]),
            q_pregrasp=_cat_q(got["pre"], dof),
            q_lift=_cat_q(got["lift"], dof),
        )
        for i, (pose, got) in enumerate(zip(poses, found, strict=True))
    ]


def rest_failure(robot: Robot, obj: str, init_T: np.ndarray, goal_T: np.ndarray) -> str | None:
    """``start_in_collision`` / ``goal_in_collision`` when the object at the initial / goal pose
    (4, 4) touches the robot at rest (:func:`rest_status`), else None."""
    at_rest = rest_status(robot, obj, np.stack([init_T, goal_T]))
    for status, failure in zip(at_rest, (START_IN_COLLISION, GOAL_IN_COLLISION), strict=True):
        if status != OK:
            return failure
    return None


def _cat_q(parts: list[np.ndarray], dof: int) -> FloatArray:
    return np.concatenate(parts) if parts else np.zeros((0, dof))


def _cat_int(parts: list[np.ndarray]) -> IntArray:
    return np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, np.int64)


def make_query(init: PartialGraph, goal: PartialGraph) -> Query:
    """The search query of two partial graphs (start = G_i, goal = G_g)."""
    return Query(init.arm, init.grasp, goal.arm, goal.grasp, init.q, goal.q)
