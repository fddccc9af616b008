"""``show`` tool: draw an object's grasps or placements into a PNG.

``python -m pipeline stage=show object=ttube show.what=grasps [gripper=robotiq85]`` writes
``reports/figures/grasps_<gripper>_<object>.png`` for the composed gripper (``cfg.gripper``:
``gripper=``, or the gripper of ``robot=``; without either, the runner runs the tool once for
every gripper of ``dataset.grippers``, and a gripper whose grasps are missing is an error
naming the ``grasps`` table to build). ``show.what=placements`` writes
``reports/figures/placements_<object>.png``, a grid of the placements on the table; the
placements are the same for every gripper, so a process that runs the tool for several
grippers draws that file once (the first time; later runs with the same inputs, output and
``show.dpi`` are skipped).
"""

from __future__ import annotations

import logging
from pathlib import Path

from matplotlib.figure import Figure

from pipeline import catalog, io
from pipeline.config import Config
from pipeline.errors import ConfigError
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.report.objects import grasps_figure, placements_figure
from pipeline.robot.gripper import Gripper

log = logging.getLogger(__name__)
WHAT = ("grasps", "placements")
_drawn: set[tuple[object, ...]] = set()  # placement figures this process has written


def run(cfg: Config) -> None:
    assert cfg.object is not None
    obj = cfg.object.name
    what = cfg.show.what
    if what not in WHAT:
        raise ConfigError(f"unknown show.what '{what}'; valid values are: {', '.join(WHAT)}")
    figures = Path(cfg.paths.reports, "figures")
    if what == "placements":
        out = figures / f"placements_{obj}.png"
        inputs = (catalog.path(cfg, "placements"), catalog.path(cfg, "mesh.stl"))
        key = (out, cfg.show.dpi, *((p, p.stat().st_mtime_ns) for p in inputs if p.exists()))
        if key in _drawn:
            log.info("show: %s already drawn (placements do not depend on the gripper)", out)
            return
        data = load_mesh_outputs(cfg, obj)
        table = catalog.read(cfg, "placements")
        _save(placements_figure(data.mesh, data.com_m, table, obj), out, cfg.show.dpi)
        _drawn.add(key)
        return
    table = catalog.read(cfg, "grasps")  # a ConfigError when no gripper is composed
    assert cfg.gripper is not None
    name = cfg.gripper.name
    data = load_mesh_outputs(cfg, obj)
    fig = grasps_figure(
        data.mesh, Gripper.from_config(cfg.gripper), table, f"{obj} / {name}", cfg.show.max_grasps
    )
    _save(fig, figures / f"grasps_{name}_{obj}.png", cfg.show.dpi)


def _save(fig: Figure, path: Path, dpi: int) -> None:
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)
    log.info("show: wrote %s", path)
