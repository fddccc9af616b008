"""Published robot descriptions as they come (issue 17): cells of several URDFs, a gripper
mounted with an offset, the robot's own hand, links left out of collision, the maker's SRDF."""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from omegaconf import OmegaConf

from pipeline.config import CONF_DIR, GripperConfig
from pipeline.errors import ConfigError
from pipeline.inputs.robot import build_from_config, description_path, own_hands, same_gripper
from pipeline.motion.validator.model import CollisionModel
from pipeline.motion.validator.urdf import maker_disabled
from pipeline.robot.cell import CellPart, compose, drop_collisions
from pipeline.robot.gripper import flange_T_tcp, rpy_to_matrix
from pipeline.robot.hand import box_exemptions

from .helpers import load, robot_config, robot_gripper

PANDA = "package://example-robot-data/robots/panda_description/urdf/panda.urdf"


def _panda_xml() -> str:
    return description_path({"name": "t", "package_dirs": []}, PANDA).read_text()


def test_cell_composes_two_copies_of_one_urdf_at_their_base_poses() -> None:
    xml = _panda_xml()
    parts = [
        CellPart(xml, "r_", (0.1, -0.3, 0.0), (0.0, 0.0, 0.5), "right"),
        CellPart(xml, "l_", (0.1, 0.3, 0.0), (0.0, 0.0, -0.5), "left"),
    ]
    model = pin.buildModelFromXML(compose("two", parts))
    assert model.nq == 2 * pin.buildModelFromXML(xml).nq
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    for prefix, y, yaw in (("r_", -0.3, 0.5), ("l_", 0.3, -0.5)):
        T = data.oMf[model.getFrameId(f"{prefix}panda_link0")]
        assert np.allclose(T.translation, [0.1, y, 0.0])
        assert np.allclose(T.rotation, rpy_to_matrix((0.0, 0.0, yaw)))
        assert model.existJointName(f"{prefix}panda_finger_joint1")


def test_cell_parts_with_the_same_names_need_prefixes() -> None:
    xml = _panda_xml()
    parts = [CellPart(xml, "", (0, 0, 0), (0, 0, 0), "a.urdf")] * 2
    with pytest.raises(ConfigError, match=r"a.urdf and a.urdf both have .* different robot.cell"):
        compose("two", parts)


def test_drop_links_removes_collision_only_and_refuses_a_pattern_that_matches_nothing() -> None:
    xml = _panda_xml()
    out, dropped = drop_collisions(xml, ["panda_*finger"], "panda.urdf")
    assert dropped == ["panda_leftfinger", "panda_rightfinger"]
    with_geom = {
        link.get("name")
        for link in ET.fromstring(out).findall("link")
        if link.find("collision") is not None
    }
    assert not {"panda_leftfinger", "panda_rightfinger"} & with_geom
    assert "panda_hand" in with_geom
    assert pin.buildModelFromXML(out).nq == pin.buildModelFromXML(xml).nq  # kinematics kept
    with pytest.raises(ConfigError, match=r"pattern 'gripper_\*' matches no link"):
        drop_collisions(xml, ["gripper_*"], "panda.urdf")


def test_a_mounted_gripper_sits_at_its_offset_and_the_validator_agrees() -> None:
    robot = load("talos")
    g = robot_gripper("talos")
    mount = np.eye(4)
    mount[:3, :3] = rpy_to_matrix((np.pi, 0.0, 0.0))
    for arm in ("right", "left"):
        assert np.allclose(robot.flange_T_tcp(arm), mount @ flange_T_tcp(g))
        # the approach (TCP z) points away from the forearm: down at home, as the hand does
        assert robot.fk(arm, robot.arm(arm).home)[2, 2] < -0.5
    assert any(n.startswith("gripper_left_") for n in robot.dropped_links)
    assert not [n for n in robot.model.geom_link if n.startswith("gripper_")]
    verts = np.array([[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01], [0, 0, 0]], dtype=float)
    cm = CollisionModel.for_robot(robot, verts)  # its own FK reproduces the mounted TCP
    assert not [s.name for s in cm.shapes if s.name.startswith("gripper_left_base")]


def test_mount_and_hand_are_one_clear_line_when_wrong() -> None:
    cfg = asdict(robot_config("talos"))
    cfg["arms"]["right"]["mount"] = {"xyz": [0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}
    with pytest.raises(ConfigError, match=r"arms.right.mount needs xyz \[x, y, z\]"):
        build_from_config(cfg, asdict(robot_gripper("talos")))
    cfg = asdict(robot_config("dualpanda"))
    with pytest.raises(ConfigError, match=r"'robotiq85' is not that hand; run .*stage=robot_setup"):
        build_from_config(cfg, asdict(GripperConfig(name="robotiq85")))
    cfg["arms"]["left"]["mount"] = {"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}
    with pytest.raises(ConfigError, match=r"arms.left has both hand .* and mount"):
        build_from_config(cfg, asdict(robot_gripper("dualpanda")))


def _pair_names(names: list[str], pairs) -> set[frozenset[str]]:  # noqa: ANN001
    return {frozenset((names[int(i)], names[int(j)])) for i, j in pairs}


def test_own_hand_boxes_keep_the_makers_word_on_the_links_they_model() -> None:
    """Panda's SRDF disables its hand against link 5 and its fingers against links 3, 4, 6, 7
    (not 5): the boxes that model them are exempt from those links, in the planner and,
    derived again from the SRDF, in the validator; everything else stays checked."""
    robot = load("dualpanda")
    sc = robot.scene
    planner = _pair_names(
        [g.name for g in sc.info], [p for c in ("self", "arm") for p in sc._pair_sets[c]]
    )
    cm = CollisionModel.for_robot(robot, np.random.default_rng(0).random((8, 3)))
    validator = _pair_names([sh.name for sh in cm.shapes], cm.pairs)
    for box, link, checked in (
        ("palm", "link5", False),
        ("palm", "link2", True),
        ("finger_left", "link5", True),
        ("finger_left", "link4", False),
        ("pad_right", "link6", False),
    ):
        assert (frozenset((f"right_gripper_{box}", "r_panda_" + link + "_0")) in planner) == checked
        vbox = {"palm": "palm", "finger_left": "finger+y", "pad_right": "pad-y"}[box]
        got = frozenset((f"right_gripper/{vbox}", f"r_panda_{link}/0")) in validator
        assert got == checked, (box, link)
    # the other arm's links: the SRDF says nothing of them
    assert frozenset(("right_gripper_palm", "l_panda_link5_0")) in planner
    assert frozenset(("right_gripper/palm", "l_panda_link5/0")) in validator
    assert load("nextage").model.gripper_exempt == {}  # a mounted gripper models no link


def test_a_box_is_exempt_only_from_links_disabled_against_all_it_models() -> None:
    disabled = {frozenset(p) for p in (("hand", "l5"), ("fa", "l4"), ("fb", "l4"), ("fa", "l6"))}
    out = box_exemptions(["hand"], ["fa", "fb"], disabled)
    assert out["palm"] == {"l5"}
    assert out["finger_left"] == out["pad_right"] == {"l4"}  # l6: disabled against fa only
    assert box_exemptions([], ["fa", "fb"], disabled)["palm"] == frozenset()


def test_own_hand_is_the_committed_gripper_and_its_fingers_leave_collision() -> None:
    cfg = asdict(robot_config("dualpanda"))
    hands = own_hands(cfg, GripperConfig.clearance_m)
    committed = OmegaConf.to_container(OmegaConf.load(CONF_DIR / "gripper/dualpanda_hand.yaml"))
    assert isinstance(committed, dict)
    for arm, (fields, fingers, palm) in hands.items():
        assert same_gripper(fields, committed), f"rerun stage=robot_setup robot=dualpanda ({arm})"
        assert {f"{arm[0]}_panda_leftfinger", f"{arm[0]}_panda_rightfinger"} <= set(fingers)
        assert palm == [f"{arm[0]}_panda_hand"]
    robot = load("dualpanda")
    assert not [n for n in robot.model.geom_link if "finger" in n]
    assert "r_panda_hand" in robot.model.geom_link  # the hand's own palm stays
    assert robot.check(robot.q_home[None]).tolist() == ["ok"]


def test_validator_reads_the_makers_srdf_with_the_cell_prefix(tmp_path: Path) -> None:
    srdf = tmp_path / "a.srdf"
    srdf.write_text(
        '<robot name="a"><disable_collisions link1="l5" link2="ft" reason="Never"/></robot>'
    )
    assert maker_disabled(((str(srdf), "r_"),)) == {frozenset(("r_l5", "r_ft"))}
    robot = load("dualpanda")
    assert [p for _, p in robot.srdf_sources] == ["r_", "l_"]


def test_an_srdf_that_is_missing_is_one_line() -> None:
    cfg = asdict(robot_config("talos"))
    cfg["srdf"] = "nope/talos.srdf"
    with pytest.raises(Exception, match=r"nope/talos.srdf: SRDF not found"):
        build_from_config(cfg, asdict(robot_gripper("talos")))


def test_cell_and_urdf_together_are_refused() -> None:
    cfg = dataclasses.replace(robot_config("dualpanda"), urdf="x.urdf")
    with pytest.raises(ConfigError, match="give either urdf or cell"):
        build_from_config(asdict(cfg), asdict(robot_gripper("dualpanda")))


def test_links_named_like_the_mounted_grippers_do_not_switch_their_checks_off(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """A published robot with geometry-less links ``left_gripper`` / ``right_gripper`` whose
    pairs are disabled (its SRDF, so its disabled_pairs) must not silently lose the mounted
    grippers' gripper-gripper and gripper-forearm checks: the mounted shapes take other names,
    with a warning, and those pairs stay checked."""
    from tests.robot.helpers import USER_GRIPPER, USER_YAML, gripper_config, user_config

    xml = (USER_YAML.parent / "twoarm.urdf").read_text()
    extra = "".join(
        f'<link name="{side}_gripper"/><joint name="{side}_gripper_joint" type="fixed">'
        f'<parent link="{p}_tool"/><child link="{side}_gripper"/></joint>'
        for side, p in (("left", "l"), ("right", "r"))
    )
    urdf = tmp_path / "named.urdf"
    urdf.write_text(xml.replace("</robot>", extra + "</robot>"))
    pairs = tmp_path / "disabled_pairs.txt"
    pairs.write_text(
        "left_gripper right_gripper  # srdf\nleft_gripper l_link6  # srdf\n"
        "right_gripper r_link6  # srdf\n"
    )
    cfg = asdict(user_config())
    cfg.update(urdf=str(urdf), disabled_pairs=str(pairs))
    with caplog.at_level("WARNING"):
        robot = build_from_config(cfg, asdict(gripper_config(USER_GRIPPER)))
    scene = robot.scene
    assert scene.gripper_link == {"right": "right_gripper_mounted", "left": "left_gripper_mounted"}
    assert "has a link 'left_gripper'" in caplog.text
    assert frozenset(("left_gripper", "right_gripper")) in robot.model.disabled
    link = [g.link for g in scene.info]
    checked = {frozenset((link[i], link[j])) for i, j in scene._pair_sets["arm"]}
    assert frozenset(("left_gripper_mounted", "right_gripper_mounted")) in checked
    assert frozenset(("left_gripper_mounted", "r_link6")) in checked  # the other forearm
    # the same robot under the planner's usual names: nothing renamed, nothing lost
    plain = load_robot_from(cfg | {"urdf": str(USER_YAML.parent / "twoarm.urdf")})
    assert plain.scene.gripper_link == {"right": "right_gripper", "left": "left_gripper"}
    assert len(plain.scene._pair_sets["arm"]) == len(scene._pair_sets["arm"])


def load_robot_from(cfg: dict) -> object:
    from tests.robot.helpers import USER_GRIPPER, gripper_config

    cfg = {**cfg, "disabled_pairs": None}
    return build_from_config(cfg, asdict(gripper_config(USER_GRIPPER)))


def test_arms_with_five_joints_are_told_so_not_sent_to_check_the_table() -> None:
    """All rows ik_fail on an arm of 5 DoF: the message names the DoF, not the table's reach."""
    from pipeline.robot.diagnose import why_empty
    from pipeline.vocab import IK_FAIL
    from tests.robot.helpers import USER_GRIPPER, gripper_config, user_config

    cfg = asdict(user_config())
    cfg["arms"]["right"]["joints"] = cfg["arms"]["right"]["joints"][:5]
    cfg["arms"]["right"]["home"] = cfg["arms"]["right"]["home"][:5]
    cfg["locked"] = {**cfg["locked"], "r_j6": 0.0}
    robot = build_from_config(cfg, asdict(gripper_config(USER_GRIPPER)))
    msg = why_empty({IK_FAIL: 90, "ok": 0}, robot)
    assert "the right arm has 5 DoF" in msg and "at least 6 joints" in msg
    assert "within reach" not in msg
    six = build_from_config(asdict(user_config()), asdict(gripper_config(USER_GRIPPER)))
    assert "within reach" in why_empty({IK_FAIL: 90}, six)


def test_continuous_arm_joints_plan_as_angles_the_validator_agrees(tmp_path: Path) -> None:
    """Arms whose wrist rolls are ``continuous`` (as in many published arms) load: one angle per
    joint within ±robot.continuous_limit_rad, and the independent validator, which reads the
    description file the planner wrote, puts the TCP where the planner's FK does."""
    from tests.robot.helpers import USER_GRIPPER, USER_YAML, gripper_config, user_config

    xml = (USER_YAML.parent / "twoarm.urdf").read_text()
    root = ET.fromstring(xml)
    for joint in root.findall("joint"):
        if joint.get("name") in ("r_j6", "l_j6"):
            joint.set("type", "continuous")
            limit = joint.find("limit")
            if limit is not None:
                joint.remove(limit)
    urdf = tmp_path / "continuous.urdf"
    urdf.write_text(ET.tostring(root, encoding="unicode"))
    cfg = asdict(user_config()) | {"urdf": str(urdf), "continuous_limit_rad": 3.0}
    robot = build_from_config(cfg, asdict(gripper_config(USER_GRIPPER)))
    for arm in ("right", "left"):
        a = robot.arm(arm)
        assert a.dof == 6
        assert np.allclose((a.lower[-1], a.upper[-1]), (-3.0, 3.0))
    assert robot.check(robot.q_home[None]).tolist() == ["ok"]
    q_arm = {arm: np.array([[0.3, -0.4, 1.0, 0.2, 0.6, 2.9]]) for arm in ("right", "left")}
    verts = np.array([[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01], [0, 0, 0]], dtype=float)
    cm = CollisionModel.for_robot(robot, verts)
    tcp = cm.tcp_poses(cm.link_poses(robot.full_q(q_arm)))
    for arm in ("right", "left"):
        assert np.allclose(tcp[arm][0], robot.fk(arm, q_arm[arm][0]), atol=1e-9)


def test_continuous_wrists_plan_time_and_pass_the_timing_check(tmp_path: Path) -> None:
    """End to end through motion: a transit that turns a continuous wrist roll from -2.5 to
    2.9 rad (the long way: no wrap-around, limits ±3) is planned, certified, timed within the
    limits of the description the planner wrote, and the validator's timing check passes."""
    from pipeline.motion.planner import plan_segment
    from pipeline.motion.segments import Segment
    from pipeline.motion.timing import joint_names, robot_limits, time_trajectory
    from pipeline.motion.validator.dynamics import timing_reasons
    from pipeline.motion.validator.trajectory import Trajectory
    from tests.conftest import default_config
    from tests.robot.helpers import USER_GRIPPER, USER_YAML, gripper_config, user_config

    root = ET.fromstring((USER_YAML.parent / "twoarm.urdf").read_text())
    for joint in root.findall("joint"):
        if joint.get("name") in ("r_j6", "l_j6"):
            joint.set("type", "continuous")
            limit = joint.find("limit")
            if limit is not None:
                for key in ("lower", "upper"):
                    limit.attrib.pop(key, None)
    urdf = tmp_path / "continuous.urdf"
    urdf.write_text(ET.tostring(root, encoding="unicode"))
    cfg = asdict(user_config()) | {"urdf": str(urdf), "continuous_limit_rad": 3.0}
    robot = build_from_config(cfg, asdict(gripper_config(USER_GRIPPER)))
    arm = robot.arm("right")
    q0, q1 = robot.q_home, robot.q_home
    q0[arm.q_idx[-1]], q1[arm.q_idx[-1]] = -2.5, 2.9
    q1[arm.q_idx[0]] += 0.3
    params = default_config().motion
    open_m = robot.grippers["right"].stroke_max_m
    seg = Segment("transit", 0, ("right",), q0, q1, (open_m, open_m), (-1, -1), (None, None),
                  np.eye(4))  # fmt: skip
    res = plan_segment(robot, None, seg, params, seed=3)
    assert res.ok and res.path is not None, res.cause
    wrist = res.path[:, arm.q_idx[-1]]
    assert wrist[0] == -2.5 and wrist[-1] == 2.9 and np.all(np.abs(wrist) <= 3.0)
    n = len(res.path)
    traj = Trajectory(
        robot.arm_names, res.path, np.full((n, 2), open_m), np.full((n, 2), -1),
        np.repeat(np.eye(4)[None], n, axis=0), np.zeros(n, dtype=np.int64),
        np.zeros(n, dtype=np.int64), np.arange(n), np.full(n, "transit"), np.full(n, "right"),
    )  # fmt: skip
    m = params
    limits = robot_limits(robot, m.velocity_rad_s, m.acceleration_rad_s2, m.gripper_speed_m_s)
    timed = time_trajectory(traj, limits, m.timing_dt_s)
    assert timed.duration_s > 5.4 / limits.velocity[arm.q_idx[-1]]  # the wrist turns 5.4 rad
    assert timing_reasons(robot, timed, traj, joint_names(robot), m) == []
