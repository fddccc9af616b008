"""The Hydra app: help, --cfg, one-line errors for unknown names, nothing written into the repo."""

from __future__ import annotations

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


def test_help_and_cfg_job():
    r = run_cli("--help")
    assert r.returncode == 0 and "stage" in r.stdout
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
