"""The mesh stage: the five objects, cleanup steps, bad input and byte-identical reruns."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from pipeline import io
from pipeline.errors import InputError
from pipeline.geometry import mesh as gm
from pipeline.geometry.objects import OBJECT_BUILDERS, build_object
from pipeline.stages import mesh
from pipeline.tools import make_objects
from tests.conftest import ROOT, run_cli


@pytest.mark.parametrize("name", sorted(OBJECT_BUILDERS))
def test_committed_stl_matches_generator(name):
    assert (ROOT / "data/raw/objects" / f"{name}.stl").read_bytes() == make_objects.compute(name)


@pytest.mark.parametrize("name", sorted(OBJECT_BUILDERS))
def test_objects_watertight_and_volume_exact(name, tmp_config):
    cfg = tmp_config([f"object={name}"])
    raw = io.load_mesh_file(ROOT / cfg.object.path)
    result = mesh.compute(raw, cfg.object, cfg.mesh, cfg.seed, cfg.object.path)
    row = result.objects.row(0, named=True)
    exact_m3 = build_object(name).volume_mm3 * 1e-9
    assert row["watertight"] and not row["repaired"]
    assert row["volume_m3"] == pytest.approx(exact_m3, rel=0.02)
    assert 4 <= row["n_parts"] <= 40
    # within the overfill bound at the configured threshold: the shipped parts are coacd's own
    found = result.decomposition
    assert found.within_bound and found.tries == 1 and found.threshold == cfg.mesh.coacd_threshold
    assert 0 < found.hull_error_m <= cfg.mesh.coacd_max_hull_error_m
    assert row["mass_kg"] == pytest.approx(row["volume_m3"] * cfg.object.density_kg_m3)
    # every convex part lies inside the object's bounding box (metres, not mm)
    lo, hi = result.mesh.bounds
    for verts in result.parts["vertices"].to_list():
        v = np.asarray(verts)
        assert np.all(v >= lo - 1e-3) and np.all(v <= hi + 1e-3)


def test_box_mass_properties_analytic():
    box = trimesh.creation.box(extents=[0.1, 0.2, 0.3])
    props = gm.mass_properties(box, density_kg_m3=1000.0)
    m = 0.1 * 0.2 * 0.3 * 1000.0
    assert props.mass_kg == pytest.approx(m)
    np.testing.assert_allclose(props.com_m, 0.0, atol=1e-12)
    expected = m / 12 * np.diag([0.2**2 + 0.3**2, 0.1**2 + 0.3**2, 0.1**2 + 0.2**2])
    np.testing.assert_allclose(props.inertia, expected, rtol=1e-9, atol=1e-12)


def test_clean_drops_slivers_duplicates_and_degenerates():
    body = trimesh.creation.box(extents=[0.1, 0.1, 0.1])
    sliver = trimesh.creation.box(extents=[0.001, 0.001, 0.001])
    sliver.apply_translation([0.5, 0, 0])
    both = trimesh.util.concatenate([body, sliver])
    faces = np.vstack([both.faces, both.faces[:3], [[0, 0, 1]]])  # duplicates + degenerate
    dirty = trimesh.Trimesh(both.vertices, faces, process=False)
    cleaned, report = gm.clean(dirty, sliver_fraction=0.01)
    assert report.n_bodies_dropped == 1
    assert len(cleaned.faces) == 12 and cleaned.is_watertight
    assert cleaned.volume == pytest.approx(1e-3)


def test_flipped_winding_fixed():
    box = trimesh.creation.box(extents=[0.1, 0.1, 0.1])
    flipped = trimesh.Trimesh(box.vertices, box.faces[:, ::-1], process=False)
    cleaned, _ = gm.clean(flipped, 0.01)
    assert cleaned.volume == pytest.approx(1e-3)


def test_open_mesh_repaired():
    box = trimesh.creation.box(extents=[0.1, 0.1, 0.1])
    holed = trimesh.Trimesh(box.vertices, box.faces[2:], process=False)
    cleaned, report = gm.clean(holed, 0.01)
    repaired = gm.repair(cleaned, report)
    assert report.repaired and report.watertight and repaired.is_watertight
    assert gm.mass_properties(repaired, 1000.0).volume_m3 == pytest.approx(1e-3)


def _bad_input(tmp_path, writer, units="mm"):
    path = tmp_path / "bad.stl"
    writer(path)
    out = tmp_path / "processed" / "mesh" / "bad"
    out.mkdir(parents=True)
    (out / "objects.parquet").write_bytes(b"earlier output")
    r = run_cli(
        "stage=mesh",
        "object=custom",
        f"object.path={path}",
        "object.name=bad",
        f"object.units={units}",
        tmp_path=tmp_path,
    )
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and str(path) in lines[0], r.stderr
    assert (out / "objects.parquet").read_bytes() == b"earlier output"
    assert sorted(p.name for p in out.iterdir()) == ["objects.parquet"]
    return lines[0]


def test_missing_file(tmp_path):
    line = _bad_input(tmp_path, lambda p: None)
    assert "not found" in line


def test_empty_file(tmp_path):
    assert "empty" in _bad_input(tmp_path, lambda p: p.write_bytes(b""))


def test_text_file_named_stl(tmp_path):
    line = _bad_input(tmp_path, lambda p: p.write_text("this is not a mesh\n" * 20))
    assert "mesh" in line


def test_flat_mesh(tmp_path):
    def write(p):
        plane = trimesh.creation.box(extents=[50, 50, 1e-9])
        p.write_bytes(trimesh.exchange.stl.export_stl(plane))

    assert "flat" in _bad_input(tmp_path, write) or "no volume" in _bad_input(tmp_path, write)


def test_mesh_1000x_too_large(tmp_path):
    def write(p):
        p.write_bytes((ROOT / "data/raw/objects/ttube.stl").read_bytes())

    line = _bad_input(tmp_path, write, units="m")
    assert "90 m across" in line and "units" in line


def test_flat_mesh_pure_error():
    plane = trimesh.creation.box(extents=[0.05, 0.05, 1e-9])
    with pytest.raises(InputError, match="flat"):
        gm.mass_properties(plane, 1000.0)


def test_stage_cli_writes_outputs_byte_identical(tmp_path):
    r = run_cli("stage=mesh", "object=ttube", tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "processed" / "mesh" / "ttube"
    names = sorted(p.name for p in out.iterdir())
    assert names == ["convex_parts.parquet", "mesh.stl", "objects.parquet"]
    first = {n: (out / n).read_bytes() for n in names}
    assert (tmp_path / "reports" / "timings" / "mesh" / "ttube.json").exists()
    r = run_cli("stage=mesh", "object=ttube", tmp_path=tmp_path)
    assert r.returncode == 0
    assert {n: (out / n).read_bytes() for n in names} == first
    row = io.read_table(out / "objects.parquet", "objects").row(0, named=True)
    assert row["watertight"] and row["name"] == "ttube"
    assert trimesh.load(out / "mesh.stl").is_watertight


def test_a_command_line_object_is_recorded_by_name(tmp_path, tmp_config):
    """stage=mesh object=custom object.name=part records conf/object/part.yaml (issue 17 §6)
    and never overwrites an object config it did not write."""
    from omegaconf import OmegaConf

    cfg = tmp_config(
        ["object=custom", "object.path=data/raw/objects/ttube.stl", "object.name=part"]
    )
    conf = tmp_path / "conf"
    path = mesh.record_object(cfg.object, conf)
    assert path == conf / "object" / "part.yaml"
    back = OmegaConf.load(path)
    assert (back.name, back.path, back.units) == ("part", "data/raw/objects/ttube.stl", "mm")
    cfg.object.units = "m"
    assert mesh.record_object(cfg.object, conf) == path and OmegaConf.load(path).units == "m"
    path.write_text("name: part\npath: mine.stl\n")  # the user's own file now
    assert mesh.record_object(cfg.object, conf) is None
    assert path.read_text() == "name: part\npath: mine.stl\n"


def test_custom_object_without_path_is_one_line(tmp_path):
    r = run_cli("stage=grasps", "object=custom", "gripper=robotiq85", tmp_path=tmp_path)
    assert r.returncode == 2
    err = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(err) == 1 and err[0].startswith("error: missing value for 'object.path'"), r.stderr
