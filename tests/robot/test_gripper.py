"""Gripper models: config files, TCP convention, geometry that follows the jaw width."""

from __future__ import annotations

import coal
import numpy as np
import pytest
import trimesh
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from scipy.spatial.transform import Rotation

from pipeline.config import CONF_DIR, GripperConfig, group_options, register_configs
from pipeline.errors import ConfigError
from pipeline.robot.gjk import tight_gjk
from pipeline.robot.gripper import (
    SHAPE_NAMES,
    Gripper,
    GripperObjectChecker,
    convex_shape,
    flange_T_tcp,
    gripper_geometry,
    rpy_to_matrix,
    tcp_T_shapes,
    to_transform,
)

GRIPPERS = group_options("gripper")


def load(name: str) -> Gripper:
    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose(config_name="config", overrides=[f"gripper={name}"])
    gcfg = OmegaConf.to_object(cfg.gripper)
    assert isinstance(gcfg, GripperConfig)
    return Gripper.from_config(gcfg)


def test_both_grippers_exist() -> None:
    assert {"robotiq85", "hrp5p_hand"} <= set(GRIPPERS)


@pytest.mark.parametrize("name", GRIPPERS)
def test_config_name_matches_file(name: str) -> None:
    assert load(name).name == name


def test_facts() -> None:
    rq, hrp = load("robotiq85"), load("hrp5p_hand")
    assert (rq.stroke_min_m, rq.stroke_max_m) == (0.0, 0.085)
    assert (rq.pad_width_m, rq.pad_length_m, rq.pad_thickness_m) == (0.020, 0.035, 0.005)
    assert np.isclose(flange_T_tcp(rq)[2, 3], 0.15)
    assert hrp.stroke_max_m == 0.082
    assert np.isclose(flange_T_tcp(hrp)[2, 3], 0.1727)
    assert hrp.palm_size_m == (0.100, 0.106, 0.115)


@pytest.mark.parametrize("name", GRIPPERS)
@pytest.mark.parametrize("w", [0.0, 0.03, 0.085])
def test_pads_follow_jaw_width(name: str, w: float) -> None:
    g = load(name)
    geom = gripper_geometry(g, w)
    assert len(geom) == len(SHAPE_NAMES)
    by_name = dict(zip(SHAPE_NAMES, geom, strict=True))
    for side, sign in (("left", 1.0), ("right", -1.0)):
        box, tcp_T_pad = by_name[f"pad_{side}"]
        assert isinstance(box, coal.Box)
        inner_face_y = tcp_T_pad[1, 3] - sign * box.halfSide[1]
        assert np.isclose(inner_face_y, sign * w / 2)  # contact faces at y = ±w/2
        assert np.isclose(tcp_T_pad[2, 3], 0.0)  # TCP at the middle of the pad length
        fbox, tcp_T_finger = by_name[f"finger_{side}"]
        assert np.isclose(tcp_T_finger[2, 3] + fbox.halfSide[2], box.halfSide[2])  # tips flush
        assert sign * (tcp_T_finger[1, 3] - tcp_T_pad[1, 3]) > 0  # finger behind the pad
    pbox, tcp_T_palm = by_name["palm"]
    assert tcp_T_palm[2, 3] + pbox.halfSide[2] < 0.0  # palm behind the TCP (z = approach)


def test_palm_at_flange_for_robotiq() -> None:
    g = load("robotiq85")
    pbox, tcp_T_palm = gripper_geometry(g, 0.05)[0]
    flange_T_palm = flange_T_tcp(g) @ tcp_T_palm
    assert np.isclose(flange_T_palm[2, 3] - pbox.halfSide[2], 0.0, atol=1e-9)


def test_batched_matches_scalar() -> None:
    g = load("robotiq85")
    widths = np.array([0.01, 0.04, 0.08])
    batched = tcp_T_shapes(g, widths)
    assert batched.shape == (3, 5, 4, 4)
    for i, w in enumerate(widths):
        np.testing.assert_allclose(batched[i], tcp_T_shapes(g, w))


def test_closed_gripper_pads_touch_thin_plate() -> None:
    """A 2 mm plate between the pads collides at w = 1 mm, not at w = 3 mm."""
    g = load("robotiq85")
    plate = coal.Box(0.05, 0.002, 0.05)
    identity = coal.Transform3s()
    for w, expect in ((0.001, True), (0.003, False)):
        hit = False
        for shape, tcp_T_shape in gripper_geometry(g, w):
            res = coal.CollisionResult()
            coal.collide(
                shape, to_transform(tcp_T_shape), plate, identity, coal.CollisionRequest(), res
            )
            hit |= res.isCollision()
        assert hit == expect


def test_rpy_matches_urdf_convention() -> None:
    R = rpy_to_matrix((0.0, 0.0, np.pi / 2))
    np.testing.assert_allclose(R @ [1.0, 0, 0], [0, 1.0, 0], atol=1e-12)
    R = rpy_to_matrix((0.3, -0.2, 1.1))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)


def test_bad_config_is_config_error() -> None:
    cfg = GripperConfig(name="bad", stroke_min_m=0.05, stroke_max_m=0.01)
    with pytest.raises(ConfigError, match="stroke"):
        Gripper.from_config(cfg)


def _coal_reference(g: Gripper, parts: list, obj_T_tcp: np.ndarray, widths: np.ndarray):  # noqa: ANN001, ANN202
    """Row by row, every (box, part) pair with coal.collide at the planner's GJK settings."""
    shapes = [convex_shape(v, f) for v, f in parts]
    identity = coal.Transform3s()
    out = np.zeros(len(obj_T_tcp), dtype=bool)
    for i, (T, w) in enumerate(zip(obj_T_tcp, widths, strict=True)):
        for box, tcp_T_shape in gripper_geometry(g, float(w)):
            for shape in shapes:
                req, res = tight_gjk(coal.CollisionRequest()), coal.CollisionResult()
                if coal.collide(box, to_transform(T @ tcp_T_shape), shape, identity, req, res):
                    out[i] = True
    return out


@pytest.mark.parametrize("name", GRIPPERS)
def test_gripper_object_checker_equals_coal_pair_by_pair(name: str) -> None:
    """The pooled check (every row in one pinocchio call) against coal on each box and part:
    the same answer on 600 random grippers around a two-part object, ~40 % of them touching."""
    g = load(name)
    gen = np.random.default_rng(5)
    box = trimesh.creation.box([0.04, 0.03, 0.05])
    ball = trimesh.creation.icosphere(2, 0.02)
    ball.apply_translation([0.0, 0.0, 0.04])
    parts = [(m.vertices, m.faces) for m in (box, ball)]
    n = 600
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = Rotation.random(n, random_state=6).as_matrix()
    T[:, :3, 3] = gen.uniform(-0.12, 0.12, (n, 3))
    widths = gen.uniform(0.0, g.stroke_max_m, n)
    got = GripperObjectChecker(g, parts).collides(T, widths)
    assert 0.2 < got.mean() < 0.8
    assert np.array_equal(got, _coal_reference(g, parts, T, widths))
    assert GripperObjectChecker(g, parts).collides(T[:0], widths[:0]).shape == (0,)
    assert not GripperObjectChecker(g, []).collides(T, widths).any()
