"""Collision meshes: paths, scale, the three modes, and a missing file as one line.

Oracle: the mesh robot (tests/robot/meshy.py) is the primitive two-arm robot with every box,
sphere and cylinder replaced by a unit mesh scaled to the primitive's size, so its hull-mode
collision statuses must agree with the primitive robot's on random configurations (up to the
facets of the icosphere and the 48-sided cylinder, which are inside their primitives).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import coal
import numpy as np
import pytest

from pipeline.errors import ConfigError, PipelineError
from pipeline.inputs.robot import build_from_config, load_robot
from pipeline.robot import meshes
from pipeline.robot.gripper import convex_shape

from .helpers import ROOT, USER_GRIPPER, gripper_config, user_config
from .meshy import PKG, meshy_config, write_meshy


def _load(cfg):
    return load_robot(cfg, gripper_config(USER_GRIPPER))


@pytest.fixture(scope="module")
def meshy_urdf(tmp_path_factory):
    return write_meshy(tmp_path_factory.mktemp("meshy"))


def test_hull_mode_agrees_with_the_primitives(meshy_urdf):
    prim, mesh = _load(user_config()), _load(meshy_config(meshy_urdf))
    kinds = {type(g.geometry).__name__ for g in mesh.model.geom.geometryObjects}
    assert kinds == {"Convex", "Capsule"}
    lo, hi = prim.model.model.lowerPositionLimit, prim.model.model.upperPositionLimit
    Q = np.random.default_rng(1).uniform(lo, hi, (3000, prim.nq))
    a, b = prim.check(Q), mesh.check(Q)
    assert (a == b).mean() > 0.995
    assert (a == "ok").sum() > 500 and (a != "ok").sum() > 500  # both outcomes tested


def test_scale_is_honoured(meshy_urdf):
    robot = _load(meshy_config(meshy_urdf))
    base = robot.model.geom.geometryObjects[robot.model.geom.getGeometryId("base_0")].geometry
    base.computeLocalAABB()
    np.testing.assert_allclose(base.aabb_local.max_ - base.aabb_local.min_, [0.2, 0.2, 0.6])
    head = robot.model.geom.geometryObjects[robot.model.geom.getGeometryId("head_0")].geometry
    head.computeLocalAABB()  # the simplified hull's box, grown by its sphere radius
    size = np.ptp([head.aabb_local.min_, head.aabb_local.max_], axis=0)
    assert size - 2 * head.getSweptSphereRadius() == pytest.approx([0.16] * 3, abs=2e-3)


def test_mirroring_scale_mirrors_the_hull():
    v = np.random.default_rng(0).uniform([0, 0, 0], [1, 2, 3], (40, 3))
    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(0, 0)
    bvh.addVertices(v * [1, -1, 1])
    bvh.endModel()
    hv, _ = meshes.hull(np.asarray(bvh.vertices()))
    assert hv[:, 1].max() <= 1e-12 and hv[:, 1].min() < -1.0


@pytest.mark.parametrize("mode,kind", [("bvh", coal.BVHModelOBBRSS), ("coacd", coal.Convex)])
def test_other_modes(meshy_urdf, mode, kind, tmp_path, monkeypatch):
    monkeypatch.setattr(meshes, "DISK_CACHE", tmp_path / "cache")
    robot = _load(meshy_config(meshy_urdf, mode))
    shapes = [g.geometry for g in robot.model.geom.geometryObjects if g.meshPath.endswith(".stl")]
    assert shapes and all(isinstance(s, kind) for s in shapes)
    status = robot.check(robot.q_home[None])
    assert status[0] == "ok"
    if mode == "coacd":
        assert list((tmp_path / "cache").glob("*.npz"))  # decomposed once, then from disk


def test_unknown_mode_lists_the_valid_ones(meshy_urdf):
    with pytest.raises(ConfigError, match="valid modes are: hull, coacd, bvh"):
        _load(meshy_config(meshy_urdf, "convex"))


def test_package_dirs_from_the_config(tmp_path, monkeypatch):
    """The URDF apart from its package: found through robot.package_dirs (relative to the
    project root, here the working directory)."""
    urdf = write_meshy(tmp_path / "pkgs")
    moved = tmp_path / "elsewhere" / "meshy.urdf"
    moved.parent.mkdir()
    moved.write_text(urdf.read_text().replace("../meshes/", f"{PKG}/"))
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as err:
        build_from_config(_plain(meshy_config(moved)), _plain(gripper_config(USER_GRIPPER)))
    monkeypatch.chdir(ROOT)
    msg = str(err.value)
    assert "\n" not in msg and "link 'base'" in msg and "base.dae" in msg
    assert "robot.package_dirs" in msg
    monkeypatch.chdir(tmp_path)
    robot = build_from_config(
        _plain(meshy_config(moved, package_dirs=["pkgs"])), _plain(gripper_config(USER_GRIPPER))
    )
    assert robot.check(robot.q_home[None])[0] == "ok"
    assert (tmp_path / "pkgs").resolve() in robot.package_dirs


def test_a_missing_mesh_is_one_line_naming_link_path_and_fix(tmp_path):
    urdf = write_meshy(tmp_path, missing="sphere.stl")
    with pytest.raises(ConfigError) as err:
        _load(meshy_config(urdf))
    msg = str(err.value)
    assert err.value.exit_code == 2
    assert "\n" not in msg
    assert "link 'head'" in msg and "meshy_description/meshes/sphere.stl" in msg
    assert "robot.package_dirs" in msg


def test_primitive_urdfs_pass_through_unchanged():
    """The shipped robots use primitives: the text given to pinocchio is the file itself."""
    for name in ("nextage", "hrp2kai", "hrp5p"):
        text = (ROOT / f"data/raw/robots/{name}/{name}.urdf").read_text()
        root = ET.fromstring(text)
        assert meshes.collision_meshes(root) == []
        assert meshes.with_resolved_meshes(text, root, ROOT, (), name) is text


def test_installed_description_packages_are_searched():
    pytest.importorskip("cmeel")
    dirs = meshes.installed_share_dirs()
    try:
        import importlib.metadata

        importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        assert dirs == []
        return
    assert any((d / "example-robot-data").is_dir() for d in dirs)
    found, _ = meshes.resolve(
        "package://example-robot-data/robots/talos_data/meshes/arm/arm_1_collision.STL",
        ROOT,
        tuple(dirs),
    )
    assert found is not None and found.is_file()


def test_broken_mesh_file_is_one_line(tmp_path):
    urdf = write_meshy(tmp_path)
    (urdf.parent.parent / "meshes" / "sphere.stl").write_bytes(b"not a mesh")
    with pytest.raises(PipelineError) as err:
        _load(meshy_config(urdf))
    assert "\n" not in str(err.value)


def _plain(cfg):
    from dataclasses import asdict

    return asdict(cfg)


# ------------------------------------------------------------------ simplified hulls (hull mode)
# Oracle: support functions. For convex sets A, B: A contains B iff h_A(d) >= h_B(d) for every
# unit d, and their Hausdorff distance is max_d |h_A(d) - h_B(d)|; a polytope swept by a sphere
# of radius r has h(d) = max_i v_i . d + r.
TALOS_MESH = "package://example-robot-data/robots/talos_data/meshes/arm/arm_3_collision.STL"


def _lumpy(seed: int) -> np.ndarray:
    """(600, 3) metres: points near an ellipsoid's surface (semi-axes 0.3, 0.15, 0.1 m)."""
    g = np.random.default_rng(seed)
    d = g.normal(size=(600, 3))
    return (
        d
        / np.linalg.norm(d, axis=1, keepdims=True)
        * [0.3, 0.15, 0.1]
        * g.uniform(0.995, 1, (600, 1))
    )


def _clouds():
    out = [pytest.param(_lumpy(s), id=f"lumpy{s}") for s in range(3)]
    found, _ = meshes.resolve(TALOS_MESH, ROOT, tuple(meshes.installed_share_dirs()))
    if found is not None:
        import trimesh

        out.append(pytest.param(np.asarray(trimesh.load(found).vertices), id="talos_arm_3"))
    return out


def _directions(n: int = 20000) -> np.ndarray:
    d = np.random.default_rng(7).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


@pytest.mark.parametrize("points", _clouds())
def test_simplified_hull_contains_the_hull_and_stays_within_the_tolerance(points):
    tol = meshes.HULL_TOLERANCE_M
    hv, _ = meshes.hull(points)
    sv, sf, r = meshes.simplified_hull(points, tol)
    assert len(sv) < 0.75 * len(hv) and 0 < r <= tol
    d = _directions()
    exact, inner = (hv @ d.T).max(axis=0), (sv @ d.T).max(axis=0)
    assert (inner <= exact + 1e-12).all()  # the polytope is inside the exact hull
    assert (inner + r >= exact - 1e-9).all()  # swept by r it contains it
    assert (inner + r - exact).max() <= tol  # the over-approximation bound
    # every exact-hull vertex is inside or on the swept polytope, by coal's own distance
    shape = convex_shape(sv, sf)
    point = coal.Sphere(1e-12)
    for v in hv:
        res = coal.DistanceResult()
        tf = coal.Transform3s(np.eye(3), v)
        assert (
            coal.distance(shape, coal.Transform3s(), point, tf, coal.DistanceRequest(), res)
            <= r + 1e-9
        )


def test_small_hulls_and_zero_tolerance_stay_exact():
    points = _lumpy(0)
    hv, hf = meshes.hull(points)
    for tol, pts in ((0.0, points), (meshes.HULL_TOLERANCE_M, hv[: meshes.HULL_KEEP_VERTICES])):
        sv, sf, r = meshes.simplified_hull(pts, tol)
        assert r == 0.0 and len(sv) == len(meshes.hull(pts)[0])


@pytest.mark.parametrize("points", _clouds())
def test_simplified_hull_is_never_free_where_the_hull_collides(points):
    hv, hf = meshes.hull(points)
    sv, sf, r = meshes.simplified_hull(points, meshes.HULL_TOLERANCE_M)
    exact, simple = convex_shape(hv, hf), convex_shape(sv, sf)
    simple.setSweptSphereRadius(r + meshes.HULL_RADIUS_PAD_M)
    other, _ = meshes.hull(_lumpy(9) * 0.3)
    obstacles = [
        coal.Box(0.05, 0.2, 0.02),
        convex_shape(*meshes.hull(other)),
        coal.Capsule(0.01, 0.1),
    ]
    g = np.random.default_rng(3)
    size = np.ptp(hv, axis=0)
    hits = {"both": 0, "simple_only": 0, "free": 0}
    for k in range(3000):
        rot = coal.Quaternion(*(g.normal(size=4) / 2)).normalized().matrix()
        tf = coal.Transform3s(rot, hv.mean(0) + g.uniform(-0.7, 0.7, 3) * size)
        a = coal.collide(
            exact,
            coal.Transform3s(),
            obstacles[k % 3],
            tf,
            coal.CollisionRequest(),
            coal.CollisionResult(),
        )
        b = coal.collide(
            simple,
            coal.Transform3s(),
            obstacles[k % 3],
            tf,
            coal.CollisionRequest(),
            coal.CollisionResult(),
        )
        assert b or not a, f"pose {k}: the exact hull collides, the simplified one is free"
        hits["both" if a else "simple_only" if b else "free"] += 1
    assert hits["both"] > 300 and hits["free"] > 300  # both outcomes tested
    assert hits["simple_only"] < 0.05 * hits["both"]  # only in the thin shell of <= 2 mm
