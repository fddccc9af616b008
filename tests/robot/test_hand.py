"""The robot's own hand as a box gripper (pipeline/robot/hand.py), on published hands from
example-robot-data: the Panda hand and Baxter's electric gripper (both with box/cylinder
collision fingers), and TALOS's revolute gripper (refused)."""

from __future__ import annotations

import importlib.metadata
from types import SimpleNamespace

import coal
import numpy as np
import pinocchio as pin
import pytest

from pipeline.errors import ConfigError
from pipeline.inputs.robot import full_geometry
from pipeline.robot.gripper import Gripper, flange_T_tcp, shape_sizes, tcp_T_shapes
from pipeline.robot.hand import hand_gripper

SHARE = importlib.metadata.distribution("example-robot-data").locate_file(
    "cmeel.prefix/share/example-robot-data/robots"
)
PANDA = ("panda_hand", ["panda_finger_joint1", "panda_finger_joint2"])
BAXTER = ("right_hand_link", ["r_gripper_l_finger_joint", "r_gripper_r_finger_joint"])


@pytest.fixture(scope="module")
def panda():
    model, geom, _, _ = full_geometry(
        {"name": "panda", "urdf": str(SHARE / "panda_description/urdf/panda.urdf")}
    )
    return model, geom


@pytest.fixture(scope="module")
def baxter():
    path = SHARE / "baxter_description/urdf/baxter.urdf"
    model, geom, _, _ = full_geometry({"name": "baxter", "urdf": str(path)})
    return model, geom


def _gripper(fields: dict) -> Gripper:
    return Gripper.from_config(SimpleNamespace(**fields))


def _q(model: pin.Model, values: dict[str, float]) -> np.ndarray:
    q = pin.neutral(model)
    for name, v in values.items():
        q[model.idx_qs[model.getJointId(name)]] = v
    return q


def _shape_points(shape) -> np.ndarray:
    """Points on the shape's surface (the test's own sampling: box corners, cylinder rims)."""
    if isinstance(shape, coal.Box):
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return signs * shape.halfSide
    assert isinstance(shape, coal.Cylinder), type(shape)
    a = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
    rim = np.column_stack([shape.radius * np.cos(a), shape.radius * np.sin(a)])
    return np.vstack([np.column_stack([rim, np.full(24, z)]) for z in (-1, 1)]) * [
        1,
        1,
        shape.halfLength,
    ]


def _link_points(model, geom, q, flange: str, link: str) -> np.ndarray:
    """The collision points of one link's geometry in the flange frame: (k, 3)."""
    data, gdata = model.createData(), geom.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.updateGeometryPlacements(model, data, geom, gdata)
    world_T_flange = data.oMf[model.getFrameId(flange)]
    out = []
    for i, obj in enumerate(geom.geometryObjects):
        if model.frames[obj.parentFrame].name == link:
            flange_T_g = world_T_flange.actInv(gdata.oMg[i])
            out.append(_shape_points(obj.geometry) @ flange_T_g.rotation.T + flange_T_g.translation)
    assert out, link
    return np.concatenate(out)


def _in_tcp(g: Gripper, flange_points: np.ndarray) -> np.ndarray:
    tcp_T_flange = np.linalg.inv(flange_T_tcp(g))
    return flange_points @ tcp_T_flange[:3, :3].T + tcp_T_flange[:3, 3]


def _inside_boxes(g: Gripper, jaw: float, tcp_points: np.ndarray, grow: float) -> np.ndarray:
    """Which points lie inside one of the gripper's five boxes (grown by ``grow``)."""
    half = shape_sizes(g) / 2.0 + grow
    centres = tcp_T_shapes(g, jaw)[:, :3, 3]
    return np.any(np.all(np.abs(tcp_points[:, None] - centres) <= half, axis=-1), axis=1)


def test_panda_stroke_is_the_opening_at_the_joint_limits(panda) -> None:
    out = hand_gripper(*panda, *PANDA, name="panda", where="robot 'panda'", clearance_m=0.004)
    # the fingers' rubber tips touch at 0 (inner faces at y = -0.02 mm), 0.04 m travel each
    assert out["stroke_min_m"] == 0.0
    assert out["stroke_max_m"] == pytest.approx(2 * 0.04 - 2 * 0.00002, abs=1e-9)
    assert out["flange_T_tcp_rpy"] == pytest.approx([0.0, 0.0, 0.0], abs=1e-9)
    g = _gripper(out)  # validates
    assert g.pad_length_m == pytest.approx(0.0185)  # the rubber tip's length
    assert g.mass_kg == pytest.approx(0.73 + 2 * 0.015)


def test_baxter_stroke_spans_both_joints_travel(baxter) -> None:
    out = hand_gripper(*baxter, *BAXTER, name="baxter", where="robot 'baxter'", clearance_m=0.004)
    # the r finger's limits are [-0.020833, 0] on the same +y axis: both open by 0.020833
    assert out["stroke_max_m"] - out["stroke_min_m"] == pytest.approx(2 * 0.020833, abs=1e-9)
    assert 0.0 < out["stroke_min_m"] < 0.01
    _gripper(out)


OPEN = {  # the finger joints at their opening limits, and the links of the finger tips
    "panda": (
        {"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04},
        ("panda_leftfinger", "panda_rightfinger"),
    ),
    "baxter": (
        {"r_gripper_l_finger_joint": 0.020833, "r_gripper_r_finger_joint": -0.020833},
        ("r_gripper_l_finger_tip", "r_gripper_r_finger_tip"),
    ),
}


@pytest.mark.parametrize("hand", ["panda", "baxter"])
def test_tcp_lies_between_the_open_fingers(hand, request) -> None:
    model, geom = request.getfixturevalue(hand)
    flange, joints = PANDA if hand == "panda" else BAXTER
    g = _gripper(
        hand_gripper(model, geom, flange, joints, name=hand, where=hand, clearance_m=0.004)
    )
    values, tips = OPEN[hand]
    q = _q(model, values)
    left = _in_tcp(g, _link_points(model, geom, q, flange, tips[0]))
    right = _in_tcp(g, _link_points(model, geom, q, flange, tips[1]))
    # the first finger on +y, the other on -y, the TCP midway and within the tips' length
    assert left[:, 1].min() > 0.0 > right[:, 1].max()
    assert left[:, 1].min() == pytest.approx(-right[:, 1].max(), abs=1e-6)
    assert left[:, 2].min() < 0.0 < left[:, 2].max()
    assert abs(left[:, 0].mean()) < 0.005


@pytest.mark.parametrize("at", ["open", "closed"])
def test_panda_boxes_cover_the_finger_geometry(panda, at) -> None:
    model, geom = panda
    g = _gripper(hand_gripper(model, geom, *PANDA, name="panda", where="panda"))
    travel = 0.04 if at == "open" else 0.0
    jaw = g.stroke_max_m if at == "open" else g.stroke_min_m
    q = _q(model, {"panda_finger_joint1": travel, "panda_finger_joint2": travel})
    for link in ("panda_leftfinger", "panda_rightfinger"):
        points = _in_tcp(g, _link_points(model, geom, q, "panda_hand", link))
        assert _inside_boxes(g, jaw, points, grow=0.002).all(), link


def test_baxter_boxes_cover_most_of_the_finger_tips(baxter) -> None:
    model, geom = baxter
    g = _gripper(hand_gripper(model, geom, *BAXTER, name="baxter", where="baxter"))
    q = _q(model, OPEN["baxter"][0])
    points = np.concatenate(
        [_in_tcp(g, _link_points(model, geom, q, BAXTER[0], tip)) for tip in OPEN["baxter"][1]]
    )
    assert _inside_boxes(g, g.stroke_max_m, points, grow=0.002).mean() >= 0.9


def test_one_finger_joint_finds_its_mimic_and_any_hand_link_is_a_flange(panda) -> None:
    both = hand_gripper(*panda, *PANDA, name="panda", where="panda")
    one = hand_gripper(*panda, "panda_link8", ["panda_finger_joint1"], name="panda", where="p")
    for key in ("stroke_max_m", "pad_length_m", "finger_length_m", "pad_thickness_m"):
        assert one[key] == pytest.approx(both[key])
    # panda_hand is panda_link8 turned by -45 degrees about z
    assert one["flange_T_tcp_rpy"] == pytest.approx([0.0, 0.0, -np.pi / 4])
    assert one["flange_T_tcp_xyz"] == pytest.approx(both["flange_T_tcp_xyz"], abs=1e-12)


def test_revolute_fingers_are_refused() -> None:
    path = SHARE / "talos_data/robots/talos_reduced.urdf"
    model = pin.buildModelFromUrdf(str(path))
    with pytest.raises(ConfigError) as err:
        hand_gripper(
            model,
            pin.GeometryModel(),
            "gripper_right_base_link",
            ["gripper_right_joint"],
            name="talos",
            where="robot 'talos'",
        )
    assert str(err.value) == (
        "robot 'talos': finger joint 'gripper_right_joint' is revolute; describe this hand as a "
        "mounted gripper (arms.<arm>.mount and robot.drop_links)"
    )


def test_unknown_names_list_the_valid_ones(panda) -> None:
    with pytest.raises(
        ConfigError,
        match="unknown finger joint 'panda_finger'; prismatic "
        "joints are: panda_finger_joint1, panda_finger_joint2",
    ):
        hand_gripper(*panda, "panda_hand", ["panda_finger"], name="p", where="p")
    with pytest.raises(ConfigError, match="unknown link 'panda_hnd'; .*panda_hand"):
        hand_gripper(*panda, "panda_hnd", PANDA[1], name="p", where="p")
