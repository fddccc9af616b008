"""Robots composed from conf/robot/*.yaml, loaded once per test session."""

from __future__ import annotations

import os

import pytest

from pipeline.robot.robot import Robot

from .helpers import ROBOTS, ROOT, load


@pytest.fixture(autouse=True)
def _project_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)  # config paths are relative to the project root


@pytest.fixture(scope="session")
def robots() -> dict[str, Robot]:
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        return {name: load(name) for name in ROBOTS}
    finally:
        os.chdir(cwd)
