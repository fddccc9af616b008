"""The Hydra app: help, --cfg, one-line errors for unknown names, nothing written into the repo."""

from __future__ import annotations

import re

import pytest

from tests.conftest import ROOT, run_cli


@pytest.mark.parametrize(
    ("arg", "group"),
    [("stage=bogus", "stage"), ("object=bogus", "object"), ("robot=bogus", "robot")],
)
def test_unknown_name_one_line_exit_2(arg, group):
    r = run_cli(arg)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"error: unknown {group} 'bogus'; valid {group} names are:")


def test_unknown_object_lists_valid_names():
    r = run_cli("stage=mesh", "object=nope")
    for name in ("ttube", "drill", "workpiece", "connector", "planerear"):
        assert name in r.stderr


def test_help_lists_stages_tools_groups_and_examples():
    from pipeline.__main__ import usage
    from pipeline.registry import COMMANDS

    text = usage()
    for name in COMMANDS:
        assert f"\n  {name} " in text
    assert "robot    dualpanda, hrp2kai, hrp5p, nextage, talos" in text and "examples:" in text
    assert "powered by Hydra" not in text


def test_help_and_cfg_job():
    r = run_cli("--help")
    assert r.returncode == 0 and r.stdout.startswith("usage: python -m pipeline stage=")
    r = run_cli("--cfg", "job", "object=ttube")
    assert r.returncode == 0
    assert "density_kg_m3: 1180.0" in r.stdout


def test_typed_override_fails_with_hydra_message():
    r = run_cli("stage=mesh", "object=ttube", "mesh.coacd_resolution=lots")
    assert r.returncode != 0
    assert "coacd_resolution" in r.stderr


def test_hydra_writes_nothing_into_repo(tmp_path):
    before = {p.name for p in ROOT.iterdir()}
    stl = tmp_path / "ttube.stl"  # not data/raw/objects: a test must not rewrite committed inputs
    r = run_cli("stage=make_objects", "object=ttube", f"object.path={stl}", tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    after = {p.name for p in ROOT.iterdir()}
    assert after - before == set()
    assert not (ROOT / "outputs").exists() and not (ROOT / ".hydra").exists()
    assert stl.stat().st_size > 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["mesh.coacd_treshold=0.05"], "unknown parameter 'mesh.coacd_treshold'; mesh parameters"),
        (["+mesh.coacd_treshold=0.05"], "unknown parameter 'mesh.coacd_treshold'"),
        (["stage=ikcd", "+stage.lift=0.1"], "unknown parameter 'ikcd.lift'; ikcd parameters"),
        (["robot=nextage", "robot.arms.right.homee=[0]"], "robot.arms.right parameters are"),
    ],
)
def test_unknown_parameter_is_an_error_listing_the_valid_keys(args, message):
    from pipeline.cli import check_argv
    from pipeline.errors import ConfigError

    with pytest.raises(ConfigError, match=re.escape(message)) as exc:
        check_argv(args)
    assert (
        "coacd_threshold" in str(exc.value)
        or "lift_m" in str(exc.value)
        or "home" in str(exc.value)
    )


def test_valid_parameters_pass_the_check():
    from pipeline.cli import check_argv

    check_argv(["stage=ikcd", "ikcd.lift_m=0.07", "robot=nextage", "gripper.clearance_m=0.02"])
    check_argv(["robot.arms.right.home=[0,0,0,0,0,0]", "robot.locked.HEAD_JOINT0=0.1"])
    check_argv(["hydra.job.chdir=false", "scale.n_queries=3", "+stage.name=ikcd"])


def test_unknown_parameter_with_plus_exits_2_with_one_line():
    r = run_cli("stage=mesh", "object=ttube", "+mesh.coacd_treshold=0.05")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert r.stderr.startswith("error: unknown parameter 'mesh.coacd_treshold'")
