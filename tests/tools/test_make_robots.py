"""The committed robot URDFs are what ``make_robots`` writes."""

import pytest

from pipeline.tools import make_robots
from tests.conftest import ROOT


@pytest.mark.parametrize("name", list(make_robots.AUTHORED))
def test_committed_robot_urdfs_are_what_make_robots_writes(name):
    path = ROOT / "data/raw/robots" / name / f"{name}.urdf"
    assert path.read_text() == make_robots.compute(name)


def test_a_robot_not_authored_here_is_one_clear_error(tmp_path):
    from pipeline.errors import ConfigError
    from tests.conftest import make_config

    cfg = make_config(tmp_path, ["robot=talos"])
    with pytest.raises(ConfigError, match="robot 'talos' is not authored here; authored robots"):
        make_robots.run(cfg)


def test_make_robots_runs_from_the_command_line(tmp_path):
    """``stage=make_robots`` composes (it has a stage config) and leaves an up-to-date URDF."""
    from tests.conftest import run_cli

    r = run_cli("stage=make_robots", "robot=nextage", tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "is up to date" in r.stdout + r.stderr
