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
        on_table = verts[verts[:, 2] < 1e-5, :2]  # facets are coplanar within a tolerance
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
