"""The ``mesh`` stage's outputs for one object, as the pure code wants them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from pipeline import catalog, io
from pipeline.config import Config


@dataclass
class MeshData:
    """The outputs of the ``mesh`` stage for one object (object frame, metres)."""

    name: str
    mesh: trimesh.Trimesh
    parts: list[tuple[np.ndarray, np.ndarray]]  # (vertices (k, 3) m, faces (f, 3))
    com_m: np.ndarray  # (3,)
    mass_kg: float
    inertia: np.ndarray  # (3, 3) kg m^2 about the COM


def load_mesh_outputs(cfg: Config, name: str) -> MeshData:
    """Read ``data/processed/mesh/<name>/`` (objects, convex_parts, mesh.stl)."""
    obj = catalog.read(cfg, "objects", object=name).row(0, named=True)
    parts_df = catalog.read(cfg, "convex_parts", object=name)
    parts = [
        (np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64))
        for v, f in zip(parts_df["vertices"].to_list(), parts_df["faces"].to_list(), strict=True)
    ]
    mesh = io.load_mesh_file(catalog.path(cfg, "mesh.stl", object=name))
    return MeshData(
        name=name,
        mesh=mesh,
        parts=parts,
        com_m=np.asarray(obj["com_m"], dtype=np.float64),
        mass_kg=float(obj["mass_kg"]),
        inertia=np.asarray(obj["inertia"], dtype=np.float64),
    )
