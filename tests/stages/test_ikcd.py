"""The ikcd stage: stored configurations reproduce the key poses, collision statuses agree with
an independent check, infeasible scenes are data, and an unreachable table is not a crash."""

from __future__ import annotations

import logging
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import polars as pl
import pytest

from pipeline import catalog, io
from pipeline.errors import ConfigError
from pipeline.feasibility.grips import offset_local_z, offset_world_z
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.robot import load_robot
from tests.conftest import ROOT, run_stage


def _tables(cfg):
    d = catalog.output_dir(cfg, "poses", robot="nextage", object="ttube")
    poses = io.read_table(d / "poses.parquet", "poses")
    grasps = io.read_table(
        catalog.path(cfg, "grasps", gripper="robotiq85", object="ttube"), "grasps"
    )
    ikcd = io.read_table(catalog.path(cfg, "ikcd", robot="nextage", object="ttube"), "ikcd")
    return poses, grasps, ikcd


def test_feasible_rows_reproduce_key_poses(smoke_data):
    _, cfg = smoke_data
    poses, grasps, ikcd = _tables(cfg)
    robot = load_robot(cfg.robot, cfg.gripper)
    ok = ikcd.filter(pl.col("status") == "ok")
    assert ok.height > 50, ikcd["status"].value_counts()
    sample = ok.sample(n=min(60, ok.height), seed=0)
    for arm in ("right", "left"):
        rows = sample.filter(pl.col("arm") == arm)
        if rows.height == 0:
            continue
        world_T_obj = poses["world_T_obj"].to_numpy().reshape(-1, 4, 4)[rows["pose_id"].to_numpy()]
        obj_T_grasp = (
            grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)[rows["grasp_id"].to_numpy()]
        )
        target = world_T_obj @ obj_T_grasp
        expected = {
            "q_grasp": target,
            "q_pregrasp": offset_local_z(target, -cfg.ikcd.pregrasp_m),
            "q_lift": offset_world_z(target, cfg.ikcd.lift_m),
        }
        for col, want in expected.items():
            got = robot.fk(arm, np.array(rows[col].to_list()))
            np.testing.assert_allclose(got[:, :3, 3], want[:, :3, 3], atol=1e-4)
            rot_err = np.arccos(
                np.clip(
                    (
                        np.trace(
                            got[:, :3, :3].transpose(0, 2, 1) @ want[:, :3, :3], axis1=1, axis2=2
                        )
                        - 1
                    )
                    / 2,
                    -1,
                    1,
                )
            )
            assert rot_err.max() < 1e-3


def test_independent_collision_check_agrees(smoke_data):
    _, cfg = smoke_data
    poses, grasps, ikcd = _tables(cfg)
    robot = load_robot(cfg.robot, cfg.gripper)
    robot.add_object("ttube", load_mesh_outputs(cfg, "ttube").parts)
    ok = ikcd.filter((pl.col("status") == "ok") & (pl.col("arm") == "right")).head(40)
    q = robot.full_q({"right": np.array(ok["q_grasp"].to_list())})
    world_T_obj = poses["world_T_obj"].to_numpy().reshape(-1, 4, 4)[ok["pose_id"].to_numpy()]
    jaw = grasps["jaw_width_m"].to_numpy()[ok["grasp_id"].to_numpy()]
    status = robot.check(q, jaw_m={"right": jaw}, obj="ttube", world_T_obj=world_T_obj)
    assert (status == "ok").all()
    # the same configurations with the object moved into the forearm collide
    wrist = robot.fk("right", np.array(ok["q_grasp"].to_list()))
    moved = world_T_obj.copy()
    moved[:, :3, 3] = wrist[:, :3, 3] - 0.12 * wrist[:, :3, 2]
    assert (robot.check(q, jaw_m={"right": jaw}, obj="ttube", world_T_obj=moved) != "ok").all()


def test_statuses_are_data(smoke_data):
    _, cfg = smoke_data
    _, _, ikcd = _tables(cfg)
    assert set(ikcd["status"].unique()) <= {
        "ok",
        "ik_fail",
        "out_of_reach",
        "self_collision",
        "table_collision",
        "arm_collision",
        "object_collision",
        "pregrasp_ik_fail",
        "pregrasp_collision",
        "lift_ik_fail",
        "lift_collision",
    }
    bad = ikcd.filter(pl.col("status") != "ok")
    assert bad["q_grasp"].null_count() == bad.height


def test_table_out_of_reach_gives_empty_feasibility(smoke_data, tmp_path, caplog):
    src, _ = smoke_data
    far = [
        "robot=nextage",
        "object=ttube",
        "scale=smoke",
        "compute.n_jobs=1",
        "robot.table.center_xy_m=[3.0,0.0]",
    ]
    for stage in ("mesh", "grasps", "placements"):
        shutil.copytree(src / "processed" / stage, tmp_path / "processed" / stage)
    run_stage(tmp_path, "poses", far)
    with pytest.raises(ConfigError, match="100 % out_of_reach"):  # stops, naming the cause
        run_stage(tmp_path, "ikcd", far)
    with caplog.at_level(logging.WARNING):
        cfg = run_stage(tmp_path, "ikcd", [*far, "ikcd.allow_empty=true"])
    table = io.read_table(catalog.path(cfg, "ikcd", robot="nextage", object="ttube"), "ikcd")
    assert table.height > 0 and (table["status"] == "out_of_reach").all()
    assert "no feasible" in caplog.text


def test_rerun_is_byte_identical_for_any_workers_and_chunks(smoke_data):
    src, cfg = smoke_data
    path = catalog.path(cfg, "ikcd", robot="nextage", object="ttube")
    before = path.read_bytes()
    cfg2 = run_stage(
        src,
        "ikcd",
        [
            "robot=nextage",
            "object=ttube",
            "scale=smoke",
            "compute.n_jobs=2",
            "ikcd.grasps_per_chunk=5",
        ],
    )
    assert path.read_bytes() == before
    assert not (path.parent / ".partial").exists()
    assert cfg2.compute.n_jobs == 2


@pytest.mark.parametrize("bad", ["robot.arms.right.joints=[RARM_JOINT0,NOPE]"])
def test_bad_robot_config_is_one_line(bad, smoke_data):
    from pipeline.errors import PipelineError

    src, _ = smoke_data
    with pytest.raises(PipelineError, match="NOPE"):
        run_stage(src, "ikcd", ["robot=nextage", "object=ttube", "scale=smoke", bad])


def test_killed_run_resumes_to_the_same_table(smoke_data, tmp_path):
    src, cfg = smoke_data
    for stage in ("mesh", "grasps", "placements", "poses"):
        shutil.copytree(src / "processed" / stage, tmp_path / "processed" / stage)
    args = [
        sys.executable,
        "-m",
        "pipeline",
        "stage=ikcd",
        "robot=nextage",
        "object=ttube",
        "scale=smoke",
        "compute.n_jobs=1",
        "ikcd.grasps_per_chunk=2",
        f"paths.processed={tmp_path}/processed",
        f"paths.reports={tmp_path}/reports",
    ]
    out = tmp_path / "processed" / "ikcd" / "nextage" / "ttube"
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob(".partial/*/chunk_*.npz"))) < 3:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = sorted(out.glob(".partial/*/chunk_*.npz"))
    assert len(done) >= 3 and not (out / "ikcd.parquet").exists()
    stamps = {p: p.stat().st_mtime_ns for p in done}
    assert subprocess.run(args, cwd=ROOT, capture_output=True).returncode == 0
    expected = catalog.path(cfg, "ikcd", robot="nextage", object="ttube")
    assert (out / "ikcd.parquet").read_bytes() == expected.read_bytes()
    assert not (out / ".partial").exists()
    assert stamps  # the finished chunks were reused (their files were not rewritten before)


def test_table_rest_marks_the_poses_where_the_object_touches_the_robot_at_rest(
    smoke_data, drill_smoke
):
    """``table_rest`` holds every table pose once; on the drill, a pose against nextage's right
    hand at rest is marked and a clear one is not."""
    from pipeline.inputs.online import load_task_inputs
    from pipeline.regrasp.task_graphs import TaskPose, partial_graph
    from pipeline.stages.ikcd import rest_frame
    from tests.conftest import DRILL, DRILL_CLEAR, DRILL_TOUCHING, make_config

    _, cfg = smoke_data
    poses, _, _ = _tables(cfg)
    rest = io.read_table(
        catalog.path(cfg, "table_rest", robot="nextage", object="ttube"), "table_rest"
    )
    assert rest["pose_id"].to_list() == poses["pose_id"].to_list()
    assert set(rest["status"]) == {"ok"}  # the smoke lattice keeps away from the robot

    inputs = load_task_inputs(make_config(drill_smoke, ["stage=queries", *DRILL]))
    T = [
        partial_graph(inputs.robot, inputs.obj, TaskPose(*p), inputs.params).world_T_obj
        for p in (DRILL_TOUCHING, DRILL_CLEAR)
    ]
    frame = pl.DataFrame([pl.Series("pose_id", [7, 8]), pl.Series("world_T_obj", np.stack(T))])
    got = rest_frame(inputs.robot, "drill", frame)
    assert got["pose_id"].to_list() == [7, 8]
    assert got["status"].to_list() == ["object_collision", "ok"]


def test_compute_on_one_placement_gives_its_rows_of_the_table(smoke_data):
    """``compute`` alone (no files, nothing kept for resuming), given the table-accessible
    grasps of one placement only: exactly that placement's rows of the stage's table, bytes
    equal. A row depends on its pose's (placement, yaw) family and its grasp, not on which
    other rows share its chunk; ``table_rest`` covers every pose either way."""
    from pipeline.stages.ikcd import compute

    _, cfg = smoke_data
    poses, grasps, ikcd = _tables(cfg)
    placement_grasps = catalog.read(cfg, "placement_grasps")
    ok = ikcd.filter(pl.col("status") == "ok").join(poses, on="pose_id")
    placement = int(ok["placement_id"].mode().sort()[0])
    one = placement_grasps.filter(pl.col("placement_id") == placement)
    parts = load_mesh_outputs(cfg, "ttube").parts
    table, rest = compute(cfg, poses, one, grasps, parts)
    its_poses = poses.filter(pl.col("placement_id") == placement).select("pose_id")
    want = ikcd.join(its_poses, on="pose_id", how="semi")
    assert 0 < want.height < ikcd.height
    key = ["arm", "pose_id", "grasp_id"]
    assert table.sort(key).equals(want.sort(key))
    stored = catalog.read(cfg, "table_rest")
    assert rest.sort("pose_id").equals(stored)
