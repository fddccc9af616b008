"""The handover stage: held-object feasibility per arm and collision-free grasp pairs."""

from __future__ import annotations

import numpy as np
import polars as pl
import pytest

from pipeline import catalog, io
from pipeline.feasibility.handover import gripper_pair_clear
from pipeline.robot.gripper import Gripper
from pipeline.robots import load_robot
from tests.conftest import run_stage
from tests.robot.helpers import gripper_config


@pytest.fixture(scope="module")
def handover_data(smoke_data):
    tmp, _ = smoke_data
    cfg = run_stage(
        tmp, "handover", ["robot=nextage", "object=ttube", "scale=smoke", "compute.n_jobs=1"]
    )
    d = catalog.output_dir(cfg, "handover", robot="nextage", object="ttube")
    grasps = io.read_table(
        catalog.path(cfg, "grasps", gripper="robotiq85", object="ttube"), "grasps"
    )
    return (
        cfg,
        io.read_table(d / "handover_poses.parquet", "handover_poses"),
        io.read_table(d / "handover_grasps.parquet", "handover_grasps"),
        io.read_table(d / "handover_pairs.parquet", "handover_pairs"),
        grasps,
    )


def test_pose_count_matches_scale(handover_data):
    cfg, poses, hg, _, grasps = handover_data
    n_dirs = 12  # icosphere level 0
    lattice = int(np.prod(cfg.scale.handover_lattice))
    assert poses.height == lattice * n_dirs * cfg.scale.n_rolls
    assert hg.height == 2 * poses.height * grasps.height


def test_feasible_rows_hold_the_object_and_respect_the_cone(handover_data):
    cfg, poses, hg, _, grasps = handover_data
    robot = load_robot(cfg.robot, cfg.gripper)
    world_T_obj = poses["world_T_obj"].to_numpy().reshape(-1, 4, 4)
    obj_T_grasp = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
    for arm, side in (("right", 1.0), ("left", -1.0)):
        ok = hg.filter((pl.col("arm") == arm) & (pl.col("status") == "ok"))
        assert ok.height > 0
        want = world_T_obj[ok["handover_id"].to_numpy()] @ obj_T_grasp[ok["grasp_id"].to_numpy()]
        got = robot.fk(arm, np.array(ok["q_grasp"].to_list()))
        np.testing.assert_allclose(got[:, :3, 3], want[:, :3, 3], atol=1e-4)
        assert np.all(side * want[:, 1, 2] >= np.cos(np.deg2rad(60.0)) - 1e-9)
    outside = hg.filter(pl.col("status") == "approach_cone")
    assert outside.height > 0 and outside["q_grasp"].null_count() == outside.height


def test_ok_pairs_are_feasible_for_both_arms_and_clear(handover_data):
    cfg, _, hg, pairs, grasps = handover_data
    ok = pairs.filter(pl.col("status") == "ok")
    assert ok.height > 0
    feas = hg.filter(pl.col("status") == "ok").select("arm", "handover_id", "grasp_id")
    left = feas.filter(pl.col("arm") == "left").rename({"grasp_id": "grasp_left"}).drop("arm")
    right = feas.filter(pl.col("arm") == "right").rename({"grasp_id": "grasp_right"}).drop("arm")
    joined = ok.join(left, on=["handover_id", "grasp_left"]).join(
        right, on=["handover_id", "grasp_right"]
    )
    assert joined.height == ok.height
    g = Gripper.from_config(gripper_config("robotiq85"))
    T = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
    jaw = grasps["jaw_width_m"].to_numpy()
    clear = gripper_pair_clear(g, T, jaw, ok["grasp_left"].to_numpy(), ok["grasp_right"].to_numpy())
    assert clear.all()


def test_same_grasp_for_both_hands_collides():
    g = Gripper.from_config(gripper_config("robotiq85"))
    T = np.stack([np.eye(4), np.eye(4)])
    T[1, :3, 3] = [0.0, 0.0, 0.5]  # far apart along the approach
    out = gripper_pair_clear(g, T, np.array([0.03, 0.03]), np.array([0, 0]), np.array([0, 1]))
    assert out.tolist() == [False, True]
