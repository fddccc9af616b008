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
Exit status 1 if any step failed. ``--smoke``: no new venv and no install (this interpreter,
the clone's code by ``PYTHONPATH``), ``make_objects`` of the drill and the fast tests of
``tests/test_io.py``: the steps and their checks, in seconds.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from harness import ROOT, Bench, code_env, commit, parser

TAIL = 60  # lines of output kept for a failed step


def norm(name: str) -> str:
    """A distribution name as pip compares them (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def pinned(text: str) -> dict[str, str]:
    """``{name: version}`` of the ``name==version`` lines of a lock or ``pip freeze`` output."""
    found = re.findall(r"^([A-Za-z0-9][A-Za-z0-9._\-]*)==(\S+)", text, flags=re.M)
    return {norm(name): version for name, version in found}


def step(
    name: str, cmd: list[str], cwd: Path, log: list[dict], env: dict | None = None
) -> subprocess.CompletedProcess:
    """Run one step, record its command, exit code, seconds and (on failure) its output's tail."""
    print(f"[fresh_install] {name}: {' '.join(cmd)}", flush=True)
    t0 = time.perf_counter()
    out, err = subprocess.PIPE, subprocess.STDOUT
    proc = subprocess.run(cmd, cwd=cwd, text=True, stdout=out, stderr=err, env=env)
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


def new_venv(venv: Path, resolution: str) -> tuple[str, list[str]]:
    """Make the virtual environment; its python and the command that installs the clone."""
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = str(venv / "bin/python")
    if resolution == "highest":
        return py, [py, "-m", "pip", "install", "-e", ".[test,dev]"]
    subprocess.run([py, "-m", "pip", "install", "-q", "uv"], check=True)
    uv = [py, "-m", "uv", "pip", "install", "--python", py]
    return py, [*uv, "--resolution", "lowest-direct", "-e", ".[test,dev]"]


def main() -> int:
    ap = parser(__doc__)
    ap.add_argument("--workdir", type=Path, help="work here (default: a temporary folder)")
    ap.add_argument("--keep", action="store_true", help="keep the clone and the venv")
    ap.add_argument(
        "--resolution",
        choices=("highest", "lowest-direct"),
        default="highest",
        help="newest allowed releases (pip, the default) or the lowest ones (uv)",
    )
    ap.add_argument("--tests", default="not slow", help="pytest -m expression (default: fast)")
    ap.add_argument("--test-paths", nargs="*", default=[], help="pytest paths (default: all)")
    ap.add_argument("--objects", nargs="*", default=[], help="make_objects of these (all)")
    args = ap.parse_args()
    if args.smoke:
        args.test_paths, args.objects = ["tests/test_io.py"], ["drill"]
    suffix = "" if args.resolution == "highest" else f"_{args.resolution.replace('-', '_')}"
    bench = Bench(f"fresh_install{suffix}", args)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="fresh-install-"))
    clone, venv = work / "clone", work / "venv"
    log: list[dict] = []
    try:
        subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
        bench.commit = commit(clone)  # the clone's code: the committed HEAD
        env = None  # the new venv's python imports its editable install, the clone
        if args.smoke:  # this interpreter, the clone's code: no install
            py, env = sys.executable, code_env(clone)
            install = [py, "-c", "import pipeline; print(pipeline.__file__)"]
        else:
            py, install = new_venv(venv, args.resolution)
        installed_ok = step("install", install, clone, log, env).returncode == 0
        freeze = subprocess.run(
            [py, "-m", "pip", "freeze", "--exclude-editable"], text=True, stdout=subprocess.PIPE
        ).stdout
        have, lock = pinned(freeze), pinned((clone / "requirements.lock").read_text())
        if installed_ok:
            objects = [f"object={o}" for o in args.objects] or [""]
            for obj in objects:
                cmd = [py, "-m", "pipeline", "stage=make_objects", *([obj] if obj else [])]
                step("make_objects", cmd, clone, log, env)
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
                    *args.test_paths,
                ],
                clone,
                log,
                env,
            )
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)

    failed = [e["step"] for e in log if e["returncode"] != 0]
    result = {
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
    }
    bench.write(result)
    print(f"[fresh_install] {'ok' if not failed else 'FAILED: ' + ', '.join(failed)}")
    return 0 if not failed else 1


if __name__ == "__main__":
    sys.exit(main())
