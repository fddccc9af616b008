"""Grasp planning: analytic oracles, properties (hypothesis), bad input, determinism."""

from __future__ import annotations

import logging
from pathlib import Path

import coal
import numpy as np
import pytest
import trimesh
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, cKDTree
from scipy.spatial.transform import Rotation

from pipeline import io
from pipeline.config import CONF_DIR, GripperConfig
from pipeline.errors import ConfigError
from pipeline.geometry.grasps import (
    GraspParams,
    closing_clear,
    force_closure,
    pad_fits,
    pad_points,
    plan_grasps,
)
from pipeline.robot.gripper import (
    Gripper,
    GripperObjectChecker,
    convex_shape,
    gripper_geometry,
    to_transform,
)
from pipeline.stages import grasps as stage
from tests.conftest import run_cli, section


def load_gripper(name: str = "robotiq85") -> Gripper:
    data = yaml.safe_load((CONF_DIR / "gripper" / f"{name}.yaml").read_text())
    return Gripper.from_config(GripperConfig(**data))


GRIPPER = load_gripper()


def hull_part(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    hull = ConvexHull(points)
    mesh = trimesh.Trimesh(points[hull.vertices], np.searchsorted(hull.vertices, hull.simplices))
    mesh.fix_normals()
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def tube(r_in: float = 0.013, r_out: float = 0.015, height: float = 0.06, sections: int = 24):
    """A tube (annulus) and its exact convex decomposition: one wedge per section."""
    mesh = trimesh.creation.annulus(r_min=r_in, r_max=r_out, height=height, sections=sections)
    parts = []
    for k in range(sections):
        t = 2 * np.pi * np.array([k, k + 1]) / sections
        ring = [(r * np.cos(a), r * np.sin(a)) for r in (r_in, r_out) for a in t]
        parts.append(
            hull_part(np.array([(x, y, z) for x, y in ring for z in (-height / 2, height / 2)]))
        )
    return mesh, parts


def convex_blob(seed: int) -> trimesh.Trimesh:
    """An irregular convex polyhedron about 5 cm across."""
    pts = np.random.default_rng(seed).normal(size=(14, 3)) * [0.02, 0.015, 0.025]
    return trimesh.convex.convex_hull(pts)


def plan(mesh, parts=None, mu=0.5, n=300, seed=0, rotations=8, gripper=GRIPPER):
    parts = parts if parts is not None else [(mesh.vertices, mesh.faces)]
    params = GraspParams(mu=mu, n_samples=n, n_rotations=rotations)
    return plan_grasps(mesh, parts, mesh.center_mass, gripper, params, np.random.default_rng(seed))


# --- analytic oracles ---------------------------------------------------------------------------
@given(
    st.floats(0.005, 0.04),
    st.floats(-0.05, 0.05),
    st.floats(-0.05, 0.05),
    st.floats(0.05, 1.5),
)
def test_pinch_across_parallel_faces(half: float, dy: float, dz: float, mu: float) -> None:
    """Faces x = ±half: FC iff the line's tilt atan(|d| / 2 half) from the normal < atan μ."""
    a, b = np.array([[half, 0.0, 0.0]]), np.array([[-half, dy, dz]])
    ok, margin = force_closure(a, b, np.array([[1.0, 0, 0]]), np.array([[-1.0, 0, 0]]), mu)
    tilt = np.arctan2(np.hypot(dy, dz), 2 * half)
    assert np.isclose(margin[0], np.arctan(mu) - tilt)
    if abs(tilt - np.arctan(mu)) > 1e-9:
        assert ok[0] == (tilt < np.arctan(mu))


def test_every_pinch_across_box_faces_is_force_closure() -> None:
    box = trimesh.creation.box((0.04, 0.06, 0.10))
    gs = plan(box, mu=0.3)
    assert gs.stats["n_pairs_in_stroke"] > 0
    assert gs.stats["n_force_closure"] == gs.stats["n_pairs_in_stroke"]
    assert len(gs) > 100
    np.testing.assert_allclose(gs.normal_a, -gs.normal_b, atol=1e-12)
    dist = np.linalg.norm(gs.contact_b - gs.contact_a, axis=1)
    assert np.all(np.isclose(dist, 0.04) | np.isclose(dist, 0.06))  # 0.10 exceeds the stroke
    np.testing.assert_allclose(gs.margin_rad, np.arctan(0.3), atol=1e-9)
    np.testing.assert_allclose(gs.jaw_width_m, dist + GRIPPER.clearance_m)


def thin_cone(half_angle_deg: float = 10.0, radius: float = 0.02) -> trimesh.Trimesh:
    height = radius / np.tan(np.radians(half_angle_deg))
    return trimesh.creation.cone(radius=radius, height=height, sections=64)


@pytest.mark.parametrize("cone_deg, friction_deg, expect", [(10.0, 8.0, False), (10.0, 14.0, True)])
def test_thin_cone(cone_deg: float, friction_deg: float, expect: bool) -> None:
    """No grasp when the cone's half-angle exceeds atan μ; grasps when it does not."""
    cone = thin_cone(cone_deg)
    gs = plan(cone, mu=float(np.tan(np.radians(friction_deg))), n=400)
    if not expect:
        assert gs.stats["n_force_closure"] == 0 and len(gs) == 0
    else:
        assert len(gs) > 0
        # the pinches are across the lateral surface, tilted by the cone angle at both ends
        assert np.all(
            np.arctan(np.tan(np.radians(friction_deg))) - gs.margin_rad < np.radians(cone_deg + 1)
        )


# --- properties ---------------------------------------------------------------------------------
def recheck(gs, mesh, parts, mu: float, gripper: Gripper = GRIPPER) -> None:
    """Independent checks of every stored grasp: frames, cones, stroke, pads, collisions."""
    u = gs.contact_b - gs.contact_a
    dist = np.linalg.norm(u, axis=1)
    u /= dist[:, None]
    R = gs.obj_T_grasp[:, :3, :3]
    np.testing.assert_allclose(
        R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-9
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-9)
    np.testing.assert_allclose(R[:, :, 1], u, atol=1e-9)  # y = closing axis, a -> b
    np.testing.assert_allclose(
        gs.obj_T_grasp[:, :3, 3], (gs.contact_a + gs.contact_b) / 2, atol=1e-12
    )
    half_angle = np.arctan(mu)
    for c_in, n_out in ((u, gs.normal_a), (-u, gs.normal_b)):
        cos = np.einsum("ij,ij->i", c_in, -n_out / np.linalg.norm(n_out, axis=1, keepdims=True))
        assert np.all(cos > np.cos(half_angle))
    assert np.all(gs.jaw_width_m >= dist) and np.all(gs.jaw_width_m <= gripper.stroke_max_m)
    assert np.all((gs.quality >= 0) & (gs.quality <= 1))
    _, on_surface, _ = trimesh.proximity.closest_point(
        mesh, np.vstack([gs.contact_a, gs.contact_b])
    )
    assert np.all(on_surface < 1e-7)
    convexes = [convex_shape(v, f) for v, f in parts]
    for obj_T_grasp, w in zip(gs.obj_T_grasp, gs.jaw_width_m, strict=True):
        opening = min(w + gripper.clearance_m, gripper.stroke_max_m)
        for shape, tcp_T_shape in gripper_geometry(gripper, opening):
            obj_T_shape = to_transform(obj_T_grasp @ tcp_T_shape)
            for part in convexes:
                res = coal.CollisionResult()
                coal.collide(
                    shape, obj_T_shape, part, coal.Transform3s(), coal.CollisionRequest(), res
                )
                assert not res.isCollision()


@settings(max_examples=4, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([0.2, 0.5, 1.0]))
def test_stored_grasps_pass_independent_recheck(seed: int, mu: float) -> None:
    mesh, parts = tube()
    gs = plan(mesh, parts, mu=mu, n=150, seed=seed)
    assert len(gs) > 0
    recheck(gs, mesh, parts, mu)


@settings(max_examples=4, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 3))
def test_invariant_under_rigid_motion(seed: int, shape_seed: int) -> None:
    mesh = convex_blob(shape_seed)
    obj2_T_obj = np.eye(4)
    obj2_T_obj[:3, :3] = Rotation.random(random_state=seed).as_matrix()
    obj2_T_obj[:3, 3] = np.random.default_rng(seed).uniform(-0.5, 0.5, 3)
    moved = mesh.copy()
    moved.apply_transform(obj2_T_obj)
    gs1, gs2 = plan(mesh, n=120, seed=seed), plan(moved, n=120, seed=seed)
    assert len(gs1) == len(gs2) > 0
    np.testing.assert_allclose(gs1.quality, gs2.quality, atol=1e-9)
    np.testing.assert_allclose(obj2_T_obj @ gs1.obj_T_grasp, gs2.obj_T_grasp, atol=1e-7)
    R = obj2_T_obj[:3, :3]
    np.testing.assert_allclose(gs1.normal_a @ R.T, gs2.normal_a, atol=1e-9)
    np.testing.assert_allclose(gs1.jaw_width_m, gs2.jaw_width_m, atol=1e-9)


def _pad_fits_per_contact(points, contacts, normals, radius_m, tol_m):  # noqa: ANN001, ANN202
    """The loop pad_fits replaced: a KD-tree ball per contact, then numpy on its points."""
    tree, ok = cKDTree(points), np.ones(len(contacts), dtype=bool)
    for i, idx in enumerate(tree.query_ball_point(contacts, np.hypot(radius_m, 4 * radius_m))):
        if idx:
            rel = points[idx] - contacts[i]
            height = rel @ normals[i]
            lateral = np.linalg.norm(rel - height[:, None] * normals[i], axis=1)
            ok[i] = not np.any((lateral < radius_m) & (height > tol_m))
    return ok


def test_pad_fits_a_flat_face_not_a_step() -> None:
    """Two boxes make a 5 mm step: contacts on the lower face far from the step fit, those
    whose pad disc reaches the raised face do not."""
    low = trimesh.creation.box([0.10, 0.10, 0.02])
    high = trimesh.creation.box([0.05, 0.10, 0.025])
    high.apply_translation([0.025, 0.0, 0.0025])  # its top 5 mm above the low top, x > 0
    mesh = trimesh.util.concatenate([low, high])
    points = pad_points(mesh, 0.002, np.random.default_rng(0))
    contacts = np.array([[-0.04, 0.0, 0.01], [-0.012, 0.0, 0.01], [-0.003, 0.0, 0.01]])
    up = np.tile([0.0, 0.0, 1.0], (3, 1))
    assert pad_fits(points, contacts, up, 0.01, 0.001).tolist() == [True, True, False]


@pytest.mark.parametrize("name", ["ttube", "drill"])
def test_pad_fits_equals_the_loop_it_replaced(name: str) -> None:
    """On real objects (the tube's bore, the drill's curves) and contacts sampled on them,
    the one-pass kernel gives the per-contact loop's answer, contact by contact."""
    mesh = trimesh.load(Path(__file__).parents[2] / "data/raw/objects" / f"{name}.stl")
    mesh.apply_scale(0.001)  # the STLs are in mm (conf/object/<name>.yaml)
    gen = np.random.default_rng(3)
    points = pad_points(mesh, 0.002, gen)
    contacts, face = trimesh.sample.sample_surface(mesh, 400, seed=4)
    normals = mesh.face_normals[face]
    for radius, tol in ((0.01, 0.001), (0.004, 0.0005)):
        got = pad_fits(points, contacts, normals, radius, tol)
        assert 0 < got.sum() < len(got)  # both answers occur
        assert np.array_equal(got, _pad_fits_per_contact(points, contacts, normals, radius, tol))


def test_near_duplicates_are_suppressed() -> None:
    gs = plan(trimesh.creation.box((0.04, 0.05, 0.06)), n=400)
    pos = gs.obj_T_grasp[:, :3, 3]
    z, y = gs.obj_T_grasp[:, :3, 2], gs.obj_T_grasp[:, :3, 1]
    close = np.linalg.norm(pos[:, None] - pos[None], axis=2) < 0.005
    same = (z @ z.T > np.cos(np.radians(15))) & (np.abs(y @ y.T) > np.cos(np.radians(15)))
    np.fill_diagonal(close, False)
    assert not np.any(close & same)


def test_closing_sweep_hits_a_part_between_the_open_and_the_closed_fingers() -> None:
    """Fingers 1 mm thick close from 24 to 20 mm (2 mm per side): a 0.5 mm plate 11.25-11.75 mm
    off the closing axis clears both end widths but not the way between, which the sweep finds
    with a fine step; one step (the closed width only) misses it, as the open-width check does.
    A part that the closed fingers touch (what the grasps of the paper's objects hit) is found at
    any step."""
    data = yaml.safe_load((CONF_DIR / "gripper" / "robotiq85.yaml").read_text())
    g = Gripper.from_config(
        GripperConfig(**{**data, "pad_thickness_m": 0.0005, "finger_thickness_m": 0.0005})
    )
    xs, ys = (-0.004, 0.004), (0.01125, 0.01175)  # level with the pads (centred on the TCP)
    corners = np.array([[x, y, z] for x in xs for y in ys for z in xs])
    checker = GripperObjectChecker(g, [hull_part(corners)])
    tcp = np.eye(4)[None]
    open_m, jaw_m = np.array([0.024]), np.array([0.020])
    assert not checker.collides(tcp, open_m)[0] and not checker.collides(tcp, jaw_m)[0]
    assert checker.collides(tcp, np.array([0.0225]))[0]  # the pad's back face sits at 11.75 mm
    assert not closing_clear(checker, tcp, open_m, jaw_m, 0.0005)[0]
    assert closing_clear(checker, tcp, open_m, jaw_m, 0.004)[0]
    away = tcp.copy()
    away[0, 0, 3] = 0.05  # the same sweep beside the plate
    assert closing_clear(checker, away, open_m, jaw_m, 0.0005)[0]
    # the common case: a part the closed fingers touch (10.25-10.75 mm), found at any step
    corners[:, 1] -= 0.001
    checker = GripperObjectChecker(g, [hull_part(corners)])
    assert not checker.collides(tcp, open_m)[0] and checker.collides(tcp, jaw_m)[0]
    assert not closing_clear(checker, tcp, open_m, jaw_m, 0.004)[0]


def test_closing_step_reaches_the_planner() -> None:
    params = stage.grasp_params(section("grasps", closing_step_m=0.0005), section("scale"), 0.5)
    assert params.closing_step_m == 0.0005
    assert stage.grasp_params(section("grasps"), section("scale"), 0.5).closing_step_m == 0.0005
    off = stage.grasp_params(section("grasps", closing_step_m=None), section("scale"), 0.5)
    assert off.closing_step_m is None
    with pytest.raises(ConfigError, match="closing_step_m"):
        stage.grasp_params(section("grasps", closing_step_m=0.0), section("scale"), 0.5)
    mesh, parts = tube()
    kw = {"mu": 0.5, "n_samples": 150, "n_rotations": 4}
    swept = plan_grasps(
        mesh,
        parts,
        mesh.center_mass,
        GRIPPER,
        GraspParams(**kw, closing_step_m=0.0005),
        np.random.default_rng(7),
    )
    assert swept.stats["n_closing_collision"] >= 0
    assert "n_closing_collision" not in plan(mesh, parts, n=150, rotations=4).stats


# --- bad input, determinism, stage compute ------------------------------------------------------
def test_features_beyond_stroke_give_empty_table(tmp_path: Path, caplog) -> None:
    big = trimesh.creation.box((0.2, 0.15, 0.12))
    params = stage.grasp_params(section("grasps"), section("scale", n_surface_samples=100), 0.5)
    with caplog.at_level(logging.WARNING):
        result = stage.compute(
            big,
            [(big.vertices, big.faces)],
            np.zeros(3),
            GRIPPER,
            params,
            np.random.default_rng(0),
            "bigbox",
        )
    assert len(result.table) == 0
    assert any("stroke" in r.getMessage() and "bigbox" in r.getMessage() for r in caplog.records)
    path = io.write_table(result.table, "grasps", tmp_path / "grasps.parquet", result.metadata)
    assert len(io.read_table(path, "grasps")) == 0
    assert io.read_metadata(path, "grasps")["gripper"] == "robotiq85"


@pytest.mark.parametrize("mu", [0.0, -0.3])
def test_nonpositive_mu_is_config_error(mu: float) -> None:
    with pytest.raises(ConfigError, match="mu"):
        stage.grasp_params(section("grasps"), section("scale"), mu, "ttube")


def test_nonpositive_mu_on_the_command_line(tmp_path: Path) -> None:
    proc = run_cli(
        "stage=grasps", "gripper=robotiq85", "object=ttube", "object.mu=0", tmp_path=tmp_path
    )
    assert proc.returncode == 2, proc.stderr
    assert "mu must be > 0" in proc.stderr and "Traceback" not in proc.stderr


def test_deterministic_bytes(tmp_path: Path) -> None:
    mesh, parts = tube()
    params = GraspParams(mu=0.5, n_samples=150, n_rotations=4)
    paths = []
    for k in range(2):
        r = stage.compute(
            mesh, parts, mesh.center_mass, GRIPPER, params, np.random.default_rng(7), "tube"
        )
        paths.append(io.write_table(r.table, "grasps", tmp_path / f"g{k}.parquet", r.metadata))
    assert paths[0].read_bytes() == paths[1].read_bytes()
    assert io.read_metadata(paths[0], "grasps")["mu"] == 0.5


def test_both_grippers_plan_on_tube() -> None:
    mesh, parts = tube()
    for name in ("robotiq85", "hrp5p_hand"):
        g = load_gripper(name)
        gs = plan(mesh, parts, n=150, gripper=g)
        assert len(gs) > 0
        assert np.all(gs.jaw_width_m <= g.stroke_max_m)


def write_mesh_outputs(cfg, mesh: trimesh.Trimesh, parts) -> None:
    """Fake ``mesh`` stage outputs for ``cfg.object`` (a primitive instead of the real mesh)."""
    import polars as pl

    from pipeline import catalog, schemas

    d = catalog.output_dir(cfg, "mesh", object=cfg.object.name)
    row = {
        "name": [cfg.object.name],
        "source": ["test"],
        "scale": [1.0],
        "n_vertices": [len(mesh.vertices)],
        "n_faces": [len(mesh.faces)],
        "watertight": [True],
        "repaired": [False],
        "volume_m3": [float(mesh.volume)],
        "com_m": [mesh.center_mass.tolist()],
        "extents_m": [mesh.extents.tolist()],
        "inertia": [np.eye(3).tolist()],
        "mass_kg": [1.0],
        "n_parts": [len(parts)],
    }
    io.write_table(
        pl.DataFrame(row, schema=schemas.OBJECTS.columns), "objects", d / "objects.parquet"
    )
    parts_df = pl.DataFrame(
        {
            "part_id": list(range(len(parts))),
            "vertices": [np.asarray(v).tolist() for v, _ in parts],
            "faces": [np.asarray(f).tolist() for _, f in parts],
            "volume_m3": [0.0] * len(parts),
        },
        schema=schemas.CONVEX_PARTS.columns,
    )
    io.write_table(parts_df, "convex_parts", d / "convex_parts.parquet")
    mesh.export(d / "mesh.stl")


def test_stages_end_to_end(tmp_config, tmp_path: Path) -> None:
    """grasps -> placements -> show run() on a tube standing in for ttube, outputs in tmp."""
    from pipeline.stages import placements
    from pipeline.tools import show

    cfg = tmp_config(["object=ttube", "gripper=robotiq85", "scale=smoke"])
    mesh, parts = tube()
    write_mesh_outputs(cfg, mesh, parts)
    stage.run(cfg)
    path = tmp_path / "processed/grasps/robotiq85/ttube/grasps.parquet"
    df = io.read_table(path, "grasps")
    assert len(df) > 0 and df["grasp_id"].to_list() == list(range(len(df)))
    meta = io.read_metadata(path, "grasps")
    assert meta["gripper"] == "robotiq85" and meta["mu"] == cfg.object.mu
    assert (tmp_path / "reports/timings/grasps/robotiq85/ttube.json").exists()
    placements.run(cfg)
    assert len(
        io.read_table(tmp_path / "processed/placements/ttube/placements.parquet", "placements")
    )
    for what in ("grasps", "placements"):
        cfg.show.what = what
        show.run(cfg)
    figures = tmp_path / "reports/figures"
    assert (figures / "grasps_robotiq85_ttube.png").stat().st_size > 10_000
    assert (figures / "placements_ttube.png").stat().st_size > 10_000


def test_show_rejects_unknown_view(tmp_path: Path) -> None:
    proc = run_cli("stage=show", "object=ttube", "show.what=bogus", tmp_path=tmp_path)
    assert proc.returncode == 2 and "show.what" in proc.stderr
