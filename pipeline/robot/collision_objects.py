"""A registered object's collision pools: its convex parts on one of the scene's object joints
(on the table, or held by an arm's TCP) against the robot, and their broad phase.

An object is registered once by its convex parts (:meth:`ObjectPools.add_object`); each
(object, mode, against the table, owners) gets its pool on first use: the parts against every
robot, gripper, table and obstacle geometry but the holding gripper (which touches what it
holds), or only those of ``owners``. The broad phase (:mod:`pipeline.robot.broadphase`) proves,
before coal, that a row's parts are apart from every geometry of its pool; it costs about half
a coal query a row, so a batch whose first PROBE_ROWS rows are mostly near skips it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.robot.broadphase import AABB_MARGIN_M, any_overlap, local_boxes
from pipeline.robot.collision_scene import SceneGeometry
from pipeline.robot.gripper import convex_shape

PROBE_ROWS = 256  # object rows: the broad phase is skipped for the rest of a batch whose
MAX_NEAR_FRACTION = 0.5  # first PROBE_ROWS rows are near more often than this


class ObjectPools(SceneGeometry):
    """The scene with registered objects: their pools and broad-phase boxes."""

    def add_object(self, name: str, parts: list[tuple[np.ndarray, np.ndarray]]) -> None:
        """Register an object by its convex parts (object frame): vertices (k, 3) m, faces."""
        if name not in self._object_parts:
            self._object_parts[name] = [convex_shape(v, f) for v, f in parts]

    def _object_pool(
        self, name: str, mode: str, vs_table: bool, owners: frozenset[str] | None = None
    ):
        """The object's parts (on the joint of ``mode``) against the robot, without the holding
        gripper; only the geometries of ``owners`` when given."""
        key = (name, mode, vs_table, owners)
        if key not in self._objects:
            if name not in self._object_parts:
                raise KeyError(f"object '{name}' not registered; call add_object first")
            geom = self.geom.clone()
            first = len(self.info)
            joint = self._object_joint[mode]
            for k, shape in enumerate(self._object_parts[name]):
                geom.addGeometryObject(
                    pin.GeometryObject(f"object_{k}", joint, pin.SE3.Identity(), shape)
                )
            pairs = []
            for i, g in enumerate(self.info):
                if g.owner == "table" and not (vs_table and mode != "world"):
                    continue
                if g.link == self.gripper_link.get(mode):
                    continue  # the holding gripper touches what it holds
                if owners is not None and g.owner not in owners:
                    continue
                pairs += [(i, first + k) for k in range(len(self._object_parts[name]))]
            self._objects[key] = self._pool(pairs, geom)
            self._object_pairs[key] = np.array(  # (part, geometry), by geometry
                [(j - first, i) for i, j in pairs], dtype=np.int64
            ).reshape(-1, 2)
        return self._objects[key]

    def _maybe_near(
        self, name: str, mode: str, vs_table: bool, Q: np.ndarray, todo: np.ndarray
    ) -> np.ndarray:
        """The rows of ``todo`` (indices into Q) that may touch the object. The broad phase
        costs about half a coal query per row, so when the first PROBE_ROWS rows are mostly
        near (fingers closed around a resting object, say), the rest go to coal unfiltered:
        either way no row that may collide is left out."""
        head = self._object_near(name, mode, vs_table, Q[todo[:PROBE_ROWS]])
        if len(todo) <= PROBE_ROWS or head.mean() > MAX_NEAR_FRACTION:
            return np.concatenate([todo[:PROBE_ROWS][head], todo[PROBE_ROWS:]])
        rest = self._object_near(name, mode, vs_table, Q[todo[PROBE_ROWS:]])
        return todo[np.concatenate([head, rest])]

    def _object_near(
        self,
        name: str,
        mode: str,
        vs_table: bool,
        Q: np.ndarray,
        owners: frozenset[str] | None = None,
    ) -> np.ndarray:
        """(n,) bool: rows of Q (n, nq_ext) where some pair of the object pool may collide
        (the broad phase of the module docstring: the others provably do not)."""
        key = (name, mode, vs_table, owners)
        if key not in self._object_broad:
            self._object_pool(name, mode, vs_table, owners)
            g, parts = len(self.info), self._object_local_box(name)
            gos = self.geom.geometryObjects
            joints = np.array(
                [int(go.parentJoint) for go in gos] + [self._object_joint[mode]] * len(parts),
                dtype=np.int64,
            )
            placements = np.concatenate(
                [
                    np.array([go.placement.homogeneous for go in gos]),
                    np.tile(np.eye(4), (len(parts), 1, 1)),
                ]
            )
            local = np.concatenate([self._local_box, parts])
            half = (local[:, 1] - local[:, 0]) / 2.0 + AABB_MARGIN_M
            pairs = self._object_pairs[key] + np.array([g, 0])
            self._object_broad[key] = (joints, placements, local, half, pairs)
        joints, placements, local, half, pairs = self._object_broad[key]
        box = self._boxes(Q, joints, placements, local)  # (n, g + parts, 6, 3)
        idx = np.arange(len(Q))
        return any_overlap(box, box, idx, idx, pairs, half, half, self._threads(len(Q)))

    def _object_local_box(self, name: str) -> np.ndarray:
        """(parts, 2, 3) metres: the AABBs of a registered object's parts, object frame."""
        if name not in self._object_local:
            geom = pin.GeometryModel()
            for k, shape in enumerate(self._object_parts[name]):
                geom.addGeometryObject(pin.GeometryObject(f"p{k}", 0, pin.SE3.Identity(), shape))
            self._object_local[name] = local_boxes(geom)
        return self._object_local[name]

    def _object_boxes(self, name: str, mode: str, Q: np.ndarray) -> np.ndarray:
        """(n, parts, 6, 3): :meth:`world_boxes` of the object's parts on the joint of mode."""
        local = self._object_local_box(name)
        joints = np.full(len(local), self._object_joint[mode], dtype=np.int64)
        return self._boxes(Q, joints, np.tile(np.eye(4), (len(local), 1, 1)), local)
