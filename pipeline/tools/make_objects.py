"""``make_objects`` stage: write the paper's five objects as binary STL in millimetres.

``python -m pipeline stage=make_objects`` regenerates ``data/raw/objects/<name>.stl`` from the
parametric CSG models of :mod:`pipeline.geometry.objects` (these small files are committed).
"""

from __future__ import annotations

import logging

import trimesh

from pipeline import io
from pipeline.config import Config
from pipeline.errors import ConfigError
from pipeline.geometry.objects import OBJECT_BUILDERS, build_object, to_trimesh
from pipeline.paths import project_path

log = logging.getLogger(__name__)


def compute(name: str) -> bytes:
    """The binary STL (mm) of parametric object ``name``."""
    return bytes(trimesh.exchange.stl.export_stl(to_trimesh(build_object(name))))


def run(cfg: Config) -> None:
    assert cfg.object is not None
    name = cfg.object.name
    if name not in OBJECT_BUILDERS:
        raise ConfigError(
            f"object '{name}' is not generated; generated objects are: {', '.join(OBJECT_BUILDERS)}"
        )
    if cfg.object.units != "mm":
        raise ConfigError(
            f"object '{name}': generated STL files are in mm, config says units={cfg.object.units}"
        )
    path = project_path(cfg.object.path)
    data = compute(name)
    if path.exists() and path.read_bytes() == data:
        log.info("make_objects %s: %s is up to date", name, path)
        return
    with io.atomic_path(path) as tmp:
        tmp.write_bytes(data)
    log.info("make_objects %s: wrote %s (%d bytes)", name, path, len(data))
