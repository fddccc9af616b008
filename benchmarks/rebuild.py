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
(``PYTHONPATH``), not the editable install. ``--smoke``: ``dvc repro mesh@drill`` only (its
outputs compared; the clone's tree not required clean, since a commit may leave ``dvc.lock``'s
code hashes for the lead to refresh), ``reports/reference/`` left alone.
"""

from __future__ import annotations

import json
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
    chosen = [s for name, s in stages.items() if not only or name in only]
    return {o["path"]: o["md5"] for s in chosen for o in s.get("outs", [])}


def repro(clone: Path, targets: list[str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    proc = subprocess.run(
        ["dvc", "repro", *targets],
        cwd=clone,
        check=True,
        text=True,
        stdout=subprocess.PIPE,
        env=code_env(clone),  # the clone's code, not the editable install's
    )
    return round(time.perf_counter() - t0, 1), proc.stdout


def main() -> int:
    ap = parser(__doc__)
    ap.add_argument("--workdir", type=Path, help="clone here (default: a temporary folder)")
    ap.add_argument("--keep", action="store_true", help="keep the clone")
    ap.add_argument("targets", nargs="*", help="dvc repro targets (default: every stage)")
    args = ap.parse_args()
    if args.smoke:
        args.targets = ["mesh@drill"]
    bench = Bench("rebuild", args)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="rebuild-"))
    clone = work / "clone"
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
    bench.commit = commit(clone)  # the clone's code is measured: the committed HEAD
    head = bench.commit["sha"]
    print(f"fresh clone of {head[:10]} in {clone}; dvc repro ...", flush=True)
    try:
        first_s, _ = repro(clone, args.targets)
        print(f"first dvc repro: {first_s:.0f} s", flush=True)
        second_s, second_log = repro(clone, args.targets)
        status = subprocess.run(
            ["dvc", "status"], cwd=clone, check=True, text=True, stdout=subprocess.PIPE
        ).stdout.strip()
        only = args.targets or None  # the outputs of the stages run
        want, got = outs(ROOT / "dvc.lock", only), outs(clone / "dvc.lock", only)
        differ = sorted(p for p in want.keys() | got.keys() if want.get(p) != got.get(p))
        second_ran = "Running stage" in second_log
        git_status = subprocess.run(
            ["git", "status", "--porcelain"],
            cwd=clone,
            check=True,
            text=True,
            stdout=subprocess.PIPE,
        ).stdout.strip()
        for rel in TIMED if not (args.smoke or args.targets) else ():
            (REFERENCE / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(clone / "reports" / rel, REFERENCE / rel)
        result = {
            "first_repro_s": first_s,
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
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    bench.write(result)
    print(json.dumps(result, indent=1))
    clean = not result["git_status_after"] or args.smoke
    ok = result["byte_identical"] and clean and not second_ran
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
