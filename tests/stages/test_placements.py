"""Stable placements: analytic oracles, properties (hypothesis), the stage's table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from pipeline import io
from pipeline.errors import ConfigError
from pipeline.geometry.placements import boundary_distance, plan_placements
from pipeline.stages import placements as stage
from tests.conftest import section


def test_box_has_six_placements() -> None:
    a, b, c = 0.04, 0.06, 0.10
    box = trimesh.creation.box((a, b, c))
    ps = plan_placements(box, box.center_mass)
    assert len(ps) == 6
    # resting on the face of sides (p, q), the COM is r/2 high, min(p, q)/2 from the boundary
    expect = sorted([min(a, b) / c] * 2 + [min(a, c) / b] * 2 + [min(b, c) / a] * 2, reverse=True)
    np.testing.assert_allclose(ps.stability, expect)
    np.testing.assert_allclose(
        sorted(ps.com_height_m), sorted([a / 2, a / 2, b / 2, b / 2, c / 2, c / 2])
    )


def jittered_box(extents=(0.04, 0.06, 0.08), jitter_m=2e-6, seed=0) -> trimesh.Trimesh:
    """A box meshed finely, every vertex moved 2 µm in a random direction: not planar at the µm
    level, as scanned or exported meshes are."""
    box = trimesh.creation.box(extents).subdivide().subdivide().subdivide()
    rng = np.random.default_rng(seed)
    d = rng.normal(size=box.vertices.shape)
    d *= jitter_m / np.linalg.norm(d, axis=1, keepdims=True)
    return trimesh.Trimesh(box.vertices + d, box.faces)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_jittered_box_still_has_exactly_six_placements(seed) -> None:
    box = jittered_box(seed=seed)
    ps = plan_placements(box, box.center_mass)
    assert len(ps) == 6
    axes = np.abs(ps.normal).argmax(axis=1)
    assert sorted(axes.tolist()) == [0, 0, 1, 1, 2, 2]
    np.testing.assert_allclose(np.abs(ps.normal).max(axis=1), 1.0, atol=1e-4)


def test_chamfered_box_keeps_its_big_faces() -> None:
    """A 10 mm chamfer on one long edge adds a small slanted facet; the six big faces (the two
    cut ones smaller) still rest the box, and so may the chamfer only if stable."""
    a, b, c, k = 0.04, 0.06, 0.08, 0.01
    corners = np.array([[x, y, z] for x in (0, a) for y in (0, b) for z in (0, c)])
    cut = [p for p in corners if not (p[0] == a and p[1] == b)]
    cut += [[a - k, b, 0.0], [a, b - k, 0.0], [a - k, b, c], [a, b - k, c]]
    mesh = trimesh.convex.convex_hull(np.array(cut))
    ps = plan_placements(mesh, mesh.center_mass)
    big = {tuple(np.round(n).astype(int)) for n in ps.normal if np.abs(n).max() > 0.999}
    assert big == {(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)}


def test_icosahedron_has_twenty_placements() -> None:
    ico = trimesh.creation.icosahedron()
    ps = plan_placements(ico, np.zeros(3))
    assert len(ps) == 20
    np.testing.assert_allclose(ps.stability, ps.stability[0])  # all faces alike


def test_threshold_drops_tippy_placements() -> None:
    stick = trimesh.creation.box((0.01, 0.012, 0.2))  # standing on end: 0.01 / 0.2 = 0.05 < 0.1
    ps = plan_placements(stick, stick.center_mass, threshold=0.1)
    assert len(ps) == 4
    assert len(plan_placements(stick, stick.center_mass, threshold=0.04)) == 6


@pytest.mark.parametrize("extents, merged", [((1, 1, 1), 1), ((1, 1, 2), 2), ((1, 2, 3), 3)])
def test_merge_symmetric(extents, merged: int) -> None:
    box = trimesh.creation.box(np.array(extents) * 0.05)
    assert len(plan_placements(box, box.center_mass)) == 6  # kept by default, as in the paper
    assert len(plan_placements(box, box.center_mass, merge_symmetric=True)) == merged


def random_convex(seed: int) -> trimesh.Trimesh:
    pts = np.random.default_rng(seed).normal(size=(30, 3)) * [0.03, 0.02, 0.04]
    return trimesh.convex.convex_hull(pts)


def check_placements(mesh: trimesh.Trimesh, com: np.ndarray, ps) -> None:
    """Resting on z = 0, COM above the origin, inside the polygon with the stated stability."""
    assert np.all(np.diff(ps.stability) <= 0)  # most stable first
    for table_T_obj, poly, s, h in zip(
        ps.table_T_obj, ps.support_polygon, ps.stability, ps.com_height_m, strict=True
    ):
        R = table_T_obj[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)
        assert np.isclose(np.linalg.det(R), 1.0)
        verts = mesh.vertices @ R.T + table_T_obj[:3, 3]
        assert verts[:, 2].min() == pytest.approx(0.0, abs=1e-9)
        table_com = R @ com + table_T_obj[:3, 3]
        np.testing.assert_allclose(table_com, [0.0, 0.0, h], atol=1e-9)
        margin = boundary_distance(poly, np.zeros(2))
        assert margin > 0 and np.isclose(margin / h, s) and s >= 0.1
        # the polygon is the set of lowest vertices
        # a facet's triangles agree within 0.5 deg (hull_facets): its vertices lie that close
        tol = float(np.max(mesh.extents)) * np.sin(np.radians(0.5)) + 1e-12
        on_table = verts[verts[:, 2] <= tol, :2]
        for p in poly:
            assert np.min(np.linalg.norm(on_table - p, axis=1)) < 1e-9


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 100_000))
def test_com_projects_inside_polygon(seed: int) -> None:
    mesh = random_convex(seed)
    com = mesh.center_mass
    check_placements(mesh, com, plan_placements(mesh, com))


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 100_000), st.integers(0, 100_000))
def test_invariant_under_rigid_motion(shape_seed: int, motion_seed: int) -> None:
    mesh = random_convex(shape_seed)
    moved_T_obj = np.eye(4)
    moved_T_obj[:3, :3] = Rotation.random(random_state=motion_seed).as_matrix()
    moved_T_obj[:3, 3] = np.random.default_rng(motion_seed).uniform(-1, 1, 3)
    moved = mesh.copy()
    moved.apply_transform(moved_T_obj)
    ps1 = plan_placements(mesh, mesh.center_mass)
    ps2 = plan_placements(moved, moved.center_mass)
    assert len(ps1) == len(ps2)
    np.testing.assert_allclose(ps1.stability, ps2.stability, atol=1e-9)
    np.testing.assert_allclose(ps1.com_height_m, ps2.com_height_m, atol=1e-9)
    check_placements(moved, moved.center_mass, ps2)


def test_stage_table_roundtrip(tmp_path: Path) -> None:
    box = trimesh.creation.box((0.04, 0.06, 0.10))
    result = stage.compute(box, box.center_mass, section("placements"), "box")
    path = io.write_table(result.table, "placements", tmp_path / "p.parquet", result.metadata)
    df = io.read_table(path, "placements")
    assert df["placement_id"].to_list() == list(range(6))
    assert np.all(np.diff(df["stability"].to_numpy()) <= 0)
    assert len(df["support_polygon"][0]) == 4
    assert io.read_metadata(path, "placements")["stability_threshold"] == 0.1


def test_stage_rejects_negative_threshold() -> None:
    box = trimesh.creation.box((0.04, 0.06, 0.10))
    with pytest.raises(ConfigError, match="stability_threshold"):
        stage.compute(box, box.center_mass, section("placements", stability_threshold=-1.0))
