"""Nothing feasible: ``ikcd`` and ``handover`` stop with the dominant status and its cause.

The case of issue 17: a collision filter that misses a pair touching in every configuration
leaves the home configuration in self-collision, so every row is ``self_collision``. Here each
upper arm of Nextage gets a 0.4 m sphere that always reaches the chest. The stages must exit 2
with one line naming the percentage, the status and the colliding links; with
``<stage>.allow_empty=true`` they write their (all-infeasible) tables and exit 0. A robot
that does not load fails ``poses`` already.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pipeline import catalog, io
from pipeline.robot.diagnose import dominant
from tests.conftest import ROOT, make_config, run_cli

NEXTAGE = ROOT / "data/raw/robots/nextage/nextage.urdf"
BALL = '<collision><origin xyz="0 0 0"/><geometry><sphere radius="0.4"/></geometry></collision>'


def _fat_arms(tmp: Path) -> Path:
    text = NEXTAGE.read_text()
    for arm in ("RARM", "LARM"):
        tag = f'<link name="{arm}_JOINT2_Link">'
        text = text.replace(tag, tag + BALL)
    p = tmp / "fat.urdf"
    p.write_text(text)
    return p


def _copy_upstream(tmp: Path, smoke: Path) -> None:
    for s in ("mesh", "grasps", "placements", "poses"):
        shutil.copytree(smoke / "processed" / s, tmp / "processed" / s, dirs_exist_ok=True)


def _args(stage: str, urdf: Path, *extra: str) -> list[str]:
    return [
        f"stage={stage}",
        "robot=nextage",
        "object=ttube",
        "scale=smoke",
        "compute.n_jobs=1",
        f"robot.urdf={urdf}",
        *extra,
    ]


def _check_message(r, stage: str) -> None:
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1, r.stderr
    msg = lines[0]
    assert f"{stage} nextage/ttube" in msg
    assert "% self_collision" in msg
    assert "home configuration collides at links" in msg and "CHEST_JOINT0_Link" in msg
    assert "stage=robot_setup" in msg and f"{stage}.allow_empty=true" in msg


@pytest.mark.parametrize("stage", ["ikcd", "handover"])
def test_nothing_feasible_stops_with_the_cause(stage, tmp_path, smoke_data):
    smoke, _ = smoke_data
    _copy_upstream(tmp_path, smoke)
    urdf = _fat_arms(tmp_path)
    r = run_cli(*_args(stage, urdf), tmp_path=tmp_path)
    _check_message(r, stage)
    table = "ikcd" if stage == "ikcd" else "handover_grasps"
    cfg = make_config(tmp_path, _args(stage, urdf))
    assert not catalog.path(cfg, table).exists()
    r = run_cli(*_args(stage, urdf, f"{stage}.allow_empty=true"), tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    rows = io.read_table(catalog.path(cfg, table), table)
    assert rows.height > 0 and not (rows["status"] == "ok").any()


def test_poses_validates_the_robot(tmp_path, smoke_data):
    smoke, _ = smoke_data
    _copy_upstream(tmp_path, smoke)
    shutil.rmtree(tmp_path / "processed" / "poses")
    bad = tmp_path / "bad.urdf"
    bad.write_text(NEXTAGE.read_text().replace('name="RARM_JOINT3"', 'name="RARM_JOINTX"'))
    r = run_cli(*_args("poses", bad), tmp_path=tmp_path)
    assert r.returncode != 0
    assert "RARM_JOINT3" in r.stderr and "not in the URDF" in r.stderr
    assert not (tmp_path / "processed" / "poses").exists()


def test_dominant_status_and_ties():
    assert dominant({"ok": 0, "ik_fail": 3, "self_collision": 9}) == ("self_collision", 0.75)
    assert dominant({"b": 2, "a": 2}) == ("a", 0.5)
