"""Discretised object poses: on the table (placement × yaw × grid cell) and in the air (hand-over
lattice × icosphere directions × rolls), and the gripper–table clearance of grasps (pure).

Frames: ``world`` is the robot's URDF root; the table top is the plane ``z = table.height`` and
``table_T_obj`` (from ``placements``) rests the object on ``z = 0`` with its COM above the origin,
so ``world_T_obj = Trans(x, y, height) @ Rz(yaw) @ table_T_obj``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from pipeline.robot.gripper import Gripper, shape_sizes, tcp_T_shapes


def rot_z(angles: np.ndarray) -> np.ndarray:
    """Rotations about z: angles (n,) rad -> (n, 4, 4) float64."""
    a = np.asarray(angles, dtype=np.float64)
    out = np.broadcast_to(np.eye(4), a.shape + (4, 4)).copy()
    c, s = np.cos(a), np.sin(a)
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, -s, s, c
    return out


def table_cells(
    center_xy: np.ndarray, size_xy: np.ndarray, grid: tuple[int, int], margin_m: float
) -> np.ndarray:
    """Centres of a ``grid = (nx, ny)`` of cells over the table inset by ``margin_m``.

    Returns (nx, ny, 2) float64, metres, world frame.
    """
    nx, ny = grid
    half = np.asarray(size_xy, dtype=np.float64) / 2.0 - margin_m
    if np.any(half <= 0):
        raise ValueError(f"table {size_xy} m is too small for a {margin_m} m margin")
    xs = center_xy[0] + (np.arange(nx) + 0.5) / nx * 2 * half[0] - half[0]
    ys = center_xy[1] + (np.arange(ny) + 0.5) / ny * 2 * half[1] - half[1]
    return np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1)


@dataclass
class TablePoses:
    """Every placement × yaw × cell, in that nesting order (pose_id = row index)."""

    placement_id: np.ndarray  # (n,) int32
    yaw_idx: np.ndarray  # (n,) int32
    cell_ix: np.ndarray  # (n,) int32
    cell_iy: np.ndarray  # (n,) int32
    world_T_obj: np.ndarray  # (n, 4, 4) float64, metres


def world_T_table_obj(
    x: np.ndarray, y: np.ndarray, yaw: np.ndarray, height: float, table_T_obj: np.ndarray
) -> np.ndarray:
    """``Trans(x, y, height) @ Rz(yaw) @ table_T_obj``: (n,) each and (n, 4, 4) -> (n, 4, 4)."""
    world_T_rest = rot_z(yaw)
    world_T_rest[:, 0, 3] = x
    world_T_rest[:, 1, 3] = y
    world_T_rest[:, 2, 3] = height
    return world_T_rest @ table_T_obj


def table_poses(
    table_T_obj: np.ndarray, n_yaw: int, cells_xy: np.ndarray, height_m: float
) -> TablePoses:
    """All discretised table poses.

    table_T_obj: (p, 4, 4) placements; cells_xy: (nx, ny, 2) world xy; yaw every 2π / n_yaw.
    """
    p = len(table_T_obj)
    nx, ny = cells_xy.shape[:2]
    pid, yid, ix, iy = (
        a.ravel().astype(np.int32)
        for a in np.meshgrid(
            np.arange(p), np.arange(n_yaw), np.arange(nx), np.arange(ny), indexing="ij"
        )
    )
    yaw = yid * (2 * np.pi / n_yaw)
    xy = cells_xy[ix, iy]
    poses = world_T_table_obj(xy[:, 0], xy[:, 1], yaw, height_m, table_T_obj[pid])
    return TablePoses(pid, yid, ix, iy, poses)


def box_corners(sizes: np.ndarray) -> np.ndarray:
    """Corners of centred boxes: sizes (k, 3) -> (k, 8, 3)."""
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, 8).T
    return sizes[:, None, :] / 2.0 * signs[None]


def gripper_min_height(g: Gripper, table_T_tcp: np.ndarray, jaw_width_m: np.ndarray) -> np.ndarray:
    """Lowest z of the gripper's boxes (open to ``jaw_width_m``) in the table frame.

    Exact for boxes against a plane: the lowest point of a box is one of its corners.
    table_T_tcp: (n, 4, 4); jaw_width_m: (n,). Returns (n,) float64, metres.
    """
    corners = box_corners(shape_sizes(g))  # (5, 8, 3)
    table_T_shapes = table_T_tcp[:, None] @ tcp_T_shapes(g, jaw_width_m)  # (n, 5, 4, 4)
    z = (
        np.einsum("nsj,skj->nsk", table_T_shapes[:, :, 2, :3], corners)
        + table_T_shapes[:, :, 2, 3][..., None]
    )
    return z.reshape(len(table_T_tcp), -1).min(axis=1)


def grasps_clear_table(
    g: Gripper,
    table_T_obj: np.ndarray,
    obj_T_grasp: np.ndarray,
    jaw_width_m: np.ndarray,
    min_clearance_m: float,
) -> np.ndarray:
    """Whether each grasp's open gripper stays above the table for each placement.

    table_T_obj: (p, 4, 4); obj_T_grasp: (k, 4, 4); jaw_width_m: (k,) (the open width).
    Returns (p, k) bool. It does not depend on yaw or table position, so it is computed once
    per placement.
    """
    p, k = len(table_T_obj), len(obj_T_grasp)
    if p == 0 or k == 0:
        return np.zeros((p, k), dtype=bool)
    table_T_tcp = (table_T_obj[:, None] @ obj_T_grasp[None]).reshape(-1, 4, 4)
    widths = np.broadcast_to(jaw_width_m, (p, k)).reshape(-1)
    return (gripper_min_height(g, table_T_tcp, widths) >= min_clearance_m).reshape(p, k)


# --- hand-over poses -----------------------------------------------------------------------------
def lattice_positions(
    box_min: np.ndarray, box_max: np.ndarray, shape: tuple[int, int, int]
) -> np.ndarray:
    """Points of an (nx, ny, nz) lattice spanning the box (a single point sits at the centre).

    Returns (nx * ny * nz, 3) float64, metres, x-major order.
    """
    axes = []
    for lo, hi, n in zip(box_min, box_max, shape, strict=True):
        axes.append(np.array([(lo + hi) / 2.0]) if n == 1 else np.linspace(lo, hi, n))
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


def icosphere_directions(level: int) -> np.ndarray:
    """Unit vectors of an icosphere: level 0 -> 12, level 1 -> 42 directions. (n, 3)."""
    return np.asarray(trimesh.creation.icosphere(subdivisions=level).vertices, dtype=np.float64)


def frames_from_z(z_axes: np.ndarray) -> np.ndarray:
    """Rotations whose z-axis is each unit vector: (n, 3) -> (n, 3, 3), a fixed choice of x."""
    z = z_axes / np.linalg.norm(z_axes, axis=1, keepdims=True)
    ref = np.where(np.abs(z[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    x = np.cross(ref, z)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=-1)


def handover_orientations(level: int, n_rolls: int) -> np.ndarray:
    """Object orientations: the object's z-axis along each icosphere direction, then ``n_rolls``
    rolls about it. Returns (n_dirs * n_rolls, 3, 3), direction-major order."""
    base = frames_from_z(icosphere_directions(level))  # (d, 3, 3)
    rolls = rot_z(np.arange(n_rolls) * (2 * np.pi / n_rolls))[:, :3, :3]  # (r, 3, 3)
    return (base[:, None] @ rolls[None]).reshape(-1, 3, 3)


@dataclass
class HandoverPoses:
    """Hand-over object poses, one per lattice position × orientation: their ids (n,) and
    world_T_obj (n, 4, 4) metres."""

    position_id: np.ndarray  # (n,) int32
    orientation_id: np.ndarray  # (n,) int32
    world_T_obj: np.ndarray  # (n, 4, 4) float64, metres


def handover_poses(
    positions: np.ndarray, orientations: np.ndarray, com_m: np.ndarray
) -> HandoverPoses:
    """Every lattice position × orientation; the object's COM sits on the lattice point."""
    n_pos, n_ori = len(positions), len(orientations)
    pos_id, ori_id = (
        a.ravel().astype(np.int32)
        for a in np.meshgrid(np.arange(n_pos), np.arange(n_ori), indexing="ij")
    )
    world_T_obj = np.broadcast_to(np.eye(4), (len(pos_id), 4, 4)).copy()
    rot = orientations[ori_id]
    world_T_obj[:, :3, :3] = rot
    world_T_obj[:, :3, 3] = positions[pos_id] - rot @ com_m
    return HandoverPoses(pos_id, ori_id, world_T_obj)
