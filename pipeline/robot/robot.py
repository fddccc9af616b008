"""The :class:`Robot` that stages use: kinematics, batched IK per arm and collision checks.

Pure: build it from the URDF text and plain arrays (``pipeline.inputs.robot.load_robot`` does that
from a config). Heavy members (IK seed tables, collision pools) are built lazily, once per process;
never pickle a Robot: ship the config and rebuild it in the worker.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.robot.chain import fk
from pipeline.robot.collision import CATEGORIES, OK, STATUS_DTYPE, CollisionScene
from pipeline.robot.collision_scene import TableSpec
from pipeline.robot.gripper import Gripper
from pipeline.robot.ik import IKParams, IKSolver
from pipeline.robot.model import Arm, RobotModel
from pipeline.robot.obstacles import Obstacle
from pipeline.vocab import IK_FAIL, OUT_OF_REACH


@dataclass(frozen=True)
class Box3:
    """An axis-aligned box in the world frame, metres."""

    min_m: tuple[float, float, float]
    max_m: tuple[float, float, float]


class Robot:
    """A dual-arm robot with grippers, its table and hand-over workspace (world = URDF root)."""

    def __init__(
        self,
        model: RobotModel,
        grippers: dict[str, Gripper],
        table: TableSpec | None = None,
        handover_box: Box3 | None = None,
        ik_params: IKParams | None = None,
        n_threads: int = 1,
        obstacles: tuple[Obstacle, ...] = (),
    ) -> None:
        self.model = model
        self.name = model.name
        self.grippers = dict(grippers)
        self.table = table
        self.handover_box = handover_box
        self.ik_params = ik_params or IKParams()
        self.n_threads = n_threads
        self.obstacles = tuple(obstacles)  # a scene's, checked as the table is
        self.urdf_path: str | None = None  # the description file, when built from one
        self._ik: dict[tuple[str, IKParams], IKSolver] = {}
        self._scene: CollisionScene | None = None
        self._reach = {a: _reach_bound(arm) for a, arm in model.arms.items()}
        # folders of package:// mesh paths (set by pipeline.inputs.robot; read by the validator)
        self.package_dirs: tuple[Path, ...] = ()
        self.dropped_links: tuple[str, ...] = ()  # links without collision (robot.drop_links)
        # the robot maker's SRDFs and the link-name prefix of each (robot.srdf, cell parts)
        self.srdf_sources: tuple[tuple[str, str], ...] = ()
        # arm -> the finger joints of the robot's own hand, where that hand is its gripper
        self.hand_fingers: dict[str, tuple[str, ...]] = {}
        self._object_radius: dict[str, float] = {}
        self._levers: dict[str, np.ndarray] = {}

    # ------------------------------------------------------------------ layout
    @property
    def arm_names(self) -> tuple[str, ...]:
        """The arm names, in the model's order."""
        return tuple(self.model.arms)

    @property
    def nq(self) -> int:
        """Length of the robot's configuration (all arm joints; locked joints are not in q)."""
        return self.model.nq

    @property
    def q_home(self) -> np.ndarray:
        """(nq,) rad."""
        return self.model.q_home.copy()

    def arm(self, name: str) -> Arm:
        """The arm ``name``; KeyError if there is none."""
        if name not in self.model.arms:
            raise KeyError(f"unknown arm '{name}'; arms are: {', '.join(self.model.arms)}")
        return self.model.arms[name]

    def flange_T_tcp(self, arm: str) -> np.ndarray:
        """(4, 4) float64, metres: the arm's TCP in its flange frame (the gripper's mount
        included)."""
        return self.arm(arm).flange_T_tcp.copy()

    def full_q(self, arm_q: dict[str, np.ndarray], base: np.ndarray | None = None) -> np.ndarray:
        """Robot configurations (n, nq) rad from per-arm q (n, dof); other joints from ``base``
        ((nq,) or (n, nq), default home)."""
        n = max(
            (np.asarray(v).reshape(-1, self.arm(a).dof).shape[0] for a, v in arm_q.items()),
            default=1,
        )
        q = np.array(np.broadcast_to(self.q_home if base is None else base, (n, self.nq)))
        for a, v in arm_q.items():
            q[:, self.arm(a).q_idx] = np.asarray(v, dtype=np.float64).reshape(-1, self.arm(a).dof)
        return q

    def arm_q(self, arm: str, q: np.ndarray) -> np.ndarray:
        """The arm's joints (n, dof) from robot configurations (n, nq)."""
        return np.asarray(q, dtype=np.float64).reshape(-1, self.nq)[:, self.arm(arm).q_idx]

    # ------------------------------------------------------------------ kinematics
    def fk(self, arm: str, q_arm: np.ndarray) -> np.ndarray:
        """world_T_tcp: (n, 4, 4) float64, metres, for q_arm: (n, dof) rad ((dof,) -> (4, 4))."""
        return fk(self.arm(arm).chain, q_arm)

    def ik_solver(self, arm: str, params: IKParams | None = None) -> IKSolver:
        """The arm's solver for ``params`` (default: the robot's), built once per process."""
        key = (arm, params or self.ik_params)
        if key not in self._ik:
            a = self.arm(arm)
            self._ik[key] = IKSolver(a.chain, a.home, key[1], self.n_threads)
        return self._ik[key]

    def ik(
        self,
        arm: str,
        world_T_tcp: np.ndarray,
        seed: np.ndarray | None = None,
        params: IKParams | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Batched IK of one arm.

        world_T_tcp: (n, 4, 4) float64, metres. seed: (dof,) or (n, dof) rad (default home).
        params: solver settings (default the robot's; batch stages pass fewer, shorter restarts).
        Returns q: (n, dof) float64 rad and status: (n,) '<U16', 'ok' | 'ik_fail' |
        'out_of_reach' (farther from the shoulder than the arm can stretch).
        Tolerances: IKParams.tol_m (0.1 mm) and tol_rad (1e-3 rad).
        """
        T = np.asarray(world_T_tcp, dtype=np.float64).reshape(-1, 4, 4)
        centre, radius = self._reach[arm]
        far = np.linalg.norm(T[:, :3, 3] - centre, axis=1) > radius
        q = np.empty((len(T), self.arm(arm).dof))
        ok = np.zeros(len(T), dtype=bool)
        near = np.flatnonzero(~far)
        a = self.arm(arm)
        s = a.home if seed is None else np.asarray(seed, dtype=np.float64)
        s_rows = np.broadcast_to(s, (len(T), a.dof))
        q[near], ok[near] = self.ik_solver(arm, params).solve(T[near], s_rows[near])
        q[far] = s_rows[far]
        status = np.where(ok, OK, np.where(far, OUT_OF_REACH, IK_FAIL)).astype(STATUS_DTYPE)
        return q, status

    def ik_free(
        self,
        arm: str,
        world_T_tcp: np.ndarray,
        base_q: np.ndarray | None = None,
        seed: np.ndarray | None = None,
        attempts: int = 4,
        rng_seed: int = 0,
        params: IKParams | None = None,
        **check_kw: object,
    ) -> tuple[np.ndarray, np.ndarray]:
        """IK whose solutions are also collision-free, retrying colliding rows from new seeds.

        world_T_tcp: (n, 4, 4) m; base_q: the other joints, (nq,) or (n, nq) rad (default
        home); ``check_kw``: :meth:`check` arguments (jaw_m, obj, world_T_obj, held_by, ...),
        arrays with a leading axis n are taken per row. Up to ``attempts`` IK solutions per
        target (the seed, then in-limit seeds picked from the IK seed table by a hash of the
        target and ``rng_seed``: a row's result does not depend on the rest of the batch).
        Returns q: (n, dof) rad and status (n,) '<U16': 'ok', 'ik_fail', 'out_of_reach' or the
        collision category of the first solution found.
        """
        T = np.asarray(world_T_tcp, dtype=np.float64).reshape(-1, 4, 4)
        n = len(T)
        base = np.broadcast_to(self.q_home if base_q is None else base_q, (n, self.nq))
        q, status = self.ik(arm, T, seed, params)
        solved = np.flatnonzero(status == OK)
        status[solved] = self._check_rows(arm, q, base, solved, n, check_kw)
        for k in range(1, attempts):
            redo = np.flatnonzero(np.isin(status, CATEGORIES))
            if len(redo) == 0:
                break
            seeds = self._retry_seeds(arm, T[redo], k, rng_seed)
            q2, st2 = self.ik(arm, T[redo], seeds, params)
            got = redo[st2 == OK]
            if len(got) == 0:
                continue
            q_try = q.copy()
            q_try[got] = q2[st2 == OK]
            free = got[self._check_rows(arm, q_try, base, got, n, check_kw) == OK]
            q[free], status[free] = q_try[free], OK
        return q, status

    def _retry_seeds(self, arm: str, T: np.ndarray, attempt: int, rng_seed: int) -> np.ndarray:
        """(n, dof) seeds that depend only on each target pose, the attempt and rng_seed."""
        table = self.ik_solver(arm).table_configs()
        words = np.ascontiguousarray(T, dtype=np.float64).reshape(len(T), 16).view(np.uint64)
        h = np.full(
            len(T), 0xCBF29CE484222325 ^ (rng_seed * 0x9E3779B97F4A7C15 + attempt), dtype=np.uint64
        )
        for j in range(16):  # FNV-1a over the 16 words of each pose
            h = (h ^ words[:, j]) * np.uint64(0x100000001B3)
        return table[(h % np.uint64(len(table))).astype(np.int64)]

    def _check_rows(self, arm, q, base, rows, n, check_kw) -> np.ndarray:
        """Collision status of ``rows`` with ``q`` (n, dof) set into ``base`` (n, nq)."""
        if len(rows) == 0:
            return np.empty(0, dtype=STATUS_DTYPE)
        kw = {k: _take(v, rows, n) for k, v in check_kw.items()}
        return self.check(self.full_q({arm: q[rows]}, base[rows]), **kw)  # type: ignore[arg-type]

    # ------------------------------------------------------------------ collision
    @property
    def scene(self) -> CollisionScene:
        """The collision scene of robot, grippers, table and obstacles (built on first use)."""
        if self._scene is None:
            self._scene = CollisionScene(
                self.model, self.grippers, self.table, self.n_threads, self.obstacles
            )
        return self._scene

    def add_object(self, name: str, parts: list[tuple[np.ndarray, np.ndarray]]) -> None:
        """Register an object for collision checks by its convex parts (object frame, metres)."""
        self.scene.add_object(name, parts)
        norms = [np.linalg.norm(np.asarray(v, dtype=np.float64), axis=1).max() for v, _ in parts]
        self._object_radius[name] = float(max(norms, default=0.0))

    def object_radius(self, name: str) -> float:
        """The largest distance (m) of a registered object's points from its frame's origin."""
        return self._object_radius[name]

    def levers(self, arm: str) -> np.ndarray:
        """(dof,) metres per joint unit: a bound on how far any point of the arm's links and
        gripper (not a held object) moves per radian (revolute) or metre (prismatic) of each
        joint. A revolute joint's lever is the farthest such point from its origin: the chain's
        link offsets after it plus the largest geometry radius of a body beyond (coal's local
        AABB radius about the body's joint), the gripper's about the TCP."""
        if arm in self._levers:
            return self._levers[arm]
        a = self.arm(arm)
        c = a.chain
        geom = self.model.geom
        body_r = np.zeros(a.dof)
        for k, jid in enumerate(a.joint_ids):
            for go in geom.geometryObjects:
                if int(go.parentJoint) != int(jid):
                    continue
                go.geometry.computeLocalAABB()
                centre = go.placement.act(np.asarray(go.geometry.aabb_center))
                body_r[k] = max(body_r[k], np.linalg.norm(centre) + go.geometry.aabb_radius)
        g = self.grippers[arm]
        grip_r = float(np.linalg.norm(g.palm_size_m)) + g.finger_length_m + g.stroke_max_m
        link = np.array([np.linalg.norm(P[:3, 3]) for P in c.parent_T_joint[1:]] + [0.0])
        out = np.zeros(a.dof)
        for i in range(a.dof):
            reach, best = 0.0, 0.0
            for k in range(i, a.dof):
                best = max(best, reach + body_r[k])
                reach += link[k]
            best = max(best, reach - link[-1] + np.linalg.norm(c.last_T_tcp[:3, 3]) + grip_r)
            out[i] = best if c.kind[i] == 0 else 1.0
        self._levers[arm] = out
        return out

    def in_scene(self, table: TableSpec | None, obstacles: tuple[Obstacle, ...]) -> Robot:
        """The same robot in another cell: ``table`` (None: keep this one's) and obstacles.

        Shares the model and the IK solvers; objects must be registered again. The home
        configuration is not checked here (:func:`pipeline.inputs.scene.robot_in_scene` does).
        """
        out = Robot(
            self.model,
            self.grippers,
            self.table if table is None else table,
            self.handover_box,
            self.ik_params,
            self.n_threads,
            obstacles,
        )
        out.urdf_path, out.package_dirs = self.urdf_path, self.package_dirs
        out.dropped_links, out.srdf_sources = self.dropped_links, self.srdf_sources
        out.hand_fingers = self.hand_fingers
        out._ik = self._ik
        return out

    def check(
        self,
        q: np.ndarray,
        jaw_m: dict[str, float | np.ndarray] | None = None,
        obj: str | None = None,
        world_T_obj: np.ndarray | None = None,
        held_by: str | None = None,
        tcp_T_obj: np.ndarray | None = None,
        object_vs_table: bool = True,
        categories: tuple[str, ...] = CATEGORIES,
    ) -> np.ndarray:
        """Per-row status (n,) '<U16' of robot configurations q (n, nq) rad; see
        :meth:`CollisionScene.check` for the object arguments. 'ok' or one of CATEGORIES."""
        return self.scene.check(
            q, jaw_m, obj, world_T_obj, held_by, tcp_T_obj, object_vs_table, categories
        )

    def colliding_links(self, q: np.ndarray | None = None) -> list[tuple[str, str, str]]:
        """(status, link_a, link_b) of every colliding pair at one configuration q (nq,) rad
        (default home), grippers open: self, table and other-arm collisions; gripper shapes
        are named by :func:`~pipeline.robot.collision_scene.mounted_gripper_link`
        (``<arm>_gripper``)."""
        q = self.q_home if q is None else np.asarray(q, dtype=np.float64)
        link = {g.name: g.link for g in self.scene.info}
        out = set()
        for cat in ("self_collision", "table_collision", "arm_collision"):
            for a, b in self.scene.colliding_pairs(q, cat):
                la, lb = sorted((link[a], link[b]))
                out.add((cat, la, lb))
        return sorted(out, key=lambda h: (CATEGORIES.index(h[0]), h[1], h[2]))


def _take(value: object, rows: np.ndarray, n: int) -> object:
    """Rows of per-row arguments (arrays with leading axis n, also inside dicts)."""
    if isinstance(value, dict):
        return {k: _take(v, rows, n) for k, v in value.items()}
    if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == n:
        if not (value.shape == (4, 4) and n == 4):
            return value[rows]
    return value


def _reach_bound(arm: Arm) -> tuple[np.ndarray, float]:
    """A sphere (centre at the first joint, m) that contains every TCP position of the arm."""
    c = arm.chain
    centre = c.parent_T_joint[0][:3, 3].copy()
    lengths = [np.linalg.norm(P[:3, 3]) for P in c.parent_T_joint[1:]]
    radius = float(np.sum(lengths) + np.linalg.norm(c.last_T_tcp[:3, 3]))
    prismatic = float(np.sum(np.maximum(np.abs(c.lower), np.abs(c.upper))[c.kind == 1]))
    return centre, radius + prismatic + 1e-6
