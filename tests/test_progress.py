"""Progress a user can follow: ``done/total, rate, ETA`` lines in a log, one line per stage run."""

from __future__ import annotations

import logging
import re
import subprocess
import sys

import pytest

from pipeline import progress as common
from pipeline.parallel import map_chunks
from pipeline.progress import Progress, duration, progress
from pipeline.runner import build_stages
from tests.conftest import ROOT, section

LINE = re.compile(r"^work: (\d+)/10 chunks \(\d+%\), [\d.e+]+/s, [\d.]+ s elapsed(, ETA .+)?$")


def _work(lo: int, hi: int, seed: int) -> int:
    return hi - lo


def test_a_loop_in_a_log_prints_rate_and_eta_lines(caplog, monkeypatch):
    monkeypatch.setattr(common, "PROGRESS_EVERY_S", 0.0)  # a line for every chunk
    with caplog.at_level(logging.INFO, logger="pipeline.progress"):
        out = map_chunks(
            _work,
            10,
            compute=section("compute", n_jobs=1, chunk_size=1),
            seed=0,
            desc="work",
            progress=True,
        )
    assert out == [1] * 10
    lines = [r.getMessage() for r in caplog.records if r.name == "pipeline.progress"]
    assert lines and all(LINE.match(ln) for ln in lines), lines
    assert "ETA" in lines[0] and lines[-1].startswith("work: 10/10 chunks (100%)")
    assert "ETA" not in lines[-1]


def test_no_lines_when_progress_is_off_and_few_when_fast(caplog):
    with caplog.at_level(logging.INFO, logger="pipeline.progress"):
        list(progress(range(50), "off", enabled=False))
        list(progress(range(50), "fast"))  # under 30 s: only the closing line
    lines = [r.getMessage() for r in caplog.records if r.name == "pipeline.progress"]
    assert len(lines) == 1 and lines[0].startswith("fast: 50/50 (100%)")


def test_a_resumed_run_counts_only_new_items_in_its_rate():
    bar = Progress(10, "r", initial=8, terminal=False, every_s=1e9)
    assert bar.line().startswith("r: 8/10 (80%), 0/s") and bar.line().endswith("ETA ?")
    bar.close()


def test_durations_read_as_a_user_would():
    assert [duration(s) for s in (3.14, 42, 185, 3725)] == [
        "3.1 s",
        "42 s",
        "3 min 05 s",
        "1 h 02 min",
    ]


@pytest.mark.parametrize(
    ("env", "want"),
    [
        (
            # dvc.yaml's mesh stage runs every object in one process: each run is named
            {"DVC_STAGE": "mesh", "DVC_ROOT": str(ROOT)},
            f"[1/{len(build_stages(ROOT / 'dvc.yaml'))}] mesh@drill",
        ),
        ({}, "mesh@drill"),
    ],
)
def test_a_stage_run_says_where_the_build_is(tmp_path, env, want):
    """Under ``dvc repro`` (DVC sets DVC_STAGE) a run names its place among dvc.yaml's stages."""
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline",
            "stage=mesh",
            "object=drill",
            "scale=smoke",
            f"paths.processed={tmp_path}/processed",
            f"paths.reports={tmp_path}/reports",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**_env(), **env},
        timeout=600,
        check=True,
    )
    lines = r.stdout.splitlines()
    assert lines[0] == f"{want}: start", r.stdout
    assert re.fullmatch(rf"{re.escape(want)}: done in [\d.]+ s", lines[-1]), r.stdout


def _env() -> dict[str, str]:
    import os

    return {k: v for k, v in os.environ.items() if not k.startswith("DVC_")}
