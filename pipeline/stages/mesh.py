"""``mesh`` stage: load an object mesh, scale to metres, clean, repair, mass, convex parts.

Writes ``data/processed/mesh/<object>/``: ``objects.parquet`` (one row), ``convex_parts.parquet``
and the cleaned ``mesh.stl`` in metres; the time, the parts' hull error (how far they overfill
the object, :func:`pipeline.geometry.mesh.hull_error`) and the coacd threshold that met
``mesh.coacd_max_hull_error_m`` to ``reports/timings/mesh/<object>.json``.

An object given on the command line (``object=custom object.path=part.stl object.name=part``) is
recorded as ``conf/object/<name>.yaml`` so that later stages take ``object=part``; a config file
of that name that the stage did not write is never overwritten (``mesh.record_object=false``: no
record; the tests run so, to keep the repository's conf/ clean).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import polars as pl
import trimesh

from pipeline import catalog, io, schemas
from pipeline.config import CONF_DIR, Config, MeshStageConfig, ObjectConfig
from pipeline.errors import InputError
from pipeline.geometry import mesh as gm
from pipeline.paths import project_path
from pipeline.timing import timed

log = logging.getLogger(__name__)
RECORDED = "# Recorded by stage=mesh"


@dataclass
class MeshResult:
    mesh: trimesh.Trimesh  # cleaned, metres
    objects: pl.DataFrame  # one row, table "objects"
    parts: pl.DataFrame  # table "convex_parts"
    decomposition: gm.Decomposition  # how the parts were found: hull error, threshold, tries


def compute(
    raw: trimesh.Trimesh, obj: ObjectConfig, params: MeshStageConfig, seed: int, source: str
) -> MeshResult:
    """Clean ``raw`` (in ``obj.units``) and compute everything the stage writes."""
    mesh_m, scale = gm.scale_to_metres(raw, obj.units)
    gm.check_size(mesh_m, obj.units, obj.max_extent_m, params.warn_extent_m)
    mesh_m, report = gm.clean(mesh_m, params.sliver_fraction)
    mesh_m = gm.repair(mesh_m, report)
    props = gm.mass_properties(mesh_m, obj.density_kg_m3)
    coacd_params = gm.CoacdParams(
        threshold=params.coacd_threshold,
        resolution=params.coacd_resolution,
        max_convex_hull=params.coacd_max_convex_hull,
        mcts_iterations=params.coacd_mcts_iterations,
        mcts_nodes=params.coacd_mcts_nodes,
        preprocess_resolution=params.coacd_preprocess_resolution,
        seed=seed,
    )
    found = gm.bounded_decomposition(
        mesh_m, coacd_params, params.coacd_max_hull_error_m, params.coacd_min_threshold
    )
    parts = found.parts
    if not found.within_bound:
        log.warning(
            "mesh %s: the convex parts overfill the object by %.1f mm, more than "
            "mesh.coacd_max_hull_error_m=%.1f mm, even at coacd threshold %.3g (%d parts): "
            "grasps near its concave features may be lost; lower mesh.coacd_min_threshold or "
            "accept a larger mesh.coacd_max_hull_error_m",
            obj.name,
            found.hull_error_m * 1e3,
            params.coacd_max_hull_error_m * 1e3,
            found.threshold,
            len(parts),
        )
    objects = pl.DataFrame(
        {
            "name": [obj.name],
            "source": [source],
            "scale": [scale],
            "n_vertices": [len(mesh_m.vertices)],
            "n_faces": [len(mesh_m.faces)],
            "watertight": [report.watertight],
            "repaired": [report.repaired],
            "volume_m3": [props.volume_m3],
            "com_m": [props.com_m.tolist()],
            "extents_m": [np.asarray(mesh_m.extents).tolist()],
            "inertia": [props.inertia.tolist()],
            "mass_kg": [props.mass_kg],
            "n_parts": [len(parts)],
        },
        schema=schemas.OBJECTS.columns,
    )
    parts_df = pl.DataFrame(
        {
            "part_id": list(range(len(parts))),
            "vertices": [v.tolist() for v, _ in parts],
            "faces": [f.tolist() for _, f in parts],
            "volume_m3": [gm._hull_volume(p) for p in parts],
        },
        schema=schemas.CONVEX_PARTS.columns,
    )
    return MeshResult(mesh_m, objects, parts_df, found)


def _export_stl(mesh: trimesh.Trimesh, path: Path) -> None:
    path.write_bytes(trimesh.exchange.stl.export_stl(mesh))


def run(cfg: Config) -> None:
    assert cfg.object is not None
    obj = cfg.object
    src = project_path(obj.path)
    out_dir = catalog.output_dir(cfg, "mesh")
    with timed(cfg, "mesh", obj.name) as info:
        raw = io.load_mesh_file(src)
        try:
            result = compute(raw, obj, cfg.mesh, cfg.seed, str(obj.path))
        except InputError as exc:
            raise InputError(f"{src}: {exc}") from None
        with io.OutputSet() as out:
            out.table(result.objects, "objects", catalog.path(cfg, "objects"))
            out.table(result.parts, "convex_parts", catalog.path(cfg, "convex_parts"))
            out.file(catalog.path(cfg, "mesh.stl"), lambda p: _export_stl(result.mesh, p))
        if cfg.mesh.record_object:
            record_object(obj)
        row = result.objects.row(0, named=True)
        found = result.decomposition
        info.update(
            n_parts=row["n_parts"],
            n_faces=row["n_faces"],
            volume_m3=row["volume_m3"],
            hull_error_m=found.hull_error_m,
            coacd_threshold=found.threshold,
            coacd_runs=found.tries,
        )
    log.info(
        "mesh %s: %d faces, watertight=%s, volume %.4g cm^3, %d convex parts (overfill "
        "%.1f mm, coacd threshold %.3g) -> %s",
        obj.name,
        row["n_faces"],
        row["watertight"],
        row["volume_m3"] * 1e6,
        row["n_parts"],
        found.hull_error_m * 1e3,
        found.threshold,
        out_dir,
    )


def record_object(obj: ObjectConfig, conf_dir: Path = CONF_DIR) -> Path | None:
    """Write ``conf/object/<name>.yaml`` for an object not yet in the config group (or one this
    function wrote before); return its path, or None when a config of that name exists."""
    path = conf_dir / "object" / f"{obj.name}.yaml"
    fields = ("name", "path", "units", "density_kg_m3", "mu", "max_extent_m")
    text = "\n".join(
        [
            f"{RECORDED} from the command line; later stages take object={obj.name}. "
            "Delete this line to keep edits.",
            *(f"{k}: {getattr(obj, k)}" for k in fields),
        ]
    )
    if path.is_file() and not path.read_text().startswith(RECORDED):
        return None
    if path.is_file() and path.read_text() == text + "\n":
        return path
    with io.atomic_path(path) as tmp:
        Path(tmp).write_text(text + "\n")
    log.info("mesh %s: recorded as %s; later stages take object=%s", obj.name, path, obj.name)
    return path
