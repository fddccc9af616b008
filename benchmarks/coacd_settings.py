"""coacd settings by measurement: CPU vs parts vs collision error of the parts -> JSON.

Writes ``reports/benchmarks/coacd_settings.json``.

Run: ``python benchmarks/coacd_settings.py [--n-box 50000] [--n-surface 10000] [--repeat 3]``.
Target (issue 15, item 3): <= 2 s CPU per object for the ``mesh`` stage at default settings.

Each object is loaded and cleaned as the ``mesh`` stage does (``scale_to_metres``, ``clean``,
``repair``); each setting of ``GRID`` is then run through ``convex_decomposition`` (what the
stage calls: coacd plus the hull rebuild) and timed: ``cpu_s`` is ``time.process_time()``, which
counts coacd's OpenMP threads, ``wall_s`` is ``time.perf_counter()``. The error of the parts
against the mesh, on samples that are the same for every setting (seeded per object):

- ``fn_vol_pct`` / ``fp_vol_pct``: ``n_box`` points uniform in the mesh's bounding box enlarged
  by 2 % per side; a point is in the mesh by ``trimesh.Trimesh.contains`` (the cleaned meshes are
  watertight: ``watertight`` records it, ``mesh_mc_volume_err_pct`` checks the classifier against
  the exact volume) and in the parts when it passes every face-plane test of some part (each
  part is a convex hull with outward normals). False negative = in the mesh, in no part (a
  collision the parts hide); false positive = in a part, not in the mesh. Both in % of the mesh
  volume; one point is ``cell_pct`` of it.
- ``d_mesh_to_parts_mm``: over ``n_surface`` points on the mesh surface, the distance to the
  nearest part (0 inside one; exact, ``trimesh.proximity.closest_point`` on the parts' surfaces
  for the points outside them): how deep the object pokes out of its parts.
- ``d_parts_to_mesh_mm``: over ``n_surface`` points on the boundary of the union of the parts
  (a point on a part's face is kept when the point 0.1 mm out along the face normal is in no
  part: cut faces shared by two parts and faces inside other parts are dropped), the exact
  distance to the mesh surface: how far the parts bulge past the object (or fall short inside).
  ``max`` and ``p99`` of each.

The choice (``RULE``): the setting with the least total CPU whose every object takes <= 2 s
CPU, has false negatives <= 1 % of its volume and d_mesh_to_parts <= 2 mm (the hidden-collision
side), and stays close to the baseline on the overfill side: false positives no more than
``fp_slack_pct`` points and d_parts_to_mesh no more than ``d_parts_to_mesh_slack_mm`` above it.
``meet_cpu_target`` lists the settings within the CPU target whatever their error,
``best_meeting_cpu_target`` the one of them with the least worst-object false-positive volume.
The chosen, that one and the baseline settings are rerun ``--repeat`` times so their CPU
spread on this (shared) machine is visible. ``--only a b`` reruns some settings and keeps the
others from the JSON (same samples), so a grid can grow without rerunning it.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import trimesh
from hydra import compose, initialize_config_dir

from pipeline import io
from pipeline.config import CONF_DIR, register_configs
from pipeline.geometry import mesh as gm
from pipeline.runner import to_config

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import load, machine  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
BASELINE = dict(
    threshold=0.08,
    resolution=1000,
    preprocess_resolution=40,
    mcts_iterations=60,
    mcts_nodes=15,
    mcts_max_depth=3,
    max_convex_hull=40,
)  # the stage's settings before this benchmark (conf/stage/mesh.yaml at 9007eba)
GRID: dict[str, dict[str, float | int]] = {  # name -> changes from BASELINE
    "baseline": {},
    "res500": {"resolution": 500},
    "res300": {"resolution": 300},
    "it30": {"mcts_iterations": 30},
    "nodes10": {"mcts_nodes": 10},
    "it20_n10": {"mcts_iterations": 20, "mcts_nodes": 10},
    "t0.10": {"threshold": 0.10},
    "t0.12": {"threshold": 0.12},
    "t0.15": {"threshold": 0.15},
    "mch20": {"max_convex_hull": 20},
    "pre20": {"preprocess_resolution": 20},
    "res500_it30": {"resolution": 500, "mcts_iterations": 30},
    "res500_it30_n10": {"resolution": 500, "mcts_iterations": 30, "mcts_nodes": 10},
    "res300_it20_n10": {"resolution": 300, "mcts_iterations": 20, "mcts_nodes": 10},
    "t0.10_res500_it30": {"threshold": 0.10, "resolution": 500, "mcts_iterations": 30},
    "t0.10_res500_it30_n10": {
        "threshold": 0.10,
        "resolution": 500,
        "mcts_iterations": 30,
        "mcts_nodes": 10,
    },
    "t0.12_res300_it20_n10": {
        "threshold": 0.12,
        "resolution": 300,
        "mcts_iterations": 20,
        "mcts_nodes": 10,
    },
    "t0.06_res500_it30_n10": {
        "threshold": 0.06,
        "resolution": 500,
        "mcts_iterations": 30,
        "mcts_nodes": 10,
    },
    # the MCTS budget (iterations x nodes x depth) is what costs: fewer, shallower searches
    "d2": {"mcts_max_depth": 2},
    "it10_n10": {"mcts_iterations": 10, "mcts_nodes": 10},
    "it10_n5": {"mcts_iterations": 10, "mcts_nodes": 5},
    "it20_n10_d2": {"mcts_iterations": 20, "mcts_nodes": 10, "mcts_max_depth": 2},
    "it10_n10_d2": {"mcts_iterations": 10, "mcts_nodes": 10, "mcts_max_depth": 2},
    "it10_n5_d2": {"mcts_iterations": 10, "mcts_nodes": 5, "mcts_max_depth": 2},
    "it15_n5_d2": {"mcts_iterations": 15, "mcts_nodes": 5, "mcts_max_depth": 2},
    "t0.06_it10_n5_d2": {
        "threshold": 0.06,
        "mcts_iterations": 10,
        "mcts_nodes": 5,
        "mcts_max_depth": 2,
    },
    "t0.09_it10_n5_d2": {
        "threshold": 0.09,
        "mcts_iterations": 10,
        "mcts_nodes": 5,
        "mcts_max_depth": 2,
    },
    "t0.10_it20_n10_d2": {
        "threshold": 0.10,
        "mcts_iterations": 20,
        "mcts_nodes": 10,
        "mcts_max_depth": 2,
    },
    "t0.10_it10_n5_d2": {
        "threshold": 0.10,
        "mcts_iterations": 10,
        "mcts_nodes": 5,
        "mcts_max_depth": 2,
    },
}
RULE = {
    "max_cpu_s_per_object": 2.0,
    "max_fn_vol_pct": 1.0,
    "max_d_mesh_to_parts_mm": 2.0,
    "fp_slack_pct": 5.0,  # fp_vol_pct <= baseline's + this, per object
    "d_parts_to_mesh_slack_mm": 2.0,  # d_parts_to_mesh max <= baseline's + this, per object
}
PUSH_M = 1e-4  # 0.1 mm: the offset that tells a union-boundary point from a shared cut face
CHUNK = 8192  # points per plane-test block (bounds memory: CHUNK x faces of a part)
MARGIN = 0.02  # bounding box enlarged by this fraction of its extent on each side


def cleaned_meshes() -> tuple[dict[str, trimesh.Trimesh], int]:
    """The five objects as the stage cleans them (metres), and the config's seed."""
    register_configs()
    out = {}
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        names = list(compose(config_name="config").dataset.objects)
        for name in names:
            cfg = to_config(compose(config_name="config", overrides=[f"object={name}"]))
            raw = io.load_mesh_file(ROOT / cfg.object.path)
            mesh_m, _ = gm.scale_to_metres(raw, cfg.object.units)
            gm.check_size(mesh_m, cfg.object.units, cfg.object.max_extent_m, cfg.mesh.warn_extent_m)
            mesh_m, report = gm.clean(mesh_m, cfg.mesh.sliver_fraction)
            out[name] = gm.repair(mesh_m, report)
            seed = cfg.seed
    return out, seed


class Samples:
    """Points fixed per object, shared by every setting (common random numbers)."""

    def __init__(self, mesh: trimesh.Trimesh, n_box: int, n_surface: int, seed: int):
        rng = np.random.default_rng(seed)
        lo, hi = mesh.bounds
        pad = MARGIN * (hi - lo)
        lo, hi = lo - pad, hi + pad
        self.box = rng.uniform(lo, hi, size=(n_box, 3))
        self.in_mesh = mesh.contains(self.box)
        self.volume = float(mesh.volume)
        self.cell = float(np.prod(hi - lo)) / n_box  # m^3 per box point
        self.surface, _ = trimesh.sample.sample_surface(mesh, n_surface, seed=seed)
        self.n_surface = n_surface
        self.seed = seed


def halfspaces(parts: list[tuple[np.ndarray, np.ndarray]]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per part, outward unit normals (f, 3) and offsets (f,): inside iff normals @ p <= offsets."""
    out = []
    for v, f in parts:
        hull = trimesh.Trimesh(v, f, process=False)
        n = np.asarray(hull.face_normals)
        out.append((n, np.einsum("ij,ij->i", n, v[f[:, 0]])))
    return out


def plane_distance(points: np.ndarray, hs: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """(n, k) per point and part the largest face-plane signed distance: <= 0 inside, m."""
    out = np.empty((len(points), len(hs)))
    for lo in range(0, len(points), CHUNK):
        p = points[lo : lo + CHUNK]
        out[lo : lo + CHUNK] = np.stack([(p @ n.T - d).max(axis=1) for n, d in hs], axis=1)
    return out


def part_mesh(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[trimesh.Trimesh, np.ndarray]:
    """All parts as one mesh, and each face's part index."""
    offsets = np.cumsum([0] + [len(v) for v, _ in parts[:-1]])
    verts = np.vstack([v for v, _ in parts])
    faces = np.vstack([f + o for (_, f), o in zip(parts, offsets, strict=True)])
    owner = np.concatenate([np.full(len(f), i) for i, (_, f) in enumerate(parts)])
    return trimesh.Trimesh(verts, faces, process=False), owner


def stats_mm(d: np.ndarray) -> dict[str, float]:
    if len(d) == 0:
        return {"max": 0.0, "p99": 0.0}
    return {
        "max": round(float(d.max()) * 1e3, 3),
        "p99": round(float(np.quantile(d, 0.99)) * 1e3, 3),
    }


def errors(mesh: trimesh.Trimesh, parts, s: Samples) -> dict[str, object]:
    """Collision error of ``parts`` against ``mesh`` on the fixed samples ``s``."""
    hs = halfspaces(parts)
    in_parts = (plane_distance(s.box, hs) <= 0.0).any(axis=1)
    pct = 100.0 * s.cell / s.volume
    fn = int((s.in_mesh & ~in_parts).sum())
    fp = int((~s.in_mesh & in_parts).sum())
    pm, _ = part_mesh(parts)
    outside = plane_distance(s.surface, hs).min(axis=1) > 0.0
    d_m2p = np.zeros(len(s.surface))
    if outside.any():
        d_m2p[outside] = trimesh.proximity.closest_point(pm, s.surface[outside])[1]
    on_parts, face = trimesh.sample.sample_surface(pm, s.n_surface, seed=s.seed)
    pushed = on_parts + PUSH_M * pm.face_normals[face]
    boundary = plane_distance(pushed, hs).min(axis=1) > 0.0
    d_p2m = trimesh.proximity.closest_point(mesh, on_parts[boundary])[1]
    return {
        "fn_vol_pct": round(fn * pct, 3),
        "fp_vol_pct": round(fp * pct, 3),
        "union_vol_pct": round(float(in_parts.sum()) * pct, 2),
        "hull_vol_sum_pct": round(100.0 * sum(gm._hull_volume(p) for p in parts) / s.volume, 2),
        "d_mesh_to_parts_mm": stats_mm(d_m2p),
        "d_parts_to_mesh_mm": stats_mm(d_p2m),
        "boundary_points": int(boundary.sum()),
    }


def params_of(name: str, seed: int) -> gm.CoacdParams:
    return gm.CoacdParams(**{**BASELINE, **GRID[name]}, seed=seed)


def run_one(mesh: trimesh.Trimesh, params: gm.CoacdParams, s: Samples | None):
    c0, t0 = time.process_time(), time.perf_counter()
    parts = gm.convex_decomposition(mesh, params)
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    row: dict[str, object] = {
        "cpu_s": round(cpu, 3),
        "wall_s": round(wall, 3),
        "n_parts": len(parts),
        "n_part_vertices": int(sum(len(v) for v, _ in parts)),
        "load_avg_1min": load()[0],
    }
    if s is not None:
        row.update(errors(mesh, parts, s))
    return row


def summary(per_object: dict[str, dict]) -> dict[str, object]:
    rows = per_object.values()
    return {
        "total_cpu_s": round(sum(r["cpu_s"] for r in rows), 2),
        "max_cpu_s": max(r["cpu_s"] for r in rows),
        "total_wall_s": round(sum(r["wall_s"] for r in rows), 2),
        "total_parts": sum(r["n_parts"] for r in rows),
        "max_fn_vol_pct": max(r["fn_vol_pct"] for r in rows),
        "max_fp_vol_pct": max(r["fp_vol_pct"] for r in rows),
        "max_d_mesh_to_parts_mm": max(r["d_mesh_to_parts_mm"]["max"] for r in rows),
        "max_d_parts_to_mesh_mm": max(r["d_parts_to_mesh_mm"]["max"] for r in rows),
    }


def passes(per_object: dict[str, dict], baseline: dict[str, dict]) -> bool:
    return all(
        r["cpu_s"] <= RULE["max_cpu_s_per_object"]
        and r["fn_vol_pct"] <= RULE["max_fn_vol_pct"]
        and r["d_mesh_to_parts_mm"]["max"] <= RULE["max_d_mesh_to_parts_mm"]
        and r["fp_vol_pct"] <= baseline[name]["fp_vol_pct"] + RULE["fp_slack_pct"]
        and r["d_parts_to_mesh_mm"]["max"]
        <= baseline[name]["d_parts_to_mesh_mm"]["max"] + RULE["d_parts_to_mesh_slack_mm"]
        for name, r in per_object.items()
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-box", type=int, default=50_000)
    ap.add_argument("--n-surface", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=3, help="runs of the chosen and the baseline")
    ap.add_argument(
        "--only", nargs="*", help="grid names to (re)run; the others are kept from the JSON"
    )
    args = ap.parse_args()
    load_start = load()
    meshes, seed = cleaned_meshes()
    samples = {}
    objects = {}
    for name, m in meshes.items():
        s = samples[name] = Samples(m, args.n_box, args.n_surface, seed)
        mc = float(s.in_mesh.sum()) * s.cell
        objects[name] = {
            "n_faces": len(m.faces),
            "watertight": bool(m.is_watertight),
            "volume_cm3": round(s.volume * 1e6, 3),
            "extents_mm": np.round(m.extents * 1e3, 2).tolist(),
            "cell_pct": round(100.0 * s.cell / s.volume, 4),
            "mesh_mc_volume_err_pct": round(100.0 * (mc / s.volume - 1.0), 2),
        }
    names = args.only or list(GRID)
    out_path = ROOT / "reports/benchmarks/coacd_settings.json"
    kept: dict[str, dict] = {}
    runs: list[dict] = []
    repeats: dict[str, dict[str, list[float]]] = {}
    if args.only and out_path.exists():
        old = json.loads(out_path.read_text())
        same = (old["n_box"], old["n_surface"], old["seed"]) == (args.n_box, args.n_surface, seed)
        if same:  # the same samples: earlier settings stay comparable
            kept = {g: r for g, r in old["settings"].items() if g in GRID and g not in names}
            for r in kept.values():  # runs from before mcts_max_depth was passed: coacd's 3
                r["params"].setdefault("mcts_max_depth", 3)
            repeats = {g: v for g, v in old.get("repeat_cpu_s", {}).items() if g in kept}
            runs = old.get("runs") or [{"settings": list(kept), **old["machine"]}]
    results: dict[str, dict] = {}
    n_runs, done, t_start = len(names) * len(meshes), 0, time.perf_counter()
    for g in names:
        per_object = {}
        for name, m in meshes.items():
            per_object[name] = run_one(m, params_of(g, seed), samples[name])
            done += 1
            r = per_object[name]
            eta = (time.perf_counter() - t_start) / done * (n_runs - done)
            print(
                f"[{done}/{n_runs}] {g:24s} {name:10s} cpu {r['cpu_s']:6.2f} s wall "
                f"{r['wall_s']:6.2f} s {r['n_parts']:3d} parts FN {r['fn_vol_pct']:5.2f} % "
                f"FP {r['fp_vol_pct']:6.2f} % d {r['d_mesh_to_parts_mm']['max']:5.2f}/"
                f"{r['d_parts_to_mesh_mm']['max']:5.2f} mm (ETA {eta:.0f} s)",
                flush=True,
            )
        params = asdict(params_of(g, seed))
        results[g] = {"params": params, "summary": summary(per_object), "objects": per_object}
    results = {g: results.get(g) or kept[g] for g in GRID if g in results or g in kept}
    for r in results.values():
        r.pop("passes_rule", None)
    chosen = None
    if "baseline" in results:
        base = results["baseline"]["objects"]
        ok = [g for g in results if passes(results[g]["objects"], base)]
        for g in ok:
            results[g]["passes_rule"] = True
        chosen = min(ok, key=lambda g: results[g]["summary"]["total_cpu_s"], default=None)
    # the best-quality setting that meets the CPU target alone (least worst-object FP)
    fast = [
        g for g in results if results[g]["summary"]["max_cpu_s"] <= RULE["max_cpu_s_per_object"]
    ]
    best_fast = min(fast, key=lambda g: results[g]["summary"]["max_fp_vol_pct"], default=None)
    for g in dict.fromkeys(x for x in ("baseline", chosen, best_fast) if x in results):
        if g in repeats:
            continue
        repeats[g] = {}
        for name, m in meshes.items():
            rows = [run_one(m, params_of(g, seed), None) for _ in range(args.repeat - 1)]
            first = results[g]["objects"][name]
            repeats[g][name] = [first["cpu_s"]] + [r["cpu_s"] for r in rows]
            parts_seen = {first["n_parts"]} | {r["n_parts"] for r in rows}
            results[g]["objects"][name]["n_parts_seen"] = sorted(parts_seen)
        print(f"repeat {g}: cpu s per object {repeats[g]}", flush=True)
    out = {
        "target": "mesh stage <= 2 s CPU per object at default settings (issue 15, item 3)",
        "rule": RULE,
        "chosen": chosen,
        "meet_cpu_target": fast,
        "best_meeting_cpu_target": best_fast,
        "baseline": BASELINE,
        "n_box": args.n_box,
        "n_surface": args.n_surface,
        "seed": seed,
        "objects": objects,
        "settings": results,
        "repeat_cpu_s": repeats,
        "machine": machine(load_start),
        "runs": runs + [{"settings": names, **machine(load_start)}],
    }
    io.write_json(out_path, out)
    print(f"chosen: {chosen} {results[chosen]['summary'] if chosen else ''}")
    for g, r in results.items():
        print(g, r["summary"])


if __name__ == "__main__":
    main()
