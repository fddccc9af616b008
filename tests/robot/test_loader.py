"""Loading robots from configs: the three robots, a user's URDF, and bad input."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pipeline.errors import ConfigError, RobotModelError
from pipeline.inputs.robot import build_from_config, load_robot
from pipeline.robot.model import urdf_adjacent_links
from pipeline.robot.robot import Robot

from .helpers import ROBOTS, ROOT, USER_GRIPPER, gripper_config, load, robot_config, user_config


@pytest.mark.parametrize("name", ROBOTS)
def test_robot_configs_load(robots: dict[str, Robot], name: str) -> None:
    robot = robots[name]
    dofs = {"nextage": 6, "hrp2kai": 7, "hrp5p": 9}[name]
    assert robot.arm_names == ("left", "right") or set(robot.arm_names) == {"left", "right"}
    assert robot.nq == 2 * dofs
    for arm in ("right", "left"):
        a = robot.arm(arm)
        assert a.dof == dofs
        assert np.all((a.home >= a.lower) & (a.home <= a.upper))
    assert set(robot.model.locked) >= set(robot_config(name).locked)
    assert robot.model.disabled, "disabled pairs file read"


def test_load_is_cached() -> None:
    assert load("nextage") is load("nextage")


def test_user_urdf_loads_the_same_way() -> None:
    robot = load_robot(user_config(), gripper_config(USER_GRIPPER))
    assert robot.nq == 12 and set(robot.model.locked) == {"neck"}
    assert robot.check(robot.q_home[None]).tolist() == ["ok"]
    a = robot.arm("left")
    T = robot.fk("left", np.random.default_rng(0).uniform(a.lower, a.upper, (50, a.dof)))
    q, status = robot.ik("left", T)
    assert (status == "ok").mean() >= 0.96
    got = robot.fk("left", q[status == "ok"])
    np.testing.assert_allclose(got[:, :3, 3], T[status == "ok"][:, :3, 3], atol=1e-4)
    np.testing.assert_allclose(got[:, :3, :3], T[status == "ok"][:, :3, :3], atol=1e-3)


@pytest.mark.parametrize("name", ROBOTS)
def test_disabled_pairs_files_list_every_adjacent_pair(name: str) -> None:
    urdf = ROOT / "data" / "raw" / "robots" / name / f"{name}.urdf"
    text = (urdf.parent / "disabled_pairs.txt").read_text()
    expected = [f"{a} {b}  # adjacent" for a, b in urdf_adjacent_links(urdf.read_text())]
    assert expected and all(ln in text.splitlines() for ln in expected)


def _plain(cfg) -> dict:
    return dataclasses.asdict(cfg)


def _build(mutate) -> None:
    d = _plain(user_config())
    mutate(d)
    build_from_config(d, dataclasses.asdict(gripper_config(USER_GRIPPER)))


def _broken_urdf(tmp_path: Path, text: str) -> str:
    p = tmp_path / "broken.urdf"
    p.write_text(text)
    return str(p)


def _one_line(exc: pytest.ExceptionInfo) -> str:
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def test_missing_urdf(tmp_path: Path) -> None:
    with pytest.raises(RobotModelError) as exc:
        _build(lambda d: d.update(urdf=str(tmp_path / "nope.urdf")))
    assert "nope.urdf: URDF file not found" in _one_line(exc)


@pytest.mark.parametrize(
    "text, words",
    [("<robot name='x'><link name='a'>", "not valid XML"), ("<robot name='x'/>", "URDF")],
)
def test_urdf_that_does_not_parse(tmp_path: Path, text: str, words: str) -> None:
    path = _broken_urdf(tmp_path, text)
    with pytest.raises(RobotModelError) as exc:
        _build(lambda d: d.update(urdf=path))
    msg = _one_line(exc)
    assert path in msg and words in msg


def test_unknown_arm_joint_lists_the_joints() -> None:
    def mutate(d: dict) -> None:
        d["arms"]["right"]["joints"][2] = "FOO"

    with pytest.raises(RobotModelError) as exc:
        _build(mutate)
    msg = _one_line(exc)
    assert "arm 'right' joint 'FOO' not in the URDF" in msg and "r_j1, r_j2" in msg
    assert "twoarm.urdf" in msg


def test_flange_not_on_the_chain() -> None:
    def mutate(d: dict) -> None:
        d["arms"]["right"]["flange"] = "l_tool"

    with pytest.raises(RobotModelError) as exc:
        _build(mutate)
    assert "flange link 'l_tool' is not on the chain" in _one_line(exc)


def test_unknown_flange_link() -> None:
    def mutate(d: dict) -> None:
        d["arms"]["left"]["flange"] = "hand"

    with pytest.raises(RobotModelError) as exc:
        _build(mutate)
    assert "flange link 'hand' not in the URDF; links are:" in _one_line(exc)


def test_home_outside_limits() -> None:
    def mutate(d: dict) -> None:
        d["arms"]["left"]["home"][1] = 3.0

    with pytest.raises(RobotModelError) as exc:
        _build(mutate)
    msg = _one_line(exc)
    assert "arm 'left' home 3 of joint 'l_j2' is outside its limits [-2, 2]" in msg


def test_other_bad_configs() -> None:
    with pytest.raises(RobotModelError, match="locked joint 'waist' not in the URDF"):
        _build(lambda d: d["locked"].update(waist=0.0))
    with pytest.raises(RobotModelError, match="home has 5 values for 6 joints"):
        _build(lambda d: d["arms"]["left"]["home"].pop())
    with pytest.raises(ConfigError, match="arms must be 'right' and 'left'"):
        _build(lambda d: d["arms"].pop("left"))
    with pytest.raises(ConfigError, match="handover_box needs min_m < max_m"):
        _build(lambda d: d["handover_box"].update(min_m=[1.0, 0.0, 0.0]))
    with pytest.raises(ConfigError, match="intersects the robot body"):
        _build(lambda d: d["table"].update(center_xy_m=[0.0, 0.0], height_m=0.3))
    with pytest.raises(ConfigError, match="names no gripper"):
        load_robot(user_config(), None)


def test_bad_disabled_pairs_file(tmp_path: Path) -> None:
    pairs = tmp_path / "pairs.txt"
    pairs.write_text("r_link2 r_link3  # ok\nr_link2 nowhere\n")
    with pytest.raises(RobotModelError) as exc:
        _build(lambda d: d.update(disabled_pairs=str(pairs)))
    assert f"{pairs}:2: link 'nowhere' not in the robot" in _one_line(exc)
    with pytest.raises(RobotModelError, match="disabled-pairs file not found"):
        _build(lambda d: d.update(disabled_pairs=str(tmp_path / "none.txt")))
