"""The plan pictures: a close-up per keyframe around the object and the grippers at it, a
legend of the arms and the scene, one colour map shared by every figure and the viewer.

A three-row trajectory stands in for a plan (home; the right gripper at the object, holding
it; home again), in a cell with the clutter scene's obstacles; nothing is planned.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from pipeline.inputs.robot import load_robot
from pipeline.inputs.scene import load_scene, robot_in_scene
from pipeline.motion.validator.trajectory import Trajectory
from pipeline.report import geometry
from pipeline.report.scene import Part, PlanView, SceneModel, clip_parts, robot_figure
from pipeline.report.strips import strip_figure
from tests.conftest import make_config

EXTENTS = np.array([0.03, 0.09, 0.06])  # the object: a box about the ttube's size, metres


@pytest.fixture(scope="module")
def view(tmp_path_factory) -> PlanView:
    cfg = make_config(tmp_path_factory.mktemp("strips"), ["robot=nextage", "scene=clutter"])
    assert cfg.robot is not None
    robot = load_robot(cfg.robot, cfg.gripper)
    assert robot.table is not None
    robot = robot_in_scene(robot, load_scene(cfg, robot.table))
    world_T_obj = np.eye(4)
    world_T_obj[:3, 3] = (0.32, -0.12, robot.table.height_m + EXTENTS[2] / 2)
    world_T_tcp = np.eye(4)
    world_T_tcp[:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
    world_T_tcp[:3, 3] = world_T_obj[:3, 3] + (0.0, 0.0, 0.01)
    qa, status = robot.ik("right", world_T_tcp[None])
    assert status[0] == "ok"
    q_grasp = robot.full_q({"right": qa[0]}, robot.q_home)[0]
    k = robot.arm_names.index("right")
    grasp = np.full((3, 2), -1)
    grasp[1, k] = 0
    traj = Trajectory(
        robot.arm_names,
        np.stack([robot.q_home, q_grasp, robot.q_home]),
        np.full((3, 2), 0.03),
        grasp,
        np.stack([world_T_obj] * 3),
        np.arange(3),
        np.arange(3),
        np.ones(3, dtype=int),
        np.array(["transit", "grasp", "release"]),
        np.array(["none", "right", "right"]),
    )
    goal = world_T_obj.copy()
    goal[:3, 3] += (0.05, 0.2, 0.0)
    mesh = trimesh.creation.box(extents=EXTENTS)
    return PlanView(robot, SceneModel(robot, mesh), traj, world_T_obj, goal, "test")


def _legend(fig) -> dict:
    """The figure's one legend: its patches by label."""
    (legend,) = fig.legends
    return dict(zip([t.get_text() for t in legend.get_texts()], legend.get_patches(), strict=True))


def _limits(ax) -> np.ndarray:
    return np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]).T  # (2, 3)


def test_closeups_hold_the_object_and_the_gripper_at_it(view):
    rows = np.arange(3)
    fig = strip_figure(view, rows)
    panels = [ax for ax in fig.axes if ax.name == "3d"]
    wide, close = panels[0::2], panels[1::2]
    assert len(wide) == len(close) == len(rows)
    corners = trimesh.bounds.corners(view.model.object.bounds)  # object frame
    tcp = view.robot.fk("right", view.traj.q[1][view.robot.arm("right").q_idx]).reshape(4, 4)
    for k, i in enumerate(rows):
        box, big = _limits(close[k]), _limits(wide[k])
        T = view.traj.world_T_obj[i]
        pts = corners @ T[:3, :3].T + T[:3, 3]
        if i == 1:  # the right gripper holds the object: its TCP is in the close-up
            pts = np.vstack([pts, tcp[:3, 3]])
        assert np.all(pts >= box[0] - 1e-9) and np.all(pts <= box[1] + 1e-9)
        edge, wide_edge = np.ptp(box, axis=0), np.ptp(big, axis=0)
        assert np.all(edge < wide_edge / 3.0)  # a close-up, not the workspace again
        assert np.all(edge > EXTENTS.max())  # with room around the object for the jaws


def test_strip_legend_names_arms_object_poses_and_obstacles(view):
    fig = strip_figure(view, np.arange(3))
    patches = _legend(fig)
    want = ["right arm", "left arm", "object", "start pose", "goal pose", "obstacles", "table"]
    assert all(w in patches for w in want), list(patches)
    for key in ("right", "left", "object"):
        face = patches[geometry.LABELS[key]].get_facecolor()
        np.testing.assert_allclose(face[:3], geometry.COLOURS[key])


def test_every_figure_takes_the_arm_colours_from_one_map(view):
    import pipeline.tools.view as viewer

    assert viewer.colour255 is geometry.colour255  # the browser view: the same map
    robot = _legend(robot_figure(view.model, view.robot.q_home, "robot"))
    strip = _legend(strip_figure(view, np.arange(3)))
    for arm in ("right", "left"):
        label = geometry.LABELS[arm]
        np.testing.assert_allclose(robot[label].get_facecolor(), strip[label].get_facecolor())
        np.testing.assert_allclose(robot[label].get_facecolor()[:3], geometry.COLOURS[arm])
    assert len({geometry.COLOURS[k] for k in ("right", "left", "object", "start", "goal")}) == 5


def test_clip_parts_cuts_a_box_to_the_close_up():
    part = Part("slab", "table", trimesh.creation.box(extents=(1.0, 1.0, 0.1)), np.eye(4))
    box = np.array([[-0.1, -0.2, -0.5], [0.3, 0.2, 0.5]])
    (cut,) = clip_parts([part], box)
    v = cut.world_vertices()
    assert np.all(v >= box[0] - 1e-9) and np.all(v <= box[1] + 1e-9)
    # the top face's cut is the box's footprint: 0.4 x 0.4 m
    top = cut.mesh.area_faces[cut.mesh.face_normals[:, 2] > 0.99].sum()
    np.testing.assert_allclose(top, 0.16, rtol=1e-9)
    assert clip_parts([part], box + 5.0) == []  # wholly outside: dropped
