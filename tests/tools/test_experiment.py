"""The ``experiment`` tool: the default pipeline at another scale and in scenes, as one DVC
pipeline (``experiments/<scale>/dvc.yaml``)."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest
import yaml

from pipeline import catalog
from pipeline.errors import ConfigError
from pipeline.tools import experiment
from tests.conftest import ROOT, make_config

MAIN = yaml.safe_load((ROOT / "dvc.yaml").read_text())


def _pipeline(tmp_path, scale="paper"):
    cfg = make_config(tmp_path, [])
    scenes = {k: experiment.scene_overrides(k) for k in cfg.experiment.scenes}
    return experiment.compute(MAIN, scale, scenes, cfg.experiment.scene_tasks), scenes


def _paths(stage):
    body = stage.get("do", stage)
    for field in ("deps", "outs", "metrics"):
        for e in body.get(field, []):
            yield field, e if isinstance(e, str) else next(iter(e))


def test_every_default_stage_runs_at_the_scale_into_its_own_folders(tmp_path):
    pipeline, _ = _pipeline(tmp_path)
    assert set(MAIN["stages"]) <= set(pipeline["stages"])
    for name, stage in pipeline["stages"].items():
        body = stage.get("do", stage)
        assert body["wdir"] == "../.."
        assert "scale=paper paths.processed=data/paper paths.reports=reports/paper" in body["cmd"]
        for field, path in _paths(stage):
            assert not path.startswith("data/processed"), (name, path)
            if field != "deps":
                assert path.startswith(("data/paper/", "reports/paper/")), (name, path)
        params = [next(iter(p)) for p in body.get("params", []) if isinstance(p, dict)]
        assert "conf/scale/default.yaml" not in params, name
    # the per-pair stages keep the default pipeline's code deps, one for one
    main_deps = MAIN["stages"]["queries"]["do"]["deps"]
    deps = pipeline["stages"]["queries"]["do"]["deps"]
    assert [d for d in deps if d.startswith("pipeline/")] == [
        d for d in main_deps if d.startswith("pipeline/")
    ]


def test_each_scene_has_its_queries_and_report_under_its_own_key(tmp_path):
    pipeline, scenes = _pipeline(tmp_path)
    assert set(scenes) == {"boxes5", "boxes10", "shelf", "wall"}
    outs = []
    for key, overrides in scenes.items():
        # the key is the one the stages themselves derive from the overrides
        assert catalog.scene_key(make_config(tmp_path, overrides)) == key
        q = pipeline["stages"][f"queries-{key}"]["do"]
        assert q["cmd"].endswith(" ".join([*overrides, "scale.n_queries=30"]))
        assert q["outs"] == [f"data/paper/queries/${{item.robot.name}}/${{item.object}}@{key}"]
        scene = next((o.split("=")[1] for o in overrides if o.startswith("scene=")), "empty")
        assert {f"conf/scene/{scene}.yaml": None} in q["params"]
        report = pipeline["stages"][f"report-{key}"]
        report_outs = [p for f, p in _paths(report) if f != "deps"]
        assert report_outs
        assert all(p.startswith(f"reports/paper/scenes/{key}/") for p in report_outs)
        outs += report_outs + q["outs"]
    assert len(outs) == len(set(outs))  # no scene writes another's outputs
    # last, every cell's Table II side by side, from each cell's report
    cells = pipeline["stages"]["cells"]
    assert cells["cmd"].endswith("cells_report.cells=[empty,boxes5,boxes10,shelf,wall]")
    tables = [d for d in cells["deps"] if d.endswith("table2.json")]
    assert tables == ["reports/paper/table2.json"] + [
        f"reports/paper/scenes/{k}/table2.json" for k in scenes
    ]
    produced = {p for stage in pipeline["stages"].values() for f, p in _paths(stage) if f != "deps"}
    assert set(tables) <= produced


def test_the_default_scale_and_no_tasks_are_refused(tmp_path):
    with pytest.raises(ConfigError, match="dvc repro"):
        experiment.compute(MAIN, "default", {}, 30)
    with pytest.raises(ConfigError, match="scene_tasks"):
        experiment.compute(MAIN, "paper", {}, 0)


@pytest.mark.slow
def test_dvc_reads_the_generated_pipeline_and_plans_every_stage(tmp_path):
    """In a fresh clone: the tool writes ``experiments/smoke/dvc.yaml``, DVC parses it and lists
    every stage, scenes and ``cells`` included; nothing else in the clone changes."""
    dvc = shutil.which("dvc")
    if dvc is None:
        pytest.skip("dvc is not installed")
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    r = subprocess.run(
        [sys.executable, "-m", "pipeline", "stage=experiment", "experiment.run=false",
         "experiment.scale=smoke", "experiment.scene_tasks=2"],
        cwd=clone, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    listed = subprocess.run(
        [dvc, "stage", "list", "experiments/smoke/dvc.yaml", "--name-only"],
        cwd=clone, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert listed.returncode == 0, listed.stderr
    names = set(listed.stdout.split())
    for stage in ("queries-boxes10@hrp5p-planerear", "report-wall", "report", "mesh", "cells"):
        assert f"experiments/smoke/dvc.yaml:{stage}" in names, stage
    assert len(names) == 53 + 4 * 15 + 4 + 1
    # nothing built: DVC sees every stage as to run, the default pipeline's status is its own
    status = subprocess.run(
        [dvc, "status", "experiments/smoke/dvc.yaml"],
        cwd=clone, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert status.returncode == 0 and "queries-wall@nextage-ttube" in status.stdout, status.stderr
    assert "scale.n_queries=2" in (clone / "experiments/smoke/dvc.yaml").read_text()
    status = subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True,
                            text=True, check=True)  # fmt: skip
    assert status.stdout == "?? experiments/\n", status.stdout  # the generated file, nothing else


def test_a_scale_that_does_not_exist_is_one_line(tmp_path):
    from tests.conftest import run_cli

    r = run_cli("stage=experiment", "experiment.scale=huge", tmp_path=tmp_path)
    assert r.returncode == 2, r.stderr
    assert "experiment.scale=huge: no conf/scale/huge.yaml; scales are: default, paper, smoke" in (
        r.stderr
    )
    assert not (ROOT / "experiments/huge").exists()


def test_a_cell_is_read_from_its_key():
    assert experiment.scene_overrides("shelf") == ["scene=shelf"]
    assert experiment.scene_overrides("boxes10") == [
        "queries.scene=random",
        "queries.n_obstacles=10",
    ]
    assert experiment.scene_overrides("clutter-boxes5") == [
        "scene=clutter",
        "queries.scene=random",
        "queries.n_obstacles=5",
    ]
    with pytest.raises(ConfigError, match="no scene 'kitchen'.*scenes are: clutter, empty"):
        experiment.scene_overrides("kitchen")
    with pytest.raises(ConfigError, match="no scene 'boxes0'"):  # K >= 1
        experiment.scene_overrides("boxes0")
    for bad in ("empty", "shelf-wall", "boxes5-shelf-boxes3"):
        with pytest.raises(ConfigError, match="is not a cell"):
            experiment.scene_overrides(bad)


def test_a_cell_that_is_not_one_is_one_line(tmp_path):
    from tests.conftest import run_cli

    r = run_cli("stage=experiment", "experiment.run=false", "experiment.scenes=[boxes5,kitchen]",
                tmp_path=tmp_path)  # fmt: skip
    assert r.returncode == 2, r.stderr
    assert "experiment.scenes: no scene 'kitchen' (in 'kitchen'); scenes are:" in r.stderr
