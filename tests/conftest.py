"""Shared fixtures: a composed config pointing its outputs into a temporary folder."""

from __future__ import annotations

import ast
import dataclasses
import functools
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hydra import compose, initialize_config_dir

from pipeline import catalog
from pipeline.config import CONF_DIR, Config, register_configs
from pipeline.runner import to_config

ROOT = Path(__file__).resolve().parent.parent
register_configs()


@functools.cache
def default_config() -> Config:
    """The composed default config (no overrides); do not mutate it."""
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        return to_config(compose(config_name="config"))


def section(name: str, **changes: Any) -> Any:
    """A copy of one default config section (``conf/``'s values) with ``changes``: e.g.
    ``section("compute", n_jobs=1)``, ``section("motion", time_limit_s=5.0)``."""
    return dataclasses.replace(getattr(default_config(), name), **changes)


def make_config(tmp_path: Path, overrides: list[str] | None = None) -> Config:
    """A typed Config composed like the CLI does, with outputs under ``tmp_path``."""
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose(
            config_name="config",
            overrides=[
                f"paths.processed={tmp_path}/processed",
                f"paths.reports={tmp_path}/reports",
                "progress=false",
                "mesh.record_object=false",  # tests never write into conf/object/
                *(overrides or []),
            ],
        )
    return to_config(cfg)


@pytest.fixture
def tmp_config(tmp_path: Path):
    return lambda overrides=None: make_config(tmp_path, overrides)


def run_cli(*args: str, tmp_path: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``python -m pipeline`` from the project root; outputs into ``tmp_path`` if given."""
    extra = [] if "--help" in args else ["mesh.record_object=false"]  # never into conf/object/
    if tmp_path is not None:
        extra += [f"paths.processed={tmp_path}/processed", f"paths.reports={tmp_path}/reports"]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    return subprocess.run(
        [sys.executable, "-m", "pipeline", *args, *extra],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )


def run_stage(tmp_path: Path, stage: str, overrides: list[str]) -> Config:
    """Run one stage's ``run(cfg)`` in-process with outputs under ``tmp_path``."""
    from pipeline.registry import COMMANDS

    cfg = make_config(tmp_path, [f"stage={stage}", *overrides])
    COMMANDS[stage].load().run(cfg)
    return cfg


@pytest.fixture(scope="session")
def smoke_data(tmp_path_factory):
    """mesh -> grasps -> placements -> poses -> ikcd for nextage x ttube at scale=smoke."""
    tmp = tmp_path_factory.mktemp("smoke")
    common = ["object=ttube", "scale=smoke", "compute.n_jobs=1", "ikcd.grasps_per_chunk=4"]
    run_stage(tmp, "mesh", common)
    run_stage(tmp, "grasps", [*common, "gripper=robotiq85"])
    run_stage(tmp, "placements", common)
    run_stage(tmp, "poses", [*common, "robot=nextage"])
    cfg = run_stage(tmp, "ikcd", [*common, "robot=nextage"])
    return tmp, cfg


# the drill lying on its side near the table's right front corner touches nextage's right hand
# at rest (home, fingers open), and the right arm can grasp it there; the second pose is clear
DRILL_TOUCHING = (4, 0.21, -0.325, 0.0)  # (placement, x m, y m, yaw rad)
DRILL_CLEAR = (4, 0.35, -0.1, 0.0)
DRILL = ["robot=nextage", "object=drill", "scale=smoke", "compute.n_jobs=1"]


@pytest.fixture(scope="session")
def drill_smoke(tmp_path_factory):
    """mesh -> grasps -> placements -> poses for nextage x drill at scale=smoke (~10 s): the
    inputs of drawing a task (``load_task_inputs``). The old task sampler drew tasks with the
    drill against the robot at rest (nextage x drill at paper scale, tasks 3, 18 and 29)."""
    tmp = tmp_path_factory.mktemp("drill")
    for stage, extra in (
        ("mesh", []),
        ("grasps", ["gripper=robotiq85"]),
        ("placements", []),
        ("poses", []),
    ):
        run_stage(tmp, stage, [*DRILL, *extra])
    return tmp


# the upstream data of the plan / queries / report / notebook tests, built on top of the
# session's ``smoke_data`` (each stage runs once per session)
SMOKE = ["robot=nextage", "object=ttube", "scale=smoke", "compute.n_jobs=1"]


def ensure_stage(tmp: Path, stage: str, output: Path) -> None:
    """Run ``stage`` on the smoke data unless ``output`` already exists."""
    if not output.exists():
        run_stage(tmp, stage, SMOKE)


def ensure_graph(tmp: Path) -> Config:
    """handover (once per session) and graph on top of ``smoke_data``."""
    cfg = make_config(tmp, ["stage=graph", *SMOKE])
    ho = catalog.path(cfg, "handover_pairs", robot="nextage", object="ttube")
    ensure_stage(tmp, "handover", ho)
    ensure_stage(tmp, "graph", catalog.path(cfg, "edges", robot="nextage", object="ttube"))
    return cfg


def ensure_queries(tmp: Path) -> Config:
    cfg = ensure_graph(tmp)
    out = catalog.path(cfg, "results", robot="nextage", object="ttube")
    ensure_stage(tmp, "queries", out)
    return make_config(tmp, ["stage=queries", *SMOKE])


# static import analysis (the DVC dependency and the layout tests)
def module_file(name: str) -> Path | None:
    base = ROOT / Path(*name.split("."))
    for p in (base.with_suffix(".py"), base / "__init__.py"):
        if p.is_file():
            return p
    return None


def _runtime_nodes(tree: ast.AST):
    """Every node but those under ``if TYPE_CHECKING:`` (imports for the type checker only)."""
    todo = [tree]
    while todo:
        node = todo.pop()
        yield node
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            todo += node.orelse
            continue
        todo += list(ast.iter_child_nodes(node))


def imports_of(path: Path) -> set[str]:
    """``pipeline.*`` modules (and their packages) that ``path`` imports."""
    out: set[str] = set()
    for node in _runtime_nodes(ast.parse(path.read_text())):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        for name in names:
            if not name.startswith("pipeline"):
                continue
            parts = name.split(".")
            for i in range(1, len(parts) + 1):  # a module's packages run their __init__
                if module_file(".".join(parts[:i])) is not None:
                    out.add(".".join(parts[:i]))
    return out


def pytest_collection_modifyitems(config, items):
    """A test that runs the command line in a subprocess (``run_cli``, itself or through a
    helper of its module that calls it) is ``slow``: ~2 s of start-up each. ``pytest`` is the
    fast loop, ``pytest -m slow`` the rest."""
    import inspect

    helpers: dict[str, set[str]] = {}  # module -> names of its functions that call run_cli

    def cli_helpers(module) -> set[str]:
        if module.__name__ not in helpers:
            helpers[module.__name__] = {
                name
                for name, f in inspect.getmembers(module, inspect.isfunction)
                if f.__module__ == module.__name__
                and not name.startswith("test_")
                and "run_cli(" in inspect.getsource(f)
            }
        return helpers[module.__name__]

    for item in items:
        fn = getattr(item, "function", None)
        if fn is None:
            continue
        src = inspect.getsource(fn)
        calls = {"run_cli", *cli_helpers(item.module)}
        if any(f"{name}(" in src for name in calls):
            item.add_marker(pytest.mark.slow)
