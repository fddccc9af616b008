"""Where the offline time goes: ikcd and handover by phase -> reports/benchmarks/offline_profile.*

``python benchmarks/offline_profile.py`` runs ``poses``, ``ikcd`` and ``handover`` in this process
(``compute=sequential``, one core, so that every call is seen) at ``scale=paper`` on nextage x
ttube, into a scratch folder, with timers wrapped around the leaf calls of each phase:

============================  ===============================================================
IK                            ``IKSolver.solve`` (batched damped least squares)
arm collision                 ``CollisionScene.check`` without an object (self, table, arm-arm)
                              and ``CollisionScene.check_pairs`` (the pairs' arm-arm)
object collision              ``CollisionScene.check`` with the object (resting or held)
pair clearance                ``gripper_pair_clear`` (gripper-gripper, once per grasp pair)
table writing                 ``io.write_table`` (Parquet)
other                         the stage's wall time minus the above (Python around the calls)
============================  ===============================================================

Phases are wall seconds; ``CPU`` is the process's CPU seconds for the stage, the figure to
compare when the load average (other jobs on the machine) differs between runs.

``--src DIR`` profiles the code of another checkout (e.g. a ``git worktree`` of an older
commit) with the same inputs, so that before and after are measured in one run on one machine;
``--label`` names the run in the JSON. The markdown table holds every label measured so far.
``--override`` adds a Hydra override to every stage: ``--override 'scale.handover_lattice=[1,1,1]'``
profiles one lattice point (its 42 directions x 8 rolls) at paper grasp density, a subset on
which an older checkout (``--src``) is measured beside the current code in minutes. ``--src REF``
(not a folder) checks the git ref out as a temporary worktree. ``--smoke``: nextage x ttube at
``scale=smoke``, the mesh, grasps and placements copied from the smoke-scale outputs.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from harness import ROOT, Bench, checkout, commit, compose, copy_data, load, machine, parser
from harness import smoke_data as smoke_outputs

UPSTREAM = ("mesh", "grasps", "placements")  # run unless their outputs are there (smoke)
PHASES = ("ik", "arm_collision", "object_collision", "pair_clearance", "table_writing")


def _wrap(owner: object, name: str, phase, totals: dict[str, float]) -> None:  # noqa: ANN001
    """Replace ``owner.name`` by a timed call; ``phase(args, kwargs)`` names the phase."""
    inner = getattr(owner, name)

    def timed(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        t0 = time.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            totals[phase(args, kwargs)] += time.perf_counter() - t0

    setattr(owner, name, timed)


def profile(tmp: Path, robot: str, obj: str, scale: str, overrides: list[str]) -> dict:
    from pipeline import io
    from pipeline.feasibility import handover as fh
    from pipeline.registry import COMMANDS
    from pipeline.robot import collision, ik

    totals: dict[str, float] = defaultdict(float)

    def check_phase(args: tuple, kwargs: dict) -> str:
        has_obj = kwargs.get("obj", args[3] if len(args) > 3 else None) is not None
        return "object_collision" if has_obj else "arm_collision"

    _wrap(ik.IKSolver, "solve", lambda a, k: "ik", totals)
    _wrap(collision.CollisionScene, "check", check_phase, totals)
    if hasattr(collision.CollisionScene, "check_pairs"):  # arm-arm checks of hand-over pairs
        _wrap(collision.CollisionScene, "check_pairs", lambda a, k: "arm_collision", totals)
    _wrap(fh, "gripper_pair_clear", lambda a, k: "pair_clearance", totals)
    _wrap(io, "write_table", lambda a, k: "table_writing", totals)

    common = [
        f"robot={robot}",
        f"object={obj}",
        f"scale={scale}",
        "compute=sequential",
        f"paths.processed={tmp}/processed",
        f"paths.reports={tmp}/reports",
        "progress=false",
        *overrides,
    ]
    out: dict[str, dict[str, float]] = {}
    for stage in ("mesh", "grasps", "placements", "poses", "ikcd", "handover"):
        if stage in UPSTREAM and (tmp / "processed" / stage).is_dir():
            continue
        cfg = compose(f"stage={stage}", *common)
        before = dict(totals)
        t0, c0 = time.perf_counter(), time.process_time()
        COMMANDS[stage].load().run(cfg)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if stage in ("ikcd", "handover"):
            phases = {p: round(totals[p] - before.get(p, 0.0), 2) for p in PHASES}
            phases["other"] = round(wall - sum(phases.values()), 2)
            out[stage] = {"wall_s": round(wall, 2), "cpu_s": round(cpu, 2), **phases}
            print(f"{stage}: {json.dumps(out[stage])}", flush=True)
    return out


def markdown(runs: dict[str, dict]) -> str:
    lines = [
        "# Offline profile: seconds per phase (one core, `compute=sequential`)",
        "",
        "Written by `benchmarks/offline_profile.py`; see its docstring for the phases. Each label "
        "is one run; labels measured in the same invocation share the machine state (see "
        "`offline_profile.json` for the CPU count and load average).",
        "",
        "| run | stage | wall | CPU | IK | arm collision | object collision | pair clearance "
        "| table writing | other | overrides | CPUs, load (1 min) start → end |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    for label, run in runs.items():
        m = run.get("machine", {})
        old = {"start": m.get("load_avg_start", ["?"]), "end": m.get("load_avg_end", ["?"])}
        la = m.get("load_avg", old)  # runs before the harness: load_avg_start / _end
        start, end = la["start"][0], la["end"][0]
        where = f"{m.get('cpus')}, {start} → {end}"
        over = " ".join(f"`{o}`" for o in run.get("overrides", [])) or "—"
        for stage in ("ikcd", "handover"):
            r = run["stages"][stage]
            cells = [r["wall_s"], r.get("cpu_s"), *(r[p] for p in PHASES), r["other"]]
            nums = " | ".join("" if c is None else f"{c:.1f}" for c in cells)
            lines.append(f"| {label} | {stage} | {nums} | {over} | {where} |")
    notes = [f"- {label}: {run['note']}" for label, run in runs.items() if run.get("note")]
    return "\n".join([*lines, *([""] + notes if notes else [])]) + "\n"


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--robot", default="nextage")
    ap.add_argument("--object", default="ttube")
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--src", default=str(ROOT), help="checkout (or git ref) whose code to profile")
    ap.add_argument("--label", default="current")
    ap.add_argument("--override", action="append", default=[], help="a Hydra override")
    ap.add_argument("--note", default="", help="a remark shown under the table")
    args = ap.parse_args()
    if args.smoke:
        args.robot, args.object, args.scale = "nextage", "ttube", "smoke"
    bench = Bench("offline_profile", args)
    with checkout(args.src) as src, tempfile.TemporaryDirectory(prefix="offline-profile-") as tmp:
        sys.path.insert(0, str(src))  # before the first import of pipeline
        start = load()
        if args.smoke:
            copy_data(smoke_outputs(UPSTREAM), Path(tmp) / "processed", UPSTREAM)
        stages = profile(Path(tmp), args.robot, args.object, args.scale, args.override)
        src_commit = commit(src)
    runs = bench.previous().get("runs", {})
    runs[args.label] = {
        "robot": args.robot,
        "object": args.object,
        "scale": args.scale,
        "overrides": args.override,
        "src": str(args.src),
        "commit": src_commit,
        "stages": stages,
        "machine": machine(start),
        "note": args.note,
    }
    bench.write({"runs": runs})
    md = bench.beside(".md")
    md.write_text(markdown(runs))
    print(md.read_text())


if __name__ == "__main__":
    main()
