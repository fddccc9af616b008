"""``robot_setup``: the collision filter, checked against brute force on the mesh robot.

Oracle: every link pair's collision count over the same random configurations, from
pinocchio's ``computeCollisions`` on all pairs (no bounding spheres, no pruning): the sampler's
``always`` / ``never`` lists must be exactly the pairs the brute force classifies so.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np
import pinocchio as pin
import pytest

from pipeline.errors import ConfigError
from pipeline.inputs.robot import build_from_config, full_geometry
from pipeline.robot.pairs import collision_filter, parse_pairs, random_configurations, srdf_pairs
from pipeline.runner import to_config
from pipeline.tools import robot_setup

from .helpers import USER_GRIPPER, _compose, gripper_config
from .meshy import meshy_config, write_meshy

N = 1500


@pytest.fixture(scope="module")
def meshy_urdf(tmp_path_factory):
    return write_meshy(tmp_path_factory.mktemp("meshy"))


def _brute(model, geom, skip, n, seed):
    links = [model.frames[g.parentFrame].name for g in geom.geometryObjects]
    gm = geom.clone()
    keys = []
    for i in range(len(links)):
        for j in range(i + 1, len(links)):
            if links[i] != links[j] and frozenset((links[i], links[j])) not in skip:
                gm.addCollisionPair(pin.CollisionPair(i, j))
                keys.append(tuple(sorted((links[i], links[j]))))
    gd, data = gm.createData(), model.createData()
    hits: dict[tuple[str, str], int] = dict.fromkeys(keys, 0)
    for q in random_configurations(model, n, seed):
        pin.computeCollisions(model, data, gm, gd, q, False)
        hit = {keys[k] for k, r in enumerate(gd.collisionResults) if r.isCollision()}
        for key in hit:
            hits[key] += 1
    return hits


def test_filter_matches_brute_force(meshy_urdf):
    model, geom, xml, _ = full_geometry(asdict(meshy_config(meshy_urdf)))
    filt = collision_filter(model, geom, xml, [], N, 0.6, seed=3)
    skip = {frozenset(p) for p in filt.adjacent}
    hits = _brute(model, geom, skip, N, 3)
    assert sorted(p for p, h in hits.items() if h == 0) == filt.never
    assert [p[:2] for p in filt.always] == sorted(p for p, h in hits.items() if h >= 0.6 * N)
    assert filt.n_checked == len(hits)
    assert ("base", "head") in filt.adjacent and ("l_link2", "l_link3") in filt.adjacent


def test_srdf_pairs_are_imported(meshy_urdf, tmp_path):
    srdf = tmp_path / "meshy.srdf"
    srdf.write_text(
        '<robot name="meshy"><disable_collisions link1="r_link2" link2="l_link2" reason="Never"/>'
        '<disable_collisions link1="r_link2" link2="no_such_link" reason="Never"/></robot>'
    )
    assert srdf_pairs(srdf.read_text(), {"r_link2", "l_link2"}, "s") == [
        ("l_link2", "r_link2", "Never")
    ]
    cfg = _setup_config(meshy_urdf, tmp_path, srdf=str(srdf))
    robot_setup.run(cfg)
    text = (tmp_path / "disabled_pairs.txt").read_text()
    assert "l_link2 r_link2  # srdf (Never)" in text
    pairs = parse_pairs(text, {f.name for f in _links(meshy_urdf)}, "x")
    assert frozenset(("l_link2", "r_link2")) in pairs


def test_tool_writes_a_filter_the_loader_reads(meshy_urdf, tmp_path):
    cfg = _setup_config(meshy_urdf, tmp_path)
    robot_setup.run(cfg)
    out = tmp_path / "disabled_pairs.txt"
    robot = build_from_config(asdict(cfg.robot), asdict(gripper_config(USER_GRIPPER)))
    assert robot.model.disabled == parse_pairs(
        out.read_text(), {f.name for f in _links(meshy_urdf)}, str(out)
    )
    assert robot.colliding_links() == []


def test_home_in_collision_is_one_line_naming_the_links(meshy_urdf, tmp_path):
    cfg = _setup_config(meshy_urdf, tmp_path)
    robot = build_from_config(asdict(meshy_config(meshy_urdf)), asdict(gripper_config("robotiq85")))
    arm = robot.arm("right")
    Q = robot.full_q({"right": np.random.default_rng(0).uniform(arm.lower, arm.upper, (400, 6))})
    bad = Q[np.flatnonzero(robot.check(Q) == "self_collision")[0], arm.q_idx]
    cfg.robot.arms["right"].home = [float(v) for v in bad]
    with pytest.raises(ConfigError) as err:
        robot_setup.run(cfg)
    msg = str(err.value)
    assert "\n" not in msg and err.value.exit_code == 2
    assert "home configuration collides at links" in msg and "(self_collision)" in msg
    assert (tmp_path / "disabled_pairs.txt").is_file()  # the filter itself is written


def _setup_config(urdf, tmp_path, **kw):
    cfg = to_config(_compose(["stage=robot_setup", "robot=nextage", "stage.n_samples=800"]))
    cfg.robot = meshy_config(urdf, disabled_pairs=str(tmp_path / "disabled_pairs.txt"), **kw)
    return cfg


def _links(urdf):
    model, _, _, _ = full_geometry(asdict(meshy_config(urdf)))
    return model.frames
