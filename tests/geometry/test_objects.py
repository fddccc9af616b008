"""Tests for the parametric CSG objects in pipeline.geometry.objects (units: mm)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.geometry.objects import (
    OBJECT_BUILDERS,
    TARGET_EXTENTS_MM,
    TTUBE_ARM_LENGTH,
    TTUBE_OUTER_D,
    GeneratedObject,
    build_object,
    to_trimesh,
)

NAMES = sorted(OBJECT_BUILDERS)
MAX_FACES = 6000  # keeps each binary STL below ~300 kB


@pytest.fixture(scope="module")
def objects() -> dict[str, GeneratedObject]:
    """All objects built once for the module."""
    return {name: build_object(name) for name in NAMES}


def test_builder_names_match_targets() -> None:
    assert set(OBJECT_BUILDERS) == set(TARGET_EXTENTS_MM)
    assert set(NAMES) == {"ttube", "drill", "workpiece", "connector", "planerear"}


@pytest.mark.parametrize("name", NAMES)
def test_arrays_and_mesh_validity(objects: dict[str, GeneratedObject], name: str) -> None:
    obj = objects[name]
    assert obj.name == name
    assert obj.vertices.dtype == np.float64 and obj.vertices.shape[1] == 3
    assert obj.faces.dtype == np.int64 and obj.faces.shape[1] == 3
    assert 0 < len(obj.faces) <= MAX_FACES
    assert obj.faces.min() == 0 and obj.faces.max() == len(obj.vertices) - 1
    mesh = to_trimesh(obj)
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.body_count == 1
    assert np.all(mesh.area_faces > 1e-9), "degenerate triangles"
    assert obj.volume_mm3 > 0.0
    assert mesh.volume == pytest.approx(obj.volume_mm3, rel=1e-3)
    # Euler characteristic of a closed orientable surface is 2 - 2 * genus
    assert mesh.euler_number == 2 - 2 * obj.genus


@pytest.mark.parametrize("name", NAMES)
def test_extents_match_targets(objects: dict[str, GeneratedObject], name: str) -> None:
    extents = to_trimesh(objects[name]).extents
    np.testing.assert_allclose(extents, TARGET_EXTENTS_MM[name], rtol=0.03)
    assert objects[name].vertices[:, 2].min() == pytest.approx(0.0, abs=1e-9)


def test_expected_genus(objects: dict[str, GeneratedObject]) -> None:
    # ttube: three open ends; workpiece: two holes; planerear: four holes
    expected = {"ttube": 2, "drill": 0, "workpiece": 2, "connector": 0, "planerear": 4}
    assert {name: obj.genus for name, obj in objects.items()} == expected


def test_ttube_bores_are_open(objects: dict[str, GeneratedObject]) -> None:
    mesh = to_trimesh(objects["ttube"])
    axis_z = TTUBE_OUTER_D / 2.0
    near_end = TTUBE_ARM_LENGTH - 1.0
    on_axis = np.array(
        [
            [0.0, near_end, axis_z],  # run, +y arm
            [0.0, -near_end, axis_z],  # run, -y arm
            [0.0, 0.0, axis_z],  # junction
            [0.0, 0.0, axis_z + near_end],  # branch, near its open top
        ]
    )
    assert not mesh.contains(on_axis).any()
    in_wall = np.array([[0.0, near_end, axis_z + 14.0], [14.0, 0.0, axis_z + near_end]])
    assert mesh.contains(in_wall).all()
    # a ray along the run axis passes straight through without hitting the solid
    hits = mesh.ray.intersects_any([[0.0, -100.0, axis_z]], [[0.0, 1.0, 0.0]])
    assert not hits.any()


def test_deterministic() -> None:
    for name in NAMES:
        first, second = build_object(name), build_object(name)
        np.testing.assert_array_equal(first.vertices, second.vertices)
        np.testing.assert_array_equal(first.faces, second.faces)
        assert first.volume_mm3 == second.volume_mm3


def test_unknown_name_lists_valid_names() -> None:
    with pytest.raises(KeyError) as info:
        build_object("teapot")
    message = str(info.value)
    assert "teapot" in message
    for name in NAMES:
        assert name in message
