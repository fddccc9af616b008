"""How far convex parts overfill an object (``hull_error``), and the mesh stage's refinement of
a decomposition that overfills more than ``mesh.coacd_max_hull_error_m``."""

from __future__ import annotations

import logging

import numpy as np
import pytest
import trimesh

from pipeline import io
from pipeline.geometry import mesh as gm
from pipeline.stages import mesh
from tests.conftest import ROOT

TOOL_STL = ROOT / "tests/data/objects/tool_drill.stl"


def tool_drill_mm() -> trimesh.Trimesh:
    """A pistol-grip drill as authors export one: five overlapping closed bodies (barrel, chuck,
    slanted handle, battery, trigger), not fused into one solid; mm."""
    x_axis = trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0])
    barrel = trimesh.creation.cylinder(radius=28, height=180, sections=48, transform=x_axis)
    barrel.apply_translation([50, 0, 190])
    chuck = trimesh.creation.cylinder(radius=14, height=50, sections=48, transform=x_axis)
    chuck.apply_translation([160, 0, 190])
    handle = trimesh.creation.box([40, 34, 160])
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.radians(-15), [0, 1, 0]))
    handle.apply_translation([0, 0, 110])
    battery = trimesh.creation.box([110, 70, 50])
    battery.apply_translation([-5, 0, 25])
    trigger = trimesh.creation.box([12, 12, 30])
    trigger.apply_translation([32, 0, 155])
    return trimesh.util.concatenate([barrel, chuck, handle, battery, trigger])


def test_the_committed_tool_mesh_is_the_generators():
    assert TOOL_STL.read_bytes() == bytes(trimesh.exchange.stl.export_stl(tool_drill_mm()))


def _u_shape() -> tuple[trimesh.Trimesh, list[trimesh.Trimesh]]:
    """A U, 100 x 40 x 50 mm, with a notch 40 mm wide and 30 mm deep, and its three boxes (m)."""
    boxes = []
    for (x0, x1), (z0, z1) in (((0, 100), (0, 20)), ((0, 30), (20, 50)), ((70, 100), (20, 50))):
        b = trimesh.creation.box([(x1 - x0) / 1e3, 0.04, (z1 - z0) / 1e3])
        b.apply_translation([(x0 + x1) / 2e3, 0, (z0 + z1) / 2e3])
        boxes.append(b)
    u = trimesh.boolean.union(boxes, engine="manifold")
    return u, boxes


def _parts(meshes: list[trimesh.Trimesh]) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(np.asarray(m.vertices), np.asarray(m.faces)) for m in meshes]


def test_exact_parts_overfill_nothing_and_a_bridging_hull_by_the_notch():
    u, boxes = _u_shape()
    assert gm.hull_error(u, _parts(boxes)) < 1e-3
    # one hull over the U bridges the notch: its top face above the notch's centre is 20 mm
    # from the walls (half the 40 mm width; the floor is 30 mm down)
    error = gm.hull_error(u, _parts([u.convex_hull]))
    assert error == pytest.approx(0.020, abs=1e-3)


def test_overlapping_bodies_count_their_overlap_as_inside():
    a = trimesh.creation.box([0.1, 0.04, 0.04])
    b = trimesh.creation.box([0.04, 0.04, 0.1])  # crosses a: a ray parity test says "outside"
    authored = trimesh.util.concatenate([a, b])
    assert gm.hull_error(authored, _parts([a, b])) < 1e-3
    # the hull of the cross cuts each 30 x 30 mm corner on the diagonal, whose midpoint is
    # 15 mm from both arms
    error = gm.hull_error(authored, _parts([authored.convex_hull]))
    assert error == pytest.approx(0.015, abs=1e-3)


def test_hull_error_is_deterministic():
    u, _ = _u_shape()
    parts = _parts([u.convex_hull])
    assert gm.hull_error(u, parts, seed=3) == gm.hull_error(u, parts, seed=3)


def _tool(tmp_config, *overrides):
    cfg = tmp_config(
        ["object=custom", f"object.path={TOOL_STL}", "object.name=tool_drill", *overrides]
    )
    return cfg, io.load_mesh_file(TOOL_STL)


def test_a_tool_that_coacd_leaves_coarse_is_refined_within_the_bound(tmp_config):
    cfg, raw = _tool(tmp_config)
    assert cfg.mesh.coacd_threshold == 0.08 and cfg.mesh.coacd_max_hull_error_m == 0.006
    result = mesh.compute(raw, cfg.object, cfg.mesh, cfg.seed, str(TOOL_STL))
    found = result.decomposition
    # at the configured threshold coacd overfills this tool by ~9.6 mm (4 parts); one halving
    # gives ~5.7 mm (5 parts)
    assert found.within_bound and found.hull_error_m <= 0.006
    assert found.tries == 2 and found.threshold == pytest.approx(0.04)
    assert result.objects["n_parts"][0] == len(found.parts) >= 5
    unrefined = gm.convex_decomposition(result.mesh, gm.CoacdParams(threshold=0.08, seed=cfg.seed))
    assert gm.hull_error(result.mesh, unrefined, seed=cfg.seed) > 0.006


def test_a_bound_coacd_cannot_meet_is_a_warning_with_the_numbers(tmp_config, caplog):
    cfg, raw = _tool(tmp_config, "mesh.coacd_min_threshold=0.08")
    with caplog.at_level(logging.WARNING):
        result = mesh.compute(raw, cfg.object, cfg.mesh, cfg.seed, str(TOOL_STL))
    assert not result.decomposition.within_bound and result.decomposition.tries == 1
    (record,) = [r for r in caplog.records if "overfill" in r.getMessage()]
    message = record.getMessage()
    assert "tool_drill" in message and "mesh.coacd_min_threshold" in message
    assert f"{result.decomposition.hull_error_m * 1e3:.1f} mm" in message


def test_a_bound_that_is_not_one_is_a_config_error(tmp_config):
    from pipeline.errors import ConfigError

    u, _ = _u_shape()
    with pytest.raises(ConfigError, match="coacd_min_threshold"):
        gm.bounded_decomposition(u, gm.CoacdParams(threshold=0.08), 0.006, 0.2)
