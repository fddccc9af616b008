"""A clean rebuild on a fresh clone, checked byte for byte -> reports/benchmarks/rebuild.json.

``python benchmarks/rebuild.py`` clones the repository's committed HEAD into a scratch folder
(no outputs, no DVC cache), runs ``dvc repro`` there and times it, runs ``dvc repro`` a second
time (it must run nothing), and compares the md5 of every output in the clone's new
``dvc.lock`` with the committed ``dvc.lock``, which came from an earlier clean build. Equal
hashes mean byte-identical tables and figures; ``git status`` of the clone must then be clean.
The report files that hold measured seconds (``TIMED``) are neither DVC outputs nor committed;
this script copies the clone's into ``reports/reference/`` (the committed reference numbers,
written by nothing else). Exit status 1 if a data output differs, the clone's tree is not
clean or the second ``dvc repro`` ran a stage. ``dvc repro`` runs the clone's code
(``PYTHONPATH``), not the editable install. ``--smoke``: ``dvc repro mesh`` only (its
outputs compared; the clone's tree not required clean, since a commit may leave ``dvc.lock``'s
code hashes for the lead to refresh), ``reports/reference/`` left alone.

Another machine's build: ``--n-jobs N`` writes ``compute.n_jobs: N`` into the clone's
``conf/compute/loky.yaml`` (not a DVC parameter: the tables must not depend on it) and
``--threads T`` sets ``NUMBA_NUM_THREADS``; the output hashes must still equal the committed
lock's. ``--load K`` runs K busy processes beside the build (a loaded machine). The result
splits the first build's wall time into the stages' own compute (the sum of their ``done in``
lines) and the overhead around it (process start-up, imports, DVC's bookkeeping).
"""

from __future__ import annotations

import json
import multiprocessing
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml
from harness import ROOT, Bench, code_env, commit, parser

REFERENCE = ROOT / "reports/reference"
# The report files that hold wall-clock measurements (pipeline.stages.report.TIMED_FILES, a test
# keeps them equal), relative to reports/: git-ignored, not DVC outputs, copied to REFERENCE.
TIMED = (
    "time_cost.md",
    "time_cost.csv",
    "time_cost.json",
    "figures/online_time.png",
    "figures/offline_time.png",
)


def outs(lock: Path, only: list[str] | None = None) -> dict[str, str]:
    """``{output path: md5}`` of every stage in a ``dvc.lock`` (or of the stages ``only``)."""
    stages = yaml.safe_load(lock.read_text())["stages"]
    chosen = [
        s
        for name, s in stages.items()
        if not only or name in only or name.partition("@")[0] in only  # ikcd: every ikcd@...
    ]
    return {o["path"]: o["md5"] for s in chosen for o in s.get("outs", [])}


def repro(clone: Path, targets: list[str], env: dict[str, str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    proc = subprocess.run(
        ["dvc", "repro", *targets],
        cwd=clone,
        check=True,
        text=True,
        stdout=subprocess.PIPE,
        env={**code_env(clone), **env},  # the clone's code, not the editable install's
    )
    return round(time.perf_counter() - t0, 1), proc.stdout


_DONE = re.compile(
    r"^(?:\[\d+/\d+\] )?(\S+): done in (?:(\d+) h )?(?:(\d+) min )?([\d.]+) ?(s|min)?"
)


def compute_seconds(log: str) -> dict[str, float]:
    """``{run: seconds}`` from the ``<run>: done in ...`` lines of a build's log (the runner's
    :func:`pipeline.progress.duration` format: ``3.1 s``, ``3 min 05 s``, ``1 h 02 min``)."""
    out: dict[str, float] = {}
    for line in log.splitlines():
        m = _DONE.match(line.strip())
        if m:
            h, mins, val, unit = m.group(2), m.group(3), float(m.group(4)), m.group(5)
            sec = val * 60 if unit == "min" else val
            out[m.group(1)] = (
                out.get(m.group(1), 0.0) + sec + 60 * int(mins or 0) + 3600 * int(h or 0)
            )
    return out


def _busy() -> None:
    while True:
        pass


def set_n_jobs(clone: Path, n_jobs: int) -> None:
    path = clone / "conf/compute/loky.yaml"
    text, n = re.subn(r"(?m)^n_jobs: .*$", f"n_jobs: {n_jobs}", path.read_text())
    assert n == 1, path
    path.write_text(text)


def main() -> int:
    ap = parser(__doc__)
    ap.add_argument("--workdir", type=Path, help="clone here (default: a temporary folder)")
    ap.add_argument("--keep", action="store_true", help="keep the clone")
    ap.add_argument("--n-jobs", type=int, help="compute.n_jobs of the clone's build")
    ap.add_argument("--threads", type=int, help="NUMBA_NUM_THREADS of the clone's build")
    ap.add_argument("--load", type=int, default=0, help="busy processes beside the build")
    ap.add_argument("targets", nargs="*", help="dvc repro targets (default: every stage)")
    args = ap.parse_args()
    if args.smoke:
        args.targets = ["mesh"]
    bench = Bench("rebuild", args)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="rebuild-"))
    clone = work / "clone"
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
    bench.commit = commit(clone)  # the clone's code is measured: the committed HEAD
    head = bench.commit["sha"]
    if args.n_jobs is not None:
        set_n_jobs(clone, args.n_jobs)
    env = {"NUMBA_NUM_THREADS": str(args.threads)} if args.threads else {}
    print(f"fresh clone of {head[:10]} in {clone}; dvc repro ...", flush=True)
    busy = [multiprocessing.Process(target=_busy, daemon=True) for _ in range(args.load)]
    try:
        for p in busy:
            p.start()
        first_s, first_log = repro(clone, args.targets, env)
        for p in busy:
            p.terminate()
        print(f"first dvc repro: {first_s:.0f} s", flush=True)
        runs = compute_seconds(first_log)
        stages = first_log.count("Running stage '")
        second_s, second_log = repro(clone, args.targets, env)
        status = subprocess.run(
            ["dvc", "status"], cwd=clone, check=True, text=True, stdout=subprocess.PIPE
        ).stdout.strip()
        only = args.targets or None  # the outputs of the stages run
        want, got = outs(ROOT / "dvc.lock", only), outs(clone / "dvc.lock", only)
        differ = sorted(p for p in want.keys() | got.keys() if want.get(p) != got.get(p))
        second_ran = "Running stage" in second_log
        git_status = subprocess.run(
            ["git", "status", "--porcelain", "--", ".", ":!conf/compute/loky.yaml"],
            cwd=clone,
            check=True,
            text=True,
            stdout=subprocess.PIPE,
        ).stdout.strip()
        # the report stage reruns only when its inputs' hashes change: after a byte-identical
        # rebuild DVC keeps the committed report and writes no TIMED file (nothing to copy)
        not_written = []
        for rel in TIMED if not (args.smoke or args.targets) else ():
            if not (clone / "reports" / rel).is_file():
                not_written.append(rel)
                continue
            (REFERENCE / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(clone / "reports" / rel, REFERENCE / rel)
        compute_s = round(sum(runs.values()), 1)
        result = {
            "first_repro_s": first_s,
            "stages_run": stages,
            "compute_s": compute_s,  # the stages' own work (their `done in` lines)
            "overhead_s": round(first_s - compute_s, 1),  # start-up, imports, DVC
            "overhead_fraction": round((first_s - compute_s) / first_s, 3) if first_s else 0.0,
            "timed_not_written": not_written,  # the report did not rerun: its inputs were equal
            "overhead_per_stage_s": round((first_s - compute_s) / max(stages, 1), 2),
            "slowest_runs_s": dict(sorted(runs.items(), key=lambda kv: -kv[1])[:10]),
            "n_jobs": args.n_jobs,
            "numba_threads": args.threads,
            "busy_processes": args.load,
            "second_repro_s": second_s,
            "second_repro_ran_a_stage": second_ran,
            "dvc_status_after": status,
            "outputs_compared": len(want),
            "data_outputs_differing": differ,
            "byte_identical": not differ,
            "git_status_after": git_status,
            "reference_written": [
                f"reports/reference/{rel}" for rel in TIMED if not (args.smoke or args.targets)
            ],
        }
    finally:
        for p in busy:
            p.terminate()
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    bench.write(result)
    print(json.dumps(result, indent=1))
    clean = not result["git_status_after"] or args.smoke
    ok = result["byte_identical"] and clean and not second_ran
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
