"""A clean rebuild on a fresh clone, checked byte for byte -> reports/benchmarks/rebuild.json.

``python benchmarks/rebuild.py`` clones the repository's committed HEAD into a scratch folder
(no outputs, no DVC cache), runs ``dvc repro`` there and times it, runs ``dvc repro`` a second
time (it must run nothing), and compares the md5 of every output in the clone's new
``dvc.lock`` with the committed ``dvc.lock``, which came from an earlier clean build. Equal
hashes mean byte-identical tables and figures; ``git status`` of the clone must then be clean.
The report files that hold measured seconds (``TIMED``) are neither DVC outputs nor committed;
this script copies the clone's into ``reports/reference/`` (the committed reference numbers,
written by nothing else). Exit status 1 if a data output differs, the clone's tree is not
clean or the second ``dvc repro`` ran a stage.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml
from machine import load, machine

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "reports/benchmarks/rebuild.json"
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


def outs(lock: Path) -> dict[str, str]:
    """``{output path: md5}`` of every stage in a ``dvc.lock``."""
    stages = yaml.safe_load(lock.read_text())["stages"]
    return {o["path"]: o["md5"] for s in stages.values() for o in s.get("outs", [])}


def repro(clone: Path) -> tuple[float, str]:
    t0 = time.perf_counter()
    proc = subprocess.run(
        ["dvc", "repro"], cwd=clone, check=True, text=True, stdout=subprocess.PIPE
    )
    return round(time.perf_counter() - t0, 1), proc.stdout


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, help="clone here (default: a temporary folder)")
    ap.add_argument("--keep", action="store_true", help="keep the clone")
    args = ap.parse_args()

    start_load = load()
    work = args.workdir or Path(tempfile.mkdtemp(prefix="rebuild-"))
    clone = work / "clone"
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
    head = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=clone, check=True, text=True, stdout=subprocess.PIPE
    ).stdout.strip()
    print(f"fresh clone of {head[:10]} in {clone}; dvc repro ...", flush=True)
    try:
        first_s, _ = repro(clone)
        print(f"first dvc repro: {first_s:.0f} s", flush=True)
        second_s, second_log = repro(clone)
        status = subprocess.run(
            ["dvc", "status"], cwd=clone, check=True, text=True, stdout=subprocess.PIPE
        ).stdout.strip()
        want, got = outs(ROOT / "dvc.lock"), outs(clone / "dvc.lock")
        differ = sorted(p for p in want.keys() | got.keys() if want.get(p) != got.get(p))
        second_ran = "Running stage" in second_log
        git_status = subprocess.run(
            ["git", "status", "--porcelain"],
            cwd=clone,
            check=True,
            text=True,
            stdout=subprocess.PIPE,
        ).stdout.strip()
        for rel in TIMED:
            (REFERENCE / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(clone / "reports" / rel, REFERENCE / rel)
        result = {
            "commit": head,
            "first_repro_s": first_s,
            "second_repro_s": second_s,
            "second_repro_ran_a_stage": second_ran,
            "dvc_status_after": status,
            "outputs_compared": len(want),
            "data_outputs_differing": differ,
            "byte_identical": not differ,
            "git_status_after": git_status,
            "reference_written": [f"reports/reference/{rel}" for rel in TIMED],
            "machine": machine(start_load),
        }
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    print(json.dumps(result, indent=1))
    ok = result["byte_identical"] and not result["git_status_after"] and not second_ran
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
