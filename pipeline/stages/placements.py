"""``placements`` stage: stable resting poses of one object on a table.

Reads ``data/processed/mesh/<object>/``; writes ``data/processed/placements/<object>/
placements.parquet`` (table ``placements``, most stable first; metadata: threshold, merge switch,
object) and the time to ``reports/timings/placements/<object>.json``. Parameters: the
``placements:`` section.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
import polars as pl
import trimesh

from pipeline import catalog, io, schemas
from pipeline.config import Config, PlacementsStageConfig
from pipeline.errors import ConfigError
from pipeline.geometry.placements import PlacementSet, plan_placements
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.timing import timed

log = logging.getLogger(__name__)


@dataclass
class PlacementsResult:
    table: pl.DataFrame  # table "placements"
    metadata: dict[str, Any]
    placements: PlacementSet


def to_table(placements: PlacementSet) -> pl.DataFrame:
    """The ``placements`` table (placement_id = rank, most stable first)."""
    cols = schemas.PLACEMENTS.columns
    n = len(placements)
    return pl.DataFrame(
        [
            pl.Series("placement_id", np.arange(n, dtype=np.int32), dtype=cols["placement_id"]),
            pl.Series(
                "table_T_obj", placements.table_T_obj.reshape(n, 4, 4), dtype=cols["table_T_obj"]
            ),
            pl.Series(
                "support_polygon",
                [p.tolist() for p in placements.support_polygon],
                dtype=cols["support_polygon"],
            ),
            pl.Series("stability", placements.stability, dtype=cols["stability"]),
            pl.Series("com_height_m", placements.com_height_m, dtype=cols["com_height_m"]),
        ]
    )


def compute(
    mesh: trimesh.Trimesh, com_m: np.ndarray, params: PlacementsStageConfig, object_name: str = ""
) -> PlacementsResult:
    """Stable placements of ``mesh`` (metres) and their table; warns when there are none."""
    if not 0.0 <= params.facet_angle_deg < 45.0:
        raise ConfigError(
            f"placements.facet_angle_deg must be in [0, 45) degrees, got {params.facet_angle_deg}"
        )
    if not params.stability_threshold >= 0.0:
        raise ConfigError(
            f"placements.stability_threshold must be >= 0, got {params.stability_threshold}"
        )
    placements = plan_placements(
        mesh,
        com_m,
        params.stability_threshold,
        merge_symmetric=params.merge_symmetric,
        facet_angle_deg=params.facet_angle_deg,
    )
    if len(placements) == 0:
        log.warning(
            "placements %s: no hull facet holds the COM with stability >= %.3f: writing an "
            "empty placements table",
            object_name,
            params.stability_threshold,
        )
    metadata = {
        "object": object_name,
        "stability_threshold": params.stability_threshold,
        "merge_symmetric": params.merge_symmetric,
        "facet_angle_deg": params.facet_angle_deg,
    }
    return PlacementsResult(to_table(placements), metadata, placements)


def run(cfg: Config) -> None:
    assert cfg.object is not None
    obj = cfg.object.name
    out = catalog.path(cfg, "placements")
    with timed(cfg, "placements", obj) as info:
        data = load_mesh_outputs(cfg, obj)
        result = compute(data.mesh, data.com_m, cfg.placements, obj)
        io.write_table(result.table, "placements", out, metadata=result.metadata)
        info.update(n_placements=len(result.placements))
    log.info("placements %s: %d placements -> %s", obj, len(result.placements), out)
