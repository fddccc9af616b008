"""What a benchmark ran on: CPU count, load average, Python. Every benchmark JSON records it.

The machine is shared, so a figure taken while other jobs ran must be visible as such: the load
average is read at the start and at the end of a run (``machine(start)`` with the first reading).
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def load() -> list[float]:
    """The 1, 5 and 15 minute load averages, rounded."""
    return [round(x, 2) for x in os.getloadavg()]


def machine(load_at_start: list[float] | None = None) -> dict[str, object]:
    """``{cpus, load_avg_start, load_avg_end, python, processor}`` for a benchmark JSON."""
    now = load()
    return {
        "cpus": os.cpu_count(),
        "load_avg_start": load_at_start if load_at_start is not None else now,
        "load_avg_end": now,
        "python": platform.python_version(),
        "processor": platform.machine(),
    }


def pipeline_run(args: list[str], processed: str | Path, reports: str | Path) -> float:
    """Run ``python -m pipeline <args>`` from the project root with outputs under ``processed``
    and ``reports`` (progress lines off); its wall time in seconds. Raises on a failed stage."""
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
    subprocess.run(cmd, cwd=ROOT, check=True)
    return round(time.perf_counter() - t0, 3)
