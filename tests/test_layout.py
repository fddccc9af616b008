"""The architecture stays visible: stages never import each other, pure packages stay pure,
every table has one home in the catalogue, no config group is re-read behind Hydra."""

from __future__ import annotations

import pytest

from pipeline import catalog, schemas
from pipeline.registry import STAGES, TOOLS
from tests.conftest import ROOT, imports_of, make_config, module_file

PURE = ("geometry", "robot", "feasibility", "regrasp", "motion", "online", "report")
# what a pure package may not import: configs, files, the command line, the stages
IMPURE = (
    "pipeline.config",
    "pipeline.io",
    "pipeline.catalog",
    "pipeline.inputs",
    "pipeline.paths",
    "pipeline.seeds",
    "pipeline.progress",
    "pipeline.timing",
    "pipeline.memory",
)
IMPURE += ("pipeline.stages", "pipeline.tools", "pipeline.runner", "pipeline.cli")


def modules_under(folder: str) -> list[str]:
    return sorted(
        ".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        for p in (ROOT / "pipeline" / folder).rglob("*.py")
    )


@pytest.mark.parametrize("module", [c.module for c in (*STAGES.values(), *TOOLS.values())])
def test_stages_and_tools_never_import_a_stage(module):
    path = module_file(module)
    assert path is not None
    others = {m for m in imports_of(path) if m.startswith("pipeline.stages.") and m != module}
    assert not others, f"{module} imports {sorted(others)}: move what they share to inputs/"


@pytest.mark.parametrize("package", PURE)
def test_pure_packages_read_no_files_and_no_configs(package):
    for module in modules_under(package):
        path = module_file(module)
        assert path is not None
        bad = {m for m in imports_of(path) if m.startswith(IMPURE)}
        assert not bad, f"{module} (pure) imports {sorted(bad)}"
        text = path.read_text()
        assert "import hydra" not in text and "from hydra" not in text and "omegaconf" not in text


def test_stage_folder_holds_exactly_the_dvc_stages():
    on_disk = {p.stem for p in (ROOT / "pipeline/stages").glob("*.py")} - {"__init__"}
    assert on_disk == set(STAGES)
    assert {p.stem for p in (ROOT / "pipeline/tools").glob("*.py")} - {"__init__"} == set(TOOLS)


def test_catalogue_has_every_table_once():
    assert set(catalog.TABLES) == set(schemas.TABLES)
    cfg = make_config(ROOT, ["robot=nextage", "object=ttube"])
    paths = [catalog.path(cfg, t) for t in catalog.TABLES]
    assert len(set(paths)) == len(paths)
    assert catalog.path(cfg, "grasps").as_posix().endswith("grasps/robotiq85/ttube/grasps.parquet")
    assert (
        catalog.path(cfg, "online_timings")
        .as_posix()
        .endswith("reports/timings/queries/nextage/ttube.parquet")
    )


def test_no_config_group_is_read_behind_hydra():
    for path in (ROOT / "pipeline").rglob("*.py"):
        text = path.read_text()
        assert "load_group" not in text, path
        assert "OmegaConf.load(" not in text, path


def test_a_gripper_override_reaches_the_code(tmp_path):
    """`gripper.*` overrides apply to the gripper the robot's config composes."""
    from pipeline.robot.gripper import Gripper

    cfg = make_config(tmp_path, ["robot=nextage", "gripper.clearance_m=0.02"])
    assert cfg.gripper is not None and cfg.gripper.name == "robotiq85"
    g = Gripper.from_config(cfg.gripper)
    assert g.clearance_m == 0.02 and float(g.open_jaw([0.03])[0]) == pytest.approx(0.05)
    other = make_config(tmp_path, ["robot=hrp5p"])
    assert other.gripper is not None and other.gripper.name == "hrp5p_hand"


def test_unknown_catalogue_key_is_one_clear_error(tmp_path):
    from pipeline.errors import ConfigError

    cfg = make_config(tmp_path, ["object=ttube"])
    with pytest.raises(ConfigError, match="no robot chosen: give robot=<name>"):
        catalog.path(cfg, "ikcd")


def package_of(module: str) -> str:
    """``pipeline.robot.ik`` -> ``pipeline.robot``; a top-level module is its own package."""
    return ".".join(module.split(".")[:2])


def test_no_package_cycle():
    """The packages of ``pipeline`` (and its top-level modules) form a DAG: no cycle of any
    length, counting function-level imports too."""
    import networkx as nx

    g = nx.DiGraph()
    for path in (ROOT / "pipeline").rglob("*.py"):
        module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        here = package_of(module)
        for m in imports_of(path):
            there = package_of(m)
            if m.startswith("pipeline.") and there != here:
                g.add_edge(here, there)
    cycles = [sorted(c) for c in nx.strongly_connected_components(g) if len(c) > 1]
    assert not cycles, f"package cycles: {cycles}"
