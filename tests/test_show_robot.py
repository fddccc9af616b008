"""The show_robot view writes a picture of the robot from its collision model."""

from __future__ import annotations

from pathlib import Path

from tests.conftest import run_stage


def test_show_robot_writes_a_png(tmp_path):
    cfg = run_stage(tmp_path, "show_robot", ["robot=nextage"])
    png = Path(cfg.paths.reports, "figures", "robot_nextage.png")
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
