"""The execution stage on the smoke dataset: every validated trajectory timed within the URDF's
velocity and the configured acceleration limits, checked by the validator, stored sampled; a
timing the validator refuses is kept and named; bad parameters are one clear error."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import polars as pl
import pytest

from pipeline import catalog, io
from pipeline.errors import ConfigError
from pipeline.inputs.robot import load_robot
from pipeline.motion.timing import joint_names, robot_limits
from pipeline.motion.validator.dynamics import robot_urdf_limits, urdf_limits
from pipeline.stages import execution
from tests.conftest import SMOKE, ensure_queries, make_config, run_stage

KEY = ["task_id", "planner", "condition"]


@pytest.fixture(scope="module")
def executed(smoke_data):
    tmp, _ = smoke_data
    ensure_queries(tmp)
    cfg = make_config(tmp, ["stage=execution", *SMOKE])
    if not catalog.path(cfg, "execution").is_file():
        cfg = run_stage(tmp, "execution", SMOKE)
    return (
        cfg,
        catalog.read(cfg, "trajectories"),
        catalog.read(cfg, "execution"),
        catalog.read(cfg, "timed_trajectories"),
    )


def test_every_validated_trajectory_is_timed_and_passes(executed):
    _, traj, summary, _ = executed
    plans = traj.select(KEY).unique().sort(KEY)
    assert plans.height > 0 and summary.select(KEY).sort(KEY).equals(plans)
    assert summary["timing_ok"].all() and (summary["reason"] == "").all()
    assert (summary["duration_s"] > 0).all() and (summary["event_s"] > 0).all()
    total = summary["move_s"] + summary["event_s"]
    np.testing.assert_allclose(total.to_numpy(), summary["duration_s"].to_numpy(), rtol=1e-12)
    assert (summary["n_lines"] > 0).all()


def test_stored_samples_start_and_end_on_the_plan_within_the_limits(executed):
    cfg, traj, summary, samples = executed
    robot = load_robot(cfg.robot, cfg.gripper)
    names = joint_names(robot)
    lower, upper, vel = urdf_limits(Path(robot.urdf_path).read_text(), names)
    vel = np.where(np.isfinite(vel), vel, cfg.motion.velocity_rad_s)
    acc = cfg.motion.acceleration_rad_s2
    meta = catalog.read_metadata(cfg, "timed_trajectories")
    assert meta["joint_names"] == names and meta["table_dt_s"] == cfg.execution.table_dt_s
    for (key, s), row in zip(
        samples.group_by(KEY, maintain_order=True),
        summary.sort(KEY).iter_rows(named=True),
        strict=True,
    ):
        assert tuple(key) == (row["task_id"], row["planner"], row["condition"])
        t = s["t_s"].to_numpy()
        assert t[0] == 0.0 and np.all(np.diff(t) > 0) and t[-1] == pytest.approx(row["duration_s"])
        assert np.diff(t).max() <= cfg.execution.table_dt_s + 1e-9
        q, qd, qdd = (np.asarray(s[c].to_list()) for c in ("q", "qd", "qdd"))
        w = traj.filter(
            (pl.col("task_id") == key[0])
            & (pl.col("planner") == key[1])
            & (pl.col("condition") == key[2])
        ).sort("segment", "index")
        np.testing.assert_array_equal(q[0], w["q"][0].to_numpy())
        np.testing.assert_array_equal(q[-1], w["q"][-1].to_numpy())
        assert np.all(q >= lower - 1e-9) and np.all(q <= upper + 1e-9)
        assert np.all(np.abs(qd) <= vel + 1e-9) and np.all(np.abs(qdd) <= acc + 1e-9)
        assert not np.any(qd[-1]) and not np.any(qd[0])  # from rest, to rest


def test_a_timing_faster_than_the_validators_limits_is_refused_and_named(executed, caplog):
    cfg, traj, _, _ = executed
    robot = load_robot(cfg.robot, cfg.gripper)
    m = cfg.motion
    fast = robot_limits(robot, m.velocity_rad_s, m.acceleration_rad_s2, m.gripper_speed_m_s)
    urdf = robot_urdf_limits(robot, joint_names(robot), m.velocity_rad_s)
    slow = (urdf[0], urdf[1], urdf[2] / 2.0)  # the validator allows half the parameteriser's
    checks = execution.Checks(slow, m.acceleration_rad_s2, m.gripper_speed_m_s)
    summary, _ = execution.compute(cfg, traj, robot.arm_names, fast, checks)
    assert not summary["timing_ok"].any()
    assert summary["reason"].str.contains("velocity over the limit").all()


def test_no_validated_trajectory_writes_empty_tables_and_warns(executed, tmp_path, caplog):
    cfg, traj, _, _ = executed
    out = make_config(tmp_path, ["stage=execution", *SMOKE])
    path = catalog.path(out, "trajectories")
    io.write_table(traj.clear(), "trajectories", path)
    with caplog.at_level(logging.WARNING):
        execution.run(out)
    assert catalog.read(out, "execution").height == 0
    assert catalog.read(out, "timed_trajectories").height == 0
    assert "queries validated no plan" in caplog.text


@pytest.mark.parametrize(
    "override, message",
    [
        ("execution.table_dt_s=0", "sample steps must be > 0"),
        ("motion.acceleration_rad_s2=0", "limits must be positive"),
    ],
)
def test_bad_sample_step_or_limit_is_one_clear_error(executed, tmp_path, override, message):
    _, traj, _, _ = executed
    cfg = make_config(tmp_path, ["stage=execution", *SMOKE, override])
    io.write_table(traj, "trajectories", catalog.path(cfg, "trajectories"))
    with pytest.raises(ConfigError, match=message):
        execution.run(cfg)
    assert not catalog.path(cfg, "execution").exists()  # nothing half-written


def test_the_default_datasets_timings_all_pass() -> None:
    """The committed outputs (dvc.lock keeps them current): every validated plan of the default
    dataset has a timing the validator passed."""
    root = Path(__file__).resolve().parents[2]
    metrics = json.loads((root / "reports" / "metrics.json").read_text())
    assert metrics["execution_refused"] == 0
    assert set(metrics["execution_median_s"]) == {"single", "dual", "auto"}
    assert "Timings the validator refused: 0." in (root / "reports" / "execution.md").read_text()
