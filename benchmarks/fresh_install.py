"""A fresh install **without** the lock, as a new release would meet it -> fresh_install.json.

``python benchmarks/fresh_install.py`` clones the committed HEAD into a scratch folder, makes a
new virtual environment, installs ``-e '.[test,dev]'`` *without* ``requirements.lock`` (so pip
takes the newest releases ``pyproject.toml`` allows), then in the clone:

1. ``python -m pipeline stage=make_objects`` (rewrites ``data/raw/objects/*.stl``) and checks
   that the clone's objects are still byte-identical to the committed ones;
2. the fast tests (``pytest -m "not slow"``).

It writes what was installed, which versions differ from the lock and what failed to
``reports/benchmarks/fresh_install.json``. CI installs from the lock and does not run this: it
is how we learn of the next breaking release before users do. ``--resolution lowest-direct``
installs the *lowest* versions the bounds allow instead (with uv), which tests the lower bounds.
Exit status 1 if any step failed.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import load, machine

ROOT = Path(__file__).resolve().parent.parent
OUT_DIR = ROOT / "reports/benchmarks"
TAIL = 60  # lines of output kept for a failed step


def norm(name: str) -> str:
    """A distribution name as pip compares them (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def pinned(text: str) -> dict[str, str]:
    """``{name: version}`` of the ``name==version`` lines of a lock or ``pip freeze`` output."""
    found = re.findall(r"^([A-Za-z0-9][A-Za-z0-9._\-]*)==(\S+)", text, flags=re.M)
    return {norm(name): version for name, version in found}


def step(name: str, cmd: list[str], cwd: Path, log: list[dict]) -> subprocess.CompletedProcess:
    """Run one step, record its command, exit code, seconds and (on failure) its output's tail."""
    print(f"[fresh_install] {name}: {' '.join(cmd)}", flush=True)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    entry = {
        "step": name,
        "cmd": " ".join(cmd),
        "returncode": proc.returncode,
        "seconds": round(time.perf_counter() - t0, 1),
    }
    if proc.returncode != 0:
        entry["output_tail"] = proc.stdout.splitlines()[-TAIL:]
        print("\n".join(entry["output_tail"]), flush=True)
    print(f"[fresh_install] {name}: exit {proc.returncode} in {entry['seconds']} s", flush=True)
    log.append(entry)
    return proc


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, help="work here (default: a temporary folder)")
    ap.add_argument("--keep", action="store_true", help="keep the clone and the venv")
    ap.add_argument(
        "--resolution",
        choices=("highest", "lowest-direct"),
        default="highest",
        help="newest allowed releases (pip, the default) or the lowest ones (uv)",
    )
    ap.add_argument("--tests", default="not slow", help="pytest -m expression (default: fast)")
    args = ap.parse_args()

    start_load = load()
    work = args.workdir or Path(tempfile.mkdtemp(prefix="fresh-install-"))
    clone, venv = work / "clone", work / "venv"
    log: list[dict] = []
    try:
        subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=clone, check=True, text=True, stdout=subprocess.PIPE
        ).stdout.strip()
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        py = str(venv / "bin/python")
        if args.resolution == "highest":
            install = [py, "-m", "pip", "install", "-e", ".[test,dev]"]
        else:
            subprocess.run([py, "-m", "pip", "install", "-q", "uv"], check=True)
            uv = [py, "-m", "uv", "pip", "install", "--python", py]
            install = [*uv, "--resolution", "lowest-direct", "-e", ".[test,dev]"]
        installed_ok = step("install", install, clone, log).returncode == 0
        freeze = subprocess.run(
            [py, "-m", "pip", "freeze", "--exclude-editable"], text=True, stdout=subprocess.PIPE
        ).stdout
        have, lock = pinned(freeze), pinned((clone / "requirements.lock").read_text())
        if installed_ok:
            step("make_objects", [py, "-m", "pipeline", "stage=make_objects"], clone, log)
            changed = subprocess.run(
                ["git", "status", "--porcelain", "data/raw/objects"],
                cwd=clone,
                text=True,
                stdout=subprocess.PIPE,
            ).stdout.split()[1::2]
            log.append(
                {"step": "objects_identical", "returncode": int(bool(changed)), "changed": changed}
            )
            step(
                "pytest",
                [
                    py,
                    "-m",
                    "pytest",
                    "-q",
                    "-x",
                    "--tb=short",
                    "-m",
                    args.tests,
                    "-p",
                    "no:cacheprovider",
                ],
                clone,
                log,
            )
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)

    failed = [e["step"] for e in log if e["returncode"] != 0]
    result = {
        "commit": head,
        "resolution": args.resolution,
        "ok": not failed,
        "failed_steps": failed,
        "steps": log,
        "installed": dict(sorted(have.items())),
        "differs_from_lock": {
            name: {"lock": lock.get(name), "installed": version}
            for name, version in sorted(have.items())
            if lock.get(name) != version
        },
        "machine": machine(start_load),
    }
    suffix = "" if args.resolution == "highest" else f"_{args.resolution.replace('-', '_')}"
    out = OUT_DIR / f"fresh_install{suffix}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    print(f"[fresh_install] {'ok' if not failed else 'FAILED: ' + ', '.join(failed)} -> {out}")
    return 0 if not failed else 1


if __name__ == "__main__":
    sys.exit(main())
