"""Views of plans: the render stage's keyframe strip PNG and GIF, and the viser replay page.

A small synthetic trajectory (home -> an IK pose of each arm over the table, the ttube resting
between) stands in for the queries stage's output.
"""

from __future__ import annotations

import socket
import time
import urllib.request

import numpy as np
import pytest
from PIL import Image

from pipeline import catalog, io
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.plan_view import load_plan
from pipeline.inputs.robot import load_robot
from pipeline.motion.planner import plan_segment
from pipeline.motion.segments import Segment, build_trajectory
from pipeline.motion.validator.trajectory import trajectory_frame
from pipeline.report.strips import keyframe_rows
from tests.conftest import make_config, run_cli, run_stage

SEL = ["robot=nextage", "object=ttube", "render.task_id=0", "render.planner=auto"]


@pytest.fixture(scope="module")
def plan_data(tmp_path_factory):
    """tmp folder with mesh/ttube and queries/nextage/ttube/trajectories.parquet."""
    tmp = tmp_path_factory.mktemp("render")
    cfg = run_stage(tmp, "mesh", ["object=ttube"])
    cfg = make_config(tmp, ["robot=nextage", "object=ttube"])
    assert cfg.robot is not None
    robot = load_robot(cfg.robot, cfg.gripper)
    robot.add_object("ttube", load_mesh_outputs(cfg, "ttube").parts)
    world_T_obj = np.eye(4)
    world_T_obj[:3, 3] = (0.36, 0.0, robot.table.height_m + 0.015)
    q, segs, paths = robot.q_home, [], []
    for arm, y in (("right", -0.15), ("left", 0.15)):
        T = np.eye(4)
        T[:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
        T[:3, 3] = (0.30, y, robot.table.height_m + 0.12)
        qa, st = robot.ik(arm, T[None])
        assert st[0] == "ok"
        goal = robot.full_q({arm: qa[0]}, q)[0]
        seg = Segment(
            "transit",
            len(segs),
            (arm,),
            q,
            goal,
            (0.085, 0.085),
            (-1, -1),
            (None, None),
            world_T_obj,
        )
        res = plan_segment(robot, "ttube", seg, cfg.motion, seed=1)
        assert res.ok, res.cause
        segs.append(seg)
        paths.append(res.path)
        q = goal
    traj = build_trajectory(robot, segs, paths)
    out = catalog.path(cfg, "trajectories")
    io.write_table(trajectory_frame(traj, 0, "auto", "any"), "trajectories", out)
    return tmp


def test_render_writes_strip_and_gif(plan_data):
    cfg = run_stage(plan_data, "render", [*SEL, "render.gif_frames=5", "render.n_keyframes=4"])
    out = plan_data / "reports" / "figures" / "plans"
    png, gif = out / "nextage_ttube_task0_auto_any.png", out / "nextage_ttube_task0_auto_any.gif"
    assert png.exists() and gif.exists()
    img = np.asarray(Image.open(png).convert("RGB"))
    assert img.shape[1] > 1.5 * img.shape[0]  # a strip: 4 keyframes, each a wide over a close-up
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50  # drawn, not blank
    with Image.open(gif) as g:
        assert g.n_frames == 5
        shown_ms = 0
        for k in range(g.n_frames):
            g.seek(k)
            shown_ms += g.info["duration"]
    # the GIF plays in real time: its frames last as long as the timed plan
    view = load_plan(make_config(plan_data, SEL))
    assert view.duration_s is not None and view.duration_s > 1.0
    assert shown_ms == pytest.approx(1000.0 * view.duration_s, abs=5 * 10)  # GIF: 10 ms steps
    assert (plan_data / "reports" / "timings" / "render" / "nextage" / "ttube.json").exists()
    assert cfg.render.task_id == 0


def test_keyframes_cover_start_and_end(plan_data):
    view = load_plan(make_config(plan_data, SEL))
    rows = keyframe_rows(view.traj, 4)
    assert rows[0] == 0 and rows[-1] == len(view.traj) - 1 and len(rows) == 4
    assert np.allclose(view.world_T_init, view.traj.world_T_obj[0])


def test_render_names_the_plans_it_has(plan_data):
    r = run_cli(
        "stage=render",
        "robot=nextage",
        "object=ttube",
        "render.task_id=99",
        f"paths.processed={plan_data}/processed",
        f"paths.reports={plan_data}/reports",
    )
    assert r.returncode != 0
    assert "no validated trajectory for task 99" in r.stderr and "0/auto/any" in r.stderr


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_view_serves_a_page(plan_data):
    from pipeline.tools.view import serve

    port = _free_port()
    server = serve(load_plan(make_config(plan_data, SEL)), "127.0.0.1", port, n_states=10)
    try:
        body, deadline = b"", time.time() + 20
        while time.time() < deadline:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5) as resp:
                    assert resp.status == 200
                    body = resp.read()
                    break
            except OSError:
                time.sleep(0.2)
        assert b"<html" in body.lower() or b"<!doctype html" in body.lower()
    finally:
        server.stop()
