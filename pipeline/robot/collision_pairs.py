"""Collision checks pair by pair, and of combinations of two arms' configurations.

The broad phase (:mod:`pipeline.robot.broadphase`) proves, before coal, that a row cannot
collide. For the robot's own pairs it also lists, on the other rows, the pairs whose boxes may
touch; coal then checks only those, one pool of that single pair per call over its rows
(:meth:`PairChecks._near_collides`): a hand-over row has 1-2 such pairs of the ~100 of its
category, and a pool of two geometries skips the placements and the AABB tree of all the others
(about 13 -> 2 us a row). The statuses are the ones coal gives on every pair of every row
(``tests/robot/test_pair_broadphase.py``).

:meth:`PairChecks.check_pairs` checks combinations of per-arm configurations (a hand-over
pair: left grasp i with right grasp j): self collision is a property of one arm's
configuration (its pairs are the arm with itself and with the fixed body), so it runs once per
distinct configuration; the boxes are computed once per distinct configuration too, and only
the combinations in which an arm-arm pair may touch go to coal. A held object is checked
against the giver's side (body, table, the giver's arm) once per giver configuration and
against the receiver's arm and gripper after the broad phase.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.robot.broadphase import AABB_MARGIN_M, any_overlap, near_pairs
from pipeline.robot.collision_objects import ObjectPools
from pipeline.robot.collision_scene import ROBOT_PAIR_SETS, STATUS_DTYPE
from pipeline.vocab import COLLISIONS as CATEGORIES
from pipeline.vocab import OK

_PAIR_CATEGORIES = {"self_collision", "arm_collision", "object_collision"}


@dataclass
class _Combinations:
    """The arguments of one :meth:`PairChecks.check_pairs` call and what it computes once per
    distinct configuration of each arm: Qa, its extended configurations, and box, their
    broad-phase boxes (empty without a broad phase)."""

    arms: list[str]
    arm_q: dict[str, np.ndarray]
    jaw_m: dict[str, np.ndarray]
    rows: dict[str, np.ndarray]
    held: tuple[str, str, np.ndarray] | None
    fingers: list[int] | None
    Qa: dict[str, np.ndarray]
    box: dict[str, np.ndarray]
    broad: bool

    def keep(self, pairs: np.ndarray) -> np.ndarray:
        """The pairs to check: all, or those with a finger of ``only_fingers_of``."""
        return pairs if self.fingers is None else pairs[np.isin(pairs, self.fingers).any(axis=1)]


def _check_arguments(
    arm_q: dict[str, np.ndarray],
    categories: tuple[str, ...],
    held: tuple[str, str, np.ndarray] | None,
    only_fingers_of: str | None,
) -> None:
    if (
        set(categories) - _PAIR_CATEGORIES
        or len(arm_q) != 2
        or (("object_collision" in categories) != (held is not None))
        or (only_fingers_of is not None and (held is not None or only_fingers_of not in arm_q))
    ):
        raise ValueError(
            "check_pairs: two arms; categories self_collision, arm_collision and, with a "
            "held object, object_collision; only_fingers_of one of the arms, no held object"
        )


class PairChecks(ObjectPools):
    """The scene's checks pair by pair after the broad phase, and of two arms' combinations."""

    def check_pairs(
        self,
        arm_q: dict[str, np.ndarray],
        jaw_m: dict[str, np.ndarray],
        rows: dict[str, np.ndarray],
        categories: tuple[str, ...] = ("self_collision", "arm_collision"),
        held: tuple[str, str, np.ndarray] | None = None,
        grippers_apart: np.ndarray | None = None,
        only_fingers_of: str | None = None,
    ) -> np.ndarray:
        """Per-row status of combinations of two arms' configurations, the other joints at home.

        arm_q: per arm (both arms), (m_arm, dof) rad, its distinct configurations; jaw_m: per
        arm (m_arm,) metres; rows: per arm (n,) int, row r combines ``arm_q[a][rows[a][r]]``.
        categories: a subset of ``self_collision``, ``arm_collision``, ``object_collision``;
        the last needs ``held = (arm, object, tcp_T_obj)``: the object held by ``arm`` at
        tcp_T_obj (m_arm, 4, 4), one per configuration of that arm. Returns (n,) '<U16', the
        same as :meth:`~pipeline.robot.collision.CollisionScene.check` of the combined
        configurations (with ``held_by``, the object checked against the table too; see the
        module docstring). grippers_apart: (n,) bool,
        rows whose two grippers are known to be apart (the caller's proof, e.g.
        :func:`pipeline.feasibility.handover.ik_gripper_margin_m`): the broad phase of their
        arm-arm check leaves the gripper-gripper pairs out; on a row it cannot clear, coal
        still checks every pair whose boxes may touch, gripper-gripper ones included, so the
        statuses are those of the check without it. only_fingers_of: an arm; only the pairs
        with one of its fingers or pads are checked, on the caller's proof that every other
        pair is free at these configurations (the same arm configurations, passed at another
        jaw width of that arm: :func:`pipeline.feasibility.handover.pair_release_status`).
        """
        _check_arguments(arm_q, categories, held, only_fingers_of)
        arms = list(arm_q)
        n = len(rows[arms[0]])
        pose = {a: None if held is None or held[0] != a else (a, held[2]) for a in arms}
        Qa = {a: self.extended_q(self._with_arm(a, arm_q[a]), {a: jaw_m[a]}, pose[a]) for a in arms}
        broad = self._tree() is not None  # else every combination goes to coal
        box = {a: self.world_boxes(Qa[a]) for a in arms} if broad else {}  # (m_a, g, 6, 3)
        code = np.zeros(n, dtype=np.int8)
        fingers = None if only_fingers_of is None else list(self._finger_geoms[only_fingers_of])
        c = _Combinations(arms, arm_q, jaw_m, rows, held, fingers, Qa, box, broad)
        if "self_collision" in categories:
            code[self._self_hits(c, n)] = CATEGORIES.index("self_collision") + 1
        todo = np.flatnonzero(code == 0)
        if "arm_collision" in categories and len(todo):
            self._arm_hits(c, todo, grippers_apart, code)
            todo = np.flatnonzero(code == 0)
        if held is not None and len(todo):
            self._held_hits(c, todo, code)
        names = np.array((OK, *CATEGORIES), dtype=STATUS_DTYPE)
        return names[code]

    def _combined_q(self, c: _Combinations, todo: np.ndarray) -> np.ndarray:
        """Extended configurations of the combinations ``todo``."""
        q = np.array(np.broadcast_to(self.robot.q_home, (len(todo), self.robot.nq)))
        for a in c.arms:
            q[:, self.robot.arms[a].q_idx] = c.arm_q[a][c.rows[a][todo]]
        jaw = {a: c.jaw_m[a][c.rows[a][todo]] for a in c.arms}
        held = c.held
        at = None if held is None else (held[0], held[2][c.rows[held[0]][todo]])
        return self.extended_q(q, jaw, at)  # type: ignore[arg-type]

    def _self_hits(self, c: _Combinations, n: int) -> np.ndarray:
        """(n,) bool: the combinations in which one arm collides with itself or the body."""
        hit = np.zeros(n, dtype=bool)
        for a in c.arms:
            if c.broad:  # the boxes, then coal per pair where they may touch
                use = c.keep(self._arm_self_pairs(a))
                hit |= self._near_collides(c.Qa[a], c.box[a], c.box[a], None, None, use)[c.rows[a]]
            else:
                hit |= self._run(self._arm_self_pool(a), c.Qa[a])[c.rows[a]]
        return hit

    def _arm_hits(
        self,
        c: _Combinations,
        todo: np.ndarray,
        grippers_apart: np.ndarray | None,
        code: np.ndarray,
    ) -> None:
        """Marks in ``code`` the combinations ``todo`` in which the two arms collide."""
        arm_code = CATEGORIES.index("arm_collision") + 1
        if not c.broad:  # every pair, in one pool
            sub = self._run(self._combined_pool(("arm_collision",)), self._combined_q(c, todo))
            code[todo[sub]] = arm_code
            return
        arms = c.arms
        pairs = np.array(  # (k, 2): [geometry of arms[0], geometry of arms[1]]
            [
                (i, j) if self.info[i].owner == arms[0] else (j, i)
                for i, j in self._pair_sets["arm"]
            ],
            dtype=np.int64,
        ).reshape(-1, 2)
        pairs = c.keep(pairs[np.argsort(pairs[:, 1], kind="stable")])  # by b: see any_overlap
        ia, ib = c.rows[arms[0]][todo], c.rows[arms[1]][todo]
        apart = np.zeros(len(todo), dtype=bool)
        if grippers_apart is not None:
            apart = np.asarray(grippers_apart, dtype=bool)[todo]
        grip = np.isin(pairs, list(self._gripper_geoms)).all(axis=1)  # gripper-gripper
        for sel, use in ((~apart, pairs), (apart, pairs[~grip])):
            if sel.any():
                b0, b1 = c.box[arms[0]], c.box[arms[1]]
                at = todo[sel]
                hit = self._near_collides(
                    lambda r, at=at: self._combined_q(c, at[r]),
                    b0,
                    b1,
                    ia[sel],
                    ib[sel],
                    use,
                    pairs,
                )
                code[at[hit]] = arm_code

    def _held_hits(self, c: _Combinations, todo: np.ndarray, code: np.ndarray) -> None:
        """Marks in ``code`` the combinations ``todo`` in which the held object collides."""
        assert c.held is not None
        giver, name, _ = c.held
        receiver = next(a for a in c.arms if a != giver)
        obj_code = CATEGORIES.index("object_collision") + 1
        # against the body, the table, obstacles and the giver's arm: once per configuration
        others = frozenset(g.owner for g in self.info) - {receiver}
        hit = self._run(self._object_pool(name, giver, True, others), c.Qa[giver])
        code[todo[hit[c.rows[giver][todo]]]] = obj_code
        todo = np.flatnonzero(code == 0)
        # against the receiver: the broad phase, then coal where the boxes may touch
        pool = self._object_pool(name, giver, True, frozenset({receiver}))
        parts = self._object_local_box(name)
        near = np.ones(len(todo), dtype=bool)
        if c.broad:
            near = any_overlap(
                self._object_boxes(name, giver, c.Qa[giver]),
                c.box[receiver],
                c.rows[giver][todo],
                c.rows[receiver][todo],
                self._object_pairs[(name, giver, True, frozenset({receiver}))],
                (parts[:, 1] - parts[:, 0]) / 2.0 + AABB_MARGIN_M,
                self._half,
                self._threads(len(todo)),
            )
        if near.any():
            sub = self._run(pool, self._combined_q(c, todo[near]))
            code[todo[near][sub]] = obj_code

    def _near_collides(
        self,
        Q,  # noqa: ANN001
        box_a: np.ndarray,
        box_b: np.ndarray,
        ia: np.ndarray | None,
        ib: np.ndarray | None,
        pairs: np.ndarray,
        coal_pairs: np.ndarray | None = None,
    ) -> np.ndarray:
        """(n,) bool: row r collides in some geometry pair of ``coal_pairs`` (k, 2) [geometry
        of a, geometry of b] (default ``pairs``), row r's boxes being ``box_a[ia[r]]`` and
        ``box_b[ib[r]]`` (ia, ib None: row r of both).

        The broad phase on ``pairs`` clears most rows at once (:func:`any_overlap`); on the
        others, coal checks the pairs of ``coal_pairs`` whose boxes may touch
        (:func:`near_pairs`; a pair whose boxes are apart cannot collide), each pair in one
        call over its rows (:meth:`_pair_pool`), instead of every pair of each such row: the
        same statuses as one pool of all ``coal_pairs`` on those rows. Q: the rows' extended
        configurations (n, nq_ext), or a function that makes those of given rows (indices in
        0..n-1), so that only the rows that reach coal are built.
        """
        n = len(box_a) if ia is None else len(ia)
        if len(pairs) == 0:
            return np.zeros(n, dtype=bool)
        idx = np.arange(n)
        ia = idx if ia is None else ia
        ib = idx if ib is None else ib
        pairs = np.ascontiguousarray(pairs[np.argsort(pairs[:, 1], kind="stable")])
        h = self._half
        near = np.flatnonzero(any_overlap(box_a, box_b, ia, ib, pairs, h, h, self._threads(n)))
        hit = np.zeros(n, dtype=bool)
        if len(near) == 0:
            return hit
        pairs = pairs if coal_pairs is None else np.ascontiguousarray(coal_pairs)
        r, which = near_pairs(
            box_a, box_b, ia[near], ib[near], pairs, h, h, self._threads(len(near))
        )
        Qn = Q(near) if callable(Q) else Q[near]
        found = np.zeros(len(near), dtype=bool)
        order = np.argsort(which, kind="stable")
        r, which = r[order], which[order]
        starts = np.flatnonzero(np.r_[True, which[1:] != which[:-1]])
        for lo, hi in zip(starts, np.r_[starts[1:], len(which)], strict=True):
            rr = r[lo:hi][~found[r[lo:hi]]]
            if len(rr):
                i, j = (int(v) for v in pairs[which[lo]])
                found[rr[self._run(self._pair_pool(i, j), Qn[rr])]] = True
        hit[near[found]] = True
        return hit

    def _pair_pool(self, i: int, j: int):
        """A pool that checks geometries i and j of the scene against each other, holding
        only those two (its placements update costs two geometries, not all)."""
        key = (min(i, j), max(i, j))
        if key not in self._pair_pools:
            g = pin.GeometryModel()
            for k in key:
                g.addGeometryObject(self.geom.geometryObjects[k])
            self._pair_pools[key] = self._pool([(0, 1)], g, broadphase=False)
        return self._pair_pools[key]

    def _cat_pairs(self, cat: str) -> np.ndarray:
        """(k, 2) the geometry pairs of a robot category."""
        return np.array(self._pair_sets[ROBOT_PAIR_SETS[cat]], dtype=np.int64).reshape(-1, 2)

    def _arm_self_pairs(self, arm: str) -> np.ndarray:
        """(k, 2) the self pairs that involve ``arm`` (as in :meth:`_arm_self_pool`)."""
        pairs = [p for p in self._pair_sets["self"] if arm in {self.info[i].owner for i in p}]
        return np.array(pairs, dtype=np.int64).reshape(-1, 2)

    def _arm_self_pool(self, arm: str):
        """The pool of the self pairs that involve ``arm`` (the arm with itself, with the body)."""
        if arm not in self._arm_self:
            pairs = [(int(i), int(j)) for i, j in self._arm_self_pairs(arm)]
            self._arm_self[arm] = self._pool(pairs)
        return self._arm_self[arm]

    def _with_arm(self, arm: str, q_arm: np.ndarray) -> np.ndarray:
        """(m, nq) robot configurations: the arm at q_arm (m, dof) rad, the rest at home."""
        q = np.array(np.broadcast_to(self.robot.q_home, (len(q_arm), self.robot.nq)))
        q[:, self.robot.arms[arm].q_idx] = q_arm
        return q
