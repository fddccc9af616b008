"""What every benchmark shares: its config, another checkout's code, one shape of result.

A benchmark script does::

    from harness import Bench, compose, parser

    ap = parser(__doc__)                      # --smoke, --out (and add_before(ap): --before)
    ap.add_argument("--n", type=int, default=20_000)
    bench = Bench("ik", ap.parse_args())      # reads the load average and the commit
    cfg = compose("robot=nextage")            # the typed Config, as the CLI composes it
    bench.write({"nextage": {...}})           # -> reports/benchmarks/ik.json

and writes ``reports/benchmarks/<name>.json`` in one shape::

    {"_machine": {"cpus", "load_avg": {"start": [1, 5, 15 min], "end": [...]}, "python",
                  "platform", "cpu_model"},
     "commit": {"sha": <HEAD of the code measured>, "dirty": <pipeline/, conf/ or
                benchmarks/ differ from it>},
     "args": {<the parsed command line>},
     ...the figures}

The machine is shared, so the CPU count and the load average at the start and at the end of a
run are in every result: a figure taken while other jobs ran shows it. A script that keeps the
entries of earlier runs (``write(..., merge=True)``: other pairs, other labels) keeps them as
they were; ``_machine``, ``commit`` and ``args`` are the last run's, and an entry that needs
its own (each pair of ``offline.py``) carries ``machine(start)`` inside it.

``--smoke`` runs a tiny instance in seconds (``scale=smoke``, a few items) and writes its JSON,
and any Markdown or figure beside it, to ``--out`` or a temporary folder, never over the
committed ``reports/benchmarks/`` files; ``tests/test_benchmarks.py`` runs every script so.
The smoke-scale stage outputs come from :func:`smoke_data`: the folder named by the
``BENCHMARKS_SMOKE_DATA`` environment variable (the test builds it once a session), or built.

Old and new code on the same inputs (an A/B run): ``--before DIR`` (a checkout) or ``--before
REF`` (a git ref, checked out as a temporary worktree by :func:`checkout`), run in a subprocess
with :func:`code_env`: ``PYTHONPATH`` names the checkout, since a script run from another
worktree otherwise imports the editable install (this checkout's code).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
REPORTS = ROOT / "reports/benchmarks"
CODE = ("pipeline", "conf", "benchmarks")  # what a benchmark runs: a change here makes it dirty
SMOKE_ENV = "BENCHMARKS_SMOKE_DATA"
# the smoke-scale outputs (as tests/conftest.py's smoke_data builds them): nextage x ttube
SMOKE = ["robot=nextage", "object=ttube", "scale=smoke", "compute.n_jobs=1"]
SMOKE_STAGES = ("mesh", "grasps", "placements", "poses", "ikcd", "handover", "graph")


# --- config ------------------------------------------------------------------------------------


def compose(*overrides: str) -> Any:
    """The typed :class:`~pipeline.config.Config` that ``python -m pipeline <overrides>``
    composes (Hydra's compose API, structured configs registered)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    from pipeline.config import CONF_DIR, register_configs
    from pipeline.runner import to_config

    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        return to_config(hydra_compose(config_name="config", overrides=list(overrides)))


# --- the machine and the code ------------------------------------------------------------------


def load() -> list[float]:
    """The 1, 5 and 15 minute load averages, rounded."""
    return [round(x, 2) for x in os.getloadavg()]


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what ``platform`` says."""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def machine(load_at_start: list[float] | None = None) -> dict[str, Any]:
    """``{cpus, load_avg: {start, end}, python, platform, cpu_model}``: now is the end."""
    now = load()
    return {
        "cpus": os.cpu_count(),
        "load_avg": {"start": load_at_start if load_at_start is not None else now, "end": now},
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpu_model": cpu_model(),
    }


def commit(src: Path = ROOT) -> dict[str, Any]:
    """``{sha, dirty}`` of checkout ``src``: its HEAD, and whether its code (CODE) differs from
    it. ``sha`` is None outside a git checkout."""

    def git(*a: str) -> str:
        proc = subprocess.run(["git", "-C", str(src), *a], capture_output=True, text=True)
        return proc.stdout.strip() if proc.returncode == 0 else ""

    sha = git("rev-parse", "HEAD") or None
    dirty = bool(git("status", "--porcelain", "--untracked-files=no", "--", *CODE))
    return {"sha": sha, "dirty": dirty}


def code_env(src: Path = ROOT) -> dict[str, str]:
    """The environment that makes a subprocess import checkout ``src``'s ``pipeline``."""
    return {**os.environ, "PYTHONPATH": str(Path(src).resolve())}


def pipeline_run(
    args: list[str],
    processed: str | Path,
    reports: str | Path,
    src: Path = ROOT,
    quiet: bool = False,
) -> float:
    """Run ``python -m pipeline <args>`` with checkout ``src``'s code (from its folder) and
    outputs under ``processed`` and ``reports`` (progress lines off); its wall seconds.
    Raises ``CalledProcessError`` on a failed stage."""
    cmd = [
        sys.executable,
        "-m",
        "pipeline",
        *args,
        f"paths.processed={processed}",
        f"paths.reports={reports}",
        "progress=false",
    ]
    print("$", " ".join(cmd[1:]), flush=True)
    t0 = time.perf_counter()
    out = subprocess.DEVNULL if quiet else None
    subprocess.run(cmd, cwd=src, check=True, env=code_env(src), stdout=out)
    return round(time.perf_counter() - t0, 3)


@contextlib.contextmanager
def checkout(before: str | Path) -> Iterator[Path]:
    """A checkout of ``before``: the folder itself when it is one, else the git ref checked out
    as a temporary worktree of this repository (removed on exit)."""
    path = Path(before)
    if path.is_dir():
        yield path.resolve()
        return
    tmp = Path(tempfile.mkdtemp(prefix="bench-before-")) / "tree"
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet", str(tmp), str(before)],
        check=True,
    )
    try:
        yield tmp
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tmp)])
        shutil.rmtree(tmp.parent, ignore_errors=True)


# --- smoke data --------------------------------------------------------------------------------


def smoke_data(stages: tuple[str, ...] = SMOKE_STAGES) -> Path:
    """A ``paths.processed`` folder with the smoke-scale outputs of ``stages`` (a prefix of
    SMOKE_STAGES) for nextage x ttube: ``$BENCHMARKS_SMOKE_DATA`` when set, else built into a
    temporary folder. Read it; write into a copy."""
    given = os.environ.get(SMOKE_ENV)
    if given:
        return Path(given)
    tmp = Path(tempfile.mkdtemp(prefix="bench-smoke-"))
    for stage in stages:
        extra = ["gripper=robotiq85"] if stage == "grasps" else []
        if stage == "ikcd":
            extra = ["ikcd.grasps_per_chunk=4"]
        pipeline_run([f"stage={stage}", *SMOKE, *extra], tmp / "processed", tmp, quiet=True)
    return tmp / "processed"


def copy_data(processed: Path, to: Path, stages: tuple[str, ...] = SMOKE_STAGES) -> Path:
    """Copy the ``stages`` folders of ``processed`` into ``to`` (made); ``to``."""
    for stage in stages:
        if (processed / stage).is_dir():
            shutil.copytree(processed / stage, to / stage, dirs_exist_ok=True)
    return to


# --- the command line and the result -----------------------------------------------------------


def parser(doc: str | None) -> argparse.ArgumentParser:
    """An argument parser with the options every benchmark has: ``--smoke`` and ``--out``."""
    ap = argparse.ArgumentParser(
        description=(doc or "").split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--smoke",
        action="store_true",
        help="a tiny instance in seconds; the JSON goes to --out or a temporary folder",
    )
    ap.add_argument("--out", type=Path, help="the result JSON (default reports/benchmarks/)")
    return ap


def add_before(ap: argparse.ArgumentParser) -> None:
    """``--before DIR|REF`` (another checkout, or a git ref checked out as a worktree) and
    ``--before-label`` (names its entries)."""
    ap.add_argument("--before", help="a checkout folder or a git ref, measured beside this code")
    ap.add_argument("--before-label", default="", help="names the --before entries")


def _jsonable(value: Any) -> Any:
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


class Bench:
    """One run of benchmark ``name``: the load average at its start, the commit and the
    arguments; :meth:`write` adds the end and the figures. ``path`` is the result JSON:
    ``--out``, else a temporary folder's ``<name>.json`` in smoke mode, else
    ``reports/benchmarks/<name>.json``; :meth:`beside` names files next to it."""

    HEAD = ("_machine", "commit", "args")

    def __init__(self, name: str, args: argparse.Namespace, src: Path = ROOT) -> None:
        self.name, self.args, self.src = name, args, src
        self.start = load()
        self.commit = commit(src)
        self.smoke = bool(getattr(args, "smoke", False))
        out = getattr(args, "out", None)
        if out is not None:
            self.path = Path(out).resolve()
        elif self.smoke:
            self.path = Path(tempfile.mkdtemp(prefix=f"bench-{name}-")) / f"{name}.json"
        else:
            self.path = REPORTS / f"{name}.json"

    def beside(self, suffix: str) -> Path:
        """The file named like the result with another suffix (``.md``, ``.png``)."""
        return self.path.with_suffix(suffix)

    def previous(self) -> dict[str, Any]:
        """The figures the result file holds now (none in smoke mode or without the file)."""
        if self.smoke or not self.path.is_file():
            return {}
        old = json.loads(self.path.read_text())
        return {k: v for k, v in old.items() if k not in self.HEAD}

    def document(self, figures: dict[str, Any], merge: bool = False) -> dict[str, Any]:
        """The result in its one shape; ``merge``: over the figures the file holds now."""
        body = {**self.previous(), **figures} if merge else dict(figures)
        for key in self.HEAD:
            body.pop(key, None)
        return {
            "_machine": machine(self.start),
            "commit": self.commit,
            "args": _jsonable(vars(self.args)),
            **body,
        }

    def write(self, figures: dict[str, Any], merge: bool = False) -> dict[str, Any]:
        """Write the result JSON (atomically); the document written."""
        doc = self.document(figures, merge)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(doc, indent=1, sort_keys=True, default=str) + "\n")
        tmp.replace(self.path)
        print(f"wrote {self.path}", flush=True)
        return doc
