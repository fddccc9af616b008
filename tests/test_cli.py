"""The Hydra app: help, --cfg, one-line errors for unknown names, nothing written into the repo."""

from __future__ import annotations

import re

import pytest

from tests.conftest import ROOT, run_cli


@pytest.mark.parametrize(
    ("arg", "group"),
    [
        ("stage=bogus", "stage"),
        ("object=bogus", "object"),
        ("robot=bogus", "robot"),
        ("scene=bogus", "scene"),
    ],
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
    assert "robot    dualpanda, hrp2kai, hrp5p, nextage, pr2, talos" in text and "examples:" in text
    assert "powered by Hydra" not in text


def _conf_groups() -> list[str]:
    from pipeline.config import CONF_DIR

    return [p.name for p in CONF_DIR.iterdir() if p.is_dir() and any(p.glob("*.yaml"))]


def test_help_lists_every_config_group_of_conf_with_its_choices():
    from pipeline.__main__ import usage
    from pipeline.config import CONF_DIR

    text = usage()
    groups = _conf_groups()
    assert {"stage", "scene", "motion", "compute"} <= set(groups)
    for group in groups:
        line = next((ln for ln in text.splitlines() if ln.startswith(f"  {group} ")), None)
        assert line is not None, f"--help omits the config group {group}"
        if group != "stage":
            for choice in (p.stem for p in (CONF_DIR / group).glob("*.yaml")):
                assert choice in line, (group, choice)


def test_every_group_rejects_an_unknown_choice_listing_the_valid_ones():
    from pipeline.cli import check_argv
    from pipeline.config import group_options
    from pipeline.errors import ConfigError

    for group in _conf_groups():
        with pytest.raises(ConfigError, match=f"^unknown {group} 'bogus'; valid {group} names"):
            check_argv(["stage=mesh", f"{group}=bogus"])
    with pytest.raises(ConfigError) as exc:
        check_argv(["stage=plan", "scene=shelff"])
    assert str(exc.value).endswith(", ".join(group_options("scene")))


def test_a_command_without_stage_is_refused_listing_the_stages():
    from pipeline.cli import check_stage_given
    from pipeline.errors import ConfigError
    from pipeline.registry import COMMANDS

    for argv in (["robot=hrp2kai"], [], ["object=ttube", "mesh.coacd_threshold=0.05"]):
        with pytest.raises(ConfigError, match=r"^no stage given") as exc:
            check_stage_given(argv)
        assert str(exc.value).endswith(", ".join(COMMANDS))
        assert exc.value.exit_code == 2
    check_stage_given(["--cfg", "job", "object=ttube"])  # prints the config, runs nothing
    check_stage_given(["+stage=mesh", "object=ttube"])


def test_no_stage_exits_2_with_one_line_and_runs_nothing(tmp_path):
    r = run_cli("robot=hrp2kai", tmp_path=tmp_path)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert r.stderr.startswith("error: no stage given") and "mesh, placements" in r.stderr
    assert not (tmp_path / "processed").exists()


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


def test_a_parameter_of_a_section_that_does_not_exist_is_one_line() -> None:
    """``robot_setup.n_samples=200`` (a tool's parameter under its name, not ``stage.``) was
    Hydra's multi-line "Could not override" and exit 1: now one line naming the fix."""
    import pytest

    from pipeline.cli import check_keys
    from pipeline.errors import ConfigError

    with pytest.raises(ConfigError, match=r"no section 'robot_setup'.*stage\.<key>"):
        check_keys(["stage=robot_setup", "robot_setup.n_samples=200"])
    with pytest.raises(ConfigError, match=r"no section 'meshh'"):
        check_keys(["stage=mesh", "+meshh.coacd_threshold=0.1"])
    check_keys(["stage=robot_setup", "stage.n_samples=200", "mesh.coacd_threshold=0.05"])


def test_a_robot_whose_own_hand_is_not_written_yet_runs_robot_setup_first(tmp_path, monkeypatch):
    """A new robot's config selects ``<robot>_hand`` before ``robot_setup`` has written it:
    robot_setup composes anyway (it derives the hand and reads no gripper config), any other
    stage is one line saying to run robot_setup first."""
    import shutil

    from pipeline import cli, config
    from pipeline.errors import ConfigError

    conf = tmp_path / "conf"
    shutil.copytree(config.CONF_DIR, conf)
    text = (conf / "robot/dualpanda.yaml").read_text().replace("dualpanda_hand", "newbot_hand")
    (conf / "robot/newbot.yaml").write_text(text)
    monkeypatch.setattr(cli, "CONF_DIR", conf)
    monkeypatch.setattr(config, "CONF_DIR", conf)
    first = config.group_options("gripper")[0]
    assert cli.own_hand_overrides(["stage=robot_setup", "robot=newbot"]) == [f"gripper={first}"]
    with pytest.raises(ConfigError, match=r"newbot_hand.*stage=robot_setup robot=newbot"):
        cli.own_hand_overrides(["stage=ikcd", "robot=newbot", "object=ttube"])
    assert cli.own_hand_overrides(["stage=ikcd", "robot=newbot", "gripper=robotiq85"]) == []
    assert cli.own_hand_overrides(["stage=ikcd", "robot=dualpanda"]) == []  # its hand is there
    assert cli.own_hand_overrides(["stage=mesh"]) == []


def test_an_override_hydra_cannot_read_is_one_line():
    """``experiment.scenes={a: [b=c]}`` was Hydra's grammar error, several lines and exit 1."""
    from pipeline.cli import check_argv
    from pipeline.errors import ConfigError

    with pytest.raises(ConfigError, match=r"cannot read the override 'x=\{a: \[b=c\]\}'.*quote"):
        check_argv(["stage=mesh", "x={a: [b=c]}"])
    check_argv(["stage=experiment", "experiment.scenes=[boxes5,shelf]"])
    check_argv(["stage=plan", "task.init=[3,0.35,0.05,0]", "task.goal=[2,0.30,-0.10,1.0]"])
    check_argv(["stage=plan", "robot.locked.HEAD_JOINT0=0.1", "hydra.job.chdir=false"])


def test_an_unreadable_override_exits_2_with_one_line():
    r = run_cli("stage=mesh", "object=ttube", "mesh.coacd_threshold=[0.1")
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert r.stderr.startswith("error: cannot read the override 'mesh.coacd_threshold=[0.1'")
