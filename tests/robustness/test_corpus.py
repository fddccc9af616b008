"""Robustness corpus: bad inputs across the stages, each run through the CLI as a user would.

Every case must end with one clear line on stderr naming the input and the problem, a non-zero
exit code, and every earlier output file unchanged (byte for byte, no temp files left). Cases
where the pipeline can go on (no grasp, no placement, unreachable table) are in
``test_degenerate.py``: they produce valid empty tables and a warning.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import trimesh

from tests.conftest import ROOT, run_cli

TTUBE = ROOT / "data/raw/objects/ttube.stl"
TTUBE_SIZE = TTUBE.stat().st_size
NEXTAGE = ROOT / "data/raw/robots/nextage/nextage.urdf"


@dataclass
class Case:
    name: str
    setup: Callable[[Path], list[str]]  # writes inputs under tmp, returns CLI args
    code: int  # expected exit code
    words: tuple[str, ...]  # substrings of the one-line message


def _stl(tmp: Path, data: bytes) -> Path:
    p = tmp / "part.stl"
    p.write_bytes(data)
    return p


def _mesh_args(path: Path, *extra: str) -> list[str]:
    return ["stage=mesh", "object=custom", f"object.path={path}", "object.name=part", *extra]


def _urdf_args(tmp: Path, text: str, *extra: str) -> list[str]:
    p = tmp / "robot.urdf"
    p.write_text(text)
    return ["stage=ikcd", "robot=nextage", "object=ttube", f"robot.urdf={p}", *extra]


def _upstream(tmp: Path, smoke: Path, stages=("mesh", "grasps", "placements", "poses")) -> None:
    for s in stages:
        if (smoke / "processed" / s).exists():
            shutil.copytree(smoke / "processed" / s, tmp / "processed" / s, dirs_exist_ok=True)


def _damage(tmp: Path, smoke: Path, rel: str, how: Callable[[Path], None], stage: str) -> list[str]:
    _upstream(tmp, smoke)
    how(tmp / "processed" / rel)
    return [f"stage={stage}", "robot=nextage", "object=ttube", "scale=smoke"]


def _truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 3])


def _garbage(p: Path) -> None:
    p.write_bytes(b"PAR1" + bytes(range(256)) * 4)


def _old_version(p: Path) -> None:
    t = pq.read_table(p)
    meta = dict(t.schema.metadata)
    meta[b"pipeline.version"] = b"0"
    pq.write_table(t.replace_schema_metadata(meta), p)


def _wrong_dtype(p: Path) -> None:
    t = pq.read_table(p)
    i = t.schema.get_field_index("com_height_m")
    pq.write_table(
        t.set_column(i, "com_height_m", t.column(i).cast("float32")).replace_schema_metadata(
            t.schema.metadata
        ),
        p,
    )


def _nan_stl(tmp: Path) -> list[str]:
    box = trimesh.creation.box(extents=[30, 30, 30])
    v = box.vertices.copy()
    v[0] = np.nan
    data = trimesh.exchange.stl.export_stl(trimesh.Trimesh(v, box.faces, process=False))
    return _mesh_args(_stl(tmp, data))


def _half_stl(tmp: Path) -> list[str]:
    data = TTUBE.read_bytes()
    return _mesh_args(_stl(tmp, data[: len(data) // 2]))


def _metres_as_mm(tmp: Path) -> list[str]:
    mesh = trimesh.load(TTUBE, force="mesh")
    mesh.apply_scale(0.001)  # the file in metres, the config still says mm
    return _mesh_args(_stl(tmp, trimesh.exchange.stl.export_stl(mesh)), "object.units=mm")


def _missing_collision_mesh(tmp: Path) -> list[str]:
    box = '<geometry><box size="0.588 0.588 0.82"/></geometry>'
    assert box in NEXTAGE.read_text()
    mesh = f'<geometry><mesh filename="{tmp}/gone/waist.stl"/></geometry>'
    return _urdf_args(tmp, NEXTAGE.read_text().replace(box, mesh, 1))


def _urdf_without_joint(tmp: Path) -> list[str]:
    text = NEXTAGE.read_text().replace('name="RARM_JOINT3"', 'name="RARM_JOINTX"')
    return _urdf_args(tmp, text)


def _broken_chain(tmp: Path) -> list[str]:
    text = NEXTAGE.read_text().replace(
        '<parent link="RARM_JOINT2_Link"/>', '<parent link="LARM_JOINT2_Link"/>', 1
    )
    return _urdf_args(tmp, text)


CASES = [
    Case("missing STL", lambda t: _mesh_args(t / "nope.stl"), 1, ("nope.stl", "not found")),
    Case("empty STL", lambda t: _mesh_args(_stl(t, b"")), 1, ("part.stl", "empty")),
    Case("text named .stl", lambda t: _mesh_args(_stl(t, b"hello\n" * 50)), 1, ("part.stl",)),
    Case(
        "truncated STL", lambda t: _mesh_args(_stl(t, TTUBE.read_bytes()[:5000])), 1, ("part.stl",)
    ),
    Case(
        "half-truncated STL",
        _half_stl,
        1,
        ("part.stl", f"truncated file: {TTUBE_SIZE // 2:,} of {TTUBE_SIZE:,} bytes?"),
    ),
    Case("NaN vertices", _nan_stl, 1, ("part.stl",)),
    Case("mesh in metres declared as mm", _metres_as_mm, 1, ("part.stl", "m³", "object.units")),
    Case(
        "flat mesh",
        lambda t: _mesh_args(
            _stl(t, trimesh.exchange.stl.export_stl(trimesh.creation.box(extents=[40, 40, 1e-9])))
        ),
        1,
        ("part.stl", "flat"),
    ),
    Case(
        "mesh 1000x too large",
        lambda t: _mesh_args(TTUBE, "object.units=m"),
        1,
        ("ttube.stl", "m across", "units"),
    ),
    Case(
        "unknown units",
        lambda t: _mesh_args(TTUBE, "object.units=furlong"),
        2,
        ("unknown units 'furlong'",),
    ),
    Case(
        "negative density", lambda t: _mesh_args(TTUBE, "object.density_kg_m3=-1"), 2, ("density",)
    ),
    Case("unknown object", lambda t: ["stage=mesh", "object=teapot"], 2, ("unknown object",)),
    Case("unknown robot", lambda t: ["stage=ikcd", "robot=r2d2"], 2, ("unknown robot",)),
    Case("unknown stage", lambda t: ["stage=fly"], 2, ("unknown stage",)),
    Case(
        "URDF not found",
        lambda t: ["stage=ikcd", "robot=nextage", "object=ttube", f"robot.urdf={t}/none.urdf"],
        1,
        ("none.urdf",),
    ),
    Case(
        "URDF does not parse", lambda t: _urdf_args(t, "<robot><link></robot"), 1, ("robot.urdf",)
    ),
    Case("URDF without a named joint", _urdf_without_joint, 1, ("RARM_JOINT3",)),
    Case(
        "missing collision mesh (absolute path)",
        _missing_collision_mesh,
        2,
        ("robot.urdf", "collision mesh", "gone/waist.stl' not found"),
    ),
    Case("broken arm chain", _broken_chain, 1, ("robot.urdf",)),
    Case(
        "home outside limits",
        lambda t: [
            "stage=ikcd",
            "robot=nextage",
            "object=ttube",
            "robot.arms.right.home=[0,0,1.5,0,0,0]",
        ],
        1,
        ("home", "RARM_JOINT2", "limits"),
    ),
]

STAGE_CASES = [
    Case(
        "garbage parquet",
        lambda t: ("placements/ttube/placements.parquet", _garbage),
        1,
        ("placements.parquet", "Parquet"),
    ),
    Case(
        "truncated parquet",
        lambda t: ("placements/ttube/placements.parquet", _truncate),
        1,
        ("placements.parquet",),
    ),
    Case(
        "older schema version",
        lambda t: ("placements/ttube/placements.parquet", _old_version),
        1,
        ("placements.parquet", "schema version 0", "rerun"),
    ),
    Case(
        "edited column dtype",
        lambda t: ("placements/ttube/placements.parquet", _wrong_dtype),
        1,
        ("placements.parquet", "com_height_m", "Float32"),
    ),
    Case(
        "missing upstream table",
        lambda t: ("placements/ttube/placements.parquet", lambda p: p.unlink()),
        1,
        ("placements.parquet", "not found"),
    ),
]


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _check(r, case: Case) -> None:
    assert r.returncode == case.code, (case.name, r.returncode, r.stderr[-2000:])
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, (case.name, r.stderr[-2000:])
    assert lines[0].startswith("error: ")
    for w in case.words:
        assert w in lines[0], (case.name, lines[0])


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_bad_input(case, tmp_path):
    out = tmp_path / "processed" / "mesh" / "part"
    out.mkdir(parents=True)
    (out / "objects.parquet").write_bytes(b"earlier output")
    before = _snapshot(tmp_path / "processed")
    r = run_cli(*case.setup(tmp_path), tmp_path=tmp_path)
    _check(r, case)
    assert _snapshot(tmp_path / "processed") == before


@pytest.mark.parametrize("case", STAGE_CASES, ids=[c.name for c in STAGE_CASES])
def test_bad_table(case, tmp_path, smoke_data):
    smoke, _ = smoke_data
    rel, how = case.setup(tmp_path)
    args = _damage(tmp_path, smoke, rel, how, "poses")
    before = _snapshot(tmp_path / "processed")
    r = run_cli(*args, tmp_path=tmp_path)
    _check(r, case)
    assert _snapshot(tmp_path / "processed") == before
