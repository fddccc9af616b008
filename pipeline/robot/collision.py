"""Batched collision checks in C++: pinocchio geometry pools over coal primitives.

:class:`CollisionScene` is the robot with its grippers, the table, obstacles and (optionally)
objects, built once per process, in three layers:

================================  =================================================================
module                            what it holds
================================  =================================================================
:mod:`~pipeline.robot.collision_scene`  the scene core: one pinocchio model extended with finger
                                  and object joints, its geometry, the category pair sets and
                                  their pools, extended ``q``, broad-phase boxes
:mod:`~pipeline.robot.collision_objects`  an object's convex parts against the robot: its pools
                                  and broad phase
:mod:`~pipeline.robot.collision_pairs`  coal pair by pair after the broad phase; combinations of
                                  two arms' configurations (:meth:`~CollisionScene.check_pairs`)
this module                       :meth:`~CollisionScene.check` and the views for debugging
================================  =================================================================

Categories run in the order of :data:`CATEGORIES`, each only on the rows still ``ok``, and stop
at the first colliding pair; no contacts are computed. The broad phase (object rows and large
batches of robot rows in :meth:`CollisionScene.check`, every row of
:meth:`~CollisionScene.check_pairs`; :mod:`pipeline.robot.broadphase`) proves, before coal, that
a row cannot collide. :meth:`CollisionScene.check` sends the robot categories to coal pair by
pair (:mod:`~pipeline.robot.collision_pairs`) only for batches of at least :data:`PAIR_ROWS` rows
with few near pairs (the Python around it costs ~0.4 ms a call, and on random whole-robot
configurations, 4-7 near pairs a near row, the pools are faster); else one pool per category.
The statuses are the ones coal gives on every pair of every row either way
(``tests/robot/test_pair_broadphase.py``).
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from pipeline.robot.broadphase import near_pairs
from pipeline.robot.collision_pairs import PairChecks
from pipeline.robot.collision_scene import ENVIRONMENT, ROBOT_PAIR_SETS, STATUS_DTYPE
from pipeline.robot.model import BODY
from pipeline.vocab import COLLISIONS as CATEGORIES
from pipeline.vocab import OK

# check's robot categories go to coal pair by pair (after the broad phase) in batches of at least
# PAIR_ROWS rows with at most MAX_NEAR_PAIRS near pairs a row, else one pool per category: per
# row, measured on the paper-scale hand-over and queries stages of nextage x ttube, 2^8-2^12
# rows 5-8 us pair by pair vs 7-15 us pooled; below 2^5 rows the pool is 1.3-4x faster, and on
# random whole-robot configurations (4.7-6.7 near pairs a near row) 1.5x faster
PAIR_ROWS = 256
PAIR_PROBE_ROWS = 64
MAX_NEAR_PAIRS = 3.0
BOX_ROWS = 8192  # robot rows get their broad-phase boxes this many at a time (~4 kB a row)

__all__ = ["CATEGORIES", "OK", "STATUS_DTYPE", "CollisionScene"]


class CollisionScene(PairChecks):
    """The robot with grippers, table and (optionally) objects, as pinocchio geometry pools.

    Build once per process (not picklable). ``n_threads`` threads per batch call.
    """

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
        """Per-row collision status for robot configurations.

        q: (n, nq) rad. jaw_m: per arm, jaw width (m), scalar or (n,). obj: a registered object
        placed at world_T_obj (n, 4, 4) / (4, 4), or held by arm ``held_by`` at tcp_T_obj
        (object pose in that TCP frame; the holding gripper is not checked against it; a held
        object is checked against the table when ``object_vs_table``).
        Returns (n,) '<U16': 'ok' or the first failing of ``categories`` (in CATEGORIES order).
        """
        pose = None
        if obj is not None:
            if held_by is not None:
                if tcp_T_obj is None:
                    raise ValueError("held_by needs tcp_T_obj")
                pose = (held_by, tcp_T_obj)
            else:
                if world_T_obj is None:
                    raise ValueError("an object needs world_T_obj or held_by + tcp_T_obj")
                pose = ("world", world_T_obj)
        Q = self.extended_q(q, jaw_m, pose)
        code = np.zeros(len(Q), dtype=np.int8)
        robot_cats = tuple(c for c in CATEGORIES if c in ROBOT_PAIR_SETS and c in categories)
        if robot_cats and self._pairwise(Q, robot_cats):
            # per block of rows: the boxes, then per category coal on the pairs that may touch
            for lo in range(0, len(Q), BOX_ROWS):
                block = np.arange(lo, min(lo + BOX_ROWS, len(Q)))
                box = self.world_boxes(Q[block])
                for cat in robot_cats:
                    todo = np.flatnonzero(code[block] == 0)
                    if len(todo) == 0:
                        break
                    at = block[todo]
                    rows_q = lambda r, at=at: Q[at[r]]  # noqa: E731
                    hit = self._near_collides(rows_q, box, box, todo, todo, self._cat_pairs(cat))
                    code[at[hit]] = CATEGORIES.index(cat) + 1
        elif robot_cats:
            # one pass with every robot pair; only the colliding rows are then classified
            hit = np.flatnonzero(self._run(self._combined_pool(robot_cats), Q))
            for cat in robot_cats:
                todo = hit[code[hit] == 0]
                if len(todo) == 0:
                    break
                sub = self._run(self._pools[ROBOT_PAIR_SETS[cat]], Q[todo])
                code[todo[sub]] = CATEGORIES.index(cat) + 1
        if pose is not None and "object_collision" in categories:
            assert obj is not None
            todo = np.flatnonzero(code == 0)
            if len(todo) and self._tree() is not None:  # the broad phase, then coal
                todo = self._maybe_near(obj, pose[0], object_vs_table, Q, todo)
            if len(todo):
                pool = self._object_pool(obj, pose[0], object_vs_table)
                sub = self._run(pool, Q[todo])
                code[todo[sub]] = CATEGORIES.index("object_collision") + 1
        names = np.array((OK, *CATEGORIES), dtype=STATUS_DTYPE)
        return names[code]

    def _pairwise(self, Q: np.ndarray, cats: tuple[str, ...]) -> bool:
        """Whether :meth:`check` sends the robot categories of these rows to coal pair by pair
        (:meth:`_near_collides`) rather than one pool per category: both give the same
        statuses; the pairs are faster on a batch of at least PAIR_ROWS rows whose first
        PAIR_PROBE_ROWS rows have at most MAX_NEAR_PAIRS pairs per row whose boxes may touch."""
        if len(Q) < PAIR_ROWS or self._tree() is None:
            return False
        head = Q[:PAIR_PROBE_ROWS]
        box, idx = self.world_boxes(head), np.arange(len(head))
        pairs = np.ascontiguousarray(np.concatenate([self._cat_pairs(c) for c in cats]))
        rows, _ = near_pairs(
            box, box, idx, idx, pairs, self._half, self._half, self._threads(len(head))
        )
        return len(rows) <= MAX_NEAR_PAIRS * len(head)

    def shapes_at(
        self, q: np.ndarray, jaw_m: dict[str, float | np.ndarray] | None = None
    ) -> list[tuple[str, str, coal.CollisionGeometry, np.ndarray]]:
        """Every robot, gripper and table shape at one configuration q (nq,) rad, for views.

        Returns [(name, owner, coal shape, world_T_shape (4, 4) metres)]; owner is 'body', an
        arm name or 'table'.
        """
        Q = self.extended_q(np.asarray(q, dtype=np.float64)[None], jaw_m)[0]
        data, gdata = self.model.createData(), self.geom.createData()
        pin.framesForwardKinematics(self.model, data, Q)
        pin.updateGeometryPlacements(self.model, data, self.geom, gdata)
        return [
            (g.name, g.owner, self.geom.geometryObjects[k].geometry, gdata.oMg[k].homogeneous)
            for k, g in enumerate(self.info)
        ]

    def table_body_overlap(self) -> list[str]:
        """Names of the body's (non-arm) geometries that intersect the table box."""
        body = {g.name for g in self.info if g.owner == BODY}
        return [b for b, _ in self.environment_overlaps(self.q_default, ("table",)) if b in body]

    def environment_overlaps(
        self, Q: np.ndarray, owners: tuple[str, ...] = ENVIRONMENT
    ) -> list[tuple[str, str]]:
        """(robot geometry, table or obstacle) name pairs in collision at one extended
        configuration Q (nq_ext,), the body included (which moving checks leave out)."""
        gm = self.geom.clone()
        env = [i for i, g in enumerate(self.info) if g.owner in owners]
        rob = [i for i, g in enumerate(self.info) if g.owner not in (*ENVIRONMENT, "object")]
        pairs = [(i, e) for e in env for i in rob]
        if not pairs:
            return []
        for i, e in pairs:
            gm.addCollisionPair(pin.CollisionPair(i, e))
        gd, data = gm.createData(), self.model.createData()
        pin.computeCollisions(self.model, data, gm, gd, Q, False)
        return [
            (self.info[i].name, self.info[e].name)
            for k, (i, e) in enumerate(pairs)
            if gd.collisionResults[k].isCollision()
        ]

    def colliding_pairs(self, q: np.ndarray, category: str) -> list[tuple[str, str]]:
        """Names of the colliding geometry pairs of one configuration (for debugging / tests)."""
        gm = self.geom.clone()
        for i, j in self._pair_sets[category.split("_")[0]]:
            gm.addCollisionPair(pin.CollisionPair(i, j))
        gd = gm.createData()
        data = self.model.createData()
        Q = self.extended_q(q)[0]
        pin.computeCollisions(self.model, data, gm, gd, Q, False)
        out = []
        for k, cp in enumerate(gm.collisionPairs):
            if gd.collisionResults[k].isCollision():
                out.append((self.info[cp.first].name, self.info[cp.second].name))
        return out
