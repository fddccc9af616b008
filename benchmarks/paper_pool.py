"""Pool the validated Table II of several paper-scale reports -> reports/paper/pooled.{md,json}.

    python benchmarks/paper_pool.py reports/paper/objects reports/paper/rerun

A paper-scale run is too long for one session, so its pairs are reported in parts, each by the
``report`` stage into its own folder (``paths.reports``). This script adds up their validated
successes per planner x condition from each folder's ``metrics.json`` (``success_rate_by_condition``
and ``tasks``; every condition has the same number of tasks, ``tasks / 4``, which is checked)
and writes one pooled table. A pair in two folders is an error unless ``--supersede``: then the
later folder's run of the pair replaces the earlier's, whose counts for the pair are read from
the earlier folder's ``success.md`` (its per-pair table) and taken out of that folder's totals::

    python benchmarks/paper_pool.py --supersede reports/paper/objects reports/paper/rerun \
        reports/paper/rest
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pipeline.report.paper import TABLE_II
from pipeline.vocab import CONDITIONS, PLANNERS

ROOT = Path(__file__).resolve().parent.parent


def counts(folder: Path) -> tuple[list[str], int, dict[str, dict[str, int]]]:
    """(pairs, tasks per condition, {planner: {condition: validated successes}}) of a report."""
    m = json.loads((folder / "metrics.json").read_text())
    if m["tasks"] % len(CONDITIONS):
        sys.exit(f"{folder}/metrics.json: {m['tasks']} tasks is not a multiple of 4 conditions")
    n = m["tasks"] // len(CONDITIONS)
    got: dict[str, dict[str, int]] = {p: {} for p in PLANNERS}
    for key, rate in m["success_rate_by_condition"].items():
        planner, cond = key.split("/")
        k = rate * n
        if abs(k - round(k)) > 0.01:  # rates are rounded to 4 digits: n <= 2,500 is exact
            sys.exit(f"{folder}/metrics.json: {key} = {rate} is not a count of {n} tasks")
        got[planner][cond] = round(k)
    return list(m["available"]), n, got


def pair_counts(folder: Path, pair: str) -> tuple[int, dict[str, dict[str, int]]]:
    """(tasks per condition, {planner: {condition: validated}}) of one pair of a report, from
    the ``## <pair>`` table of its ``success.md`` (rows: condition, then single, dual, auto as
    k/n or ×)."""
    lines = (folder / "success.md").read_text().splitlines()
    if f"## {pair}" not in lines:
        sys.exit(f"{folder}/success.md: no table of {pair}")
    got: dict[str, dict[str, int]] = {p: {} for p in PLANNERS}
    ns = set()
    for line in lines[lines.index(f"## {pair}") + 1 :]:
        if line.startswith("## "):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] not in CONDITIONS:
            continue
        for planner, cell in zip(PLANNERS, cells[1:4], strict=True):
            if cell != "×":
                k, n = cell.split("/")
                got[planner][cells[0]] = int(k)
                ns.add(int(n))
    if len(ns) != 1:
        sys.exit(f"{folder}/success.md: {pair}'s table has no single task count ({sorted(ns)})")
    return ns.pop(), got


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=ROOT / "reports/paper/pooled")
    ap.add_argument(
        "--supersede", action="store_true", help="a later folder's pair replaces an earlier's"
    )
    args = ap.parse_args()
    pairs: dict[str, Path] = {}  # pair -> the folder whose run of it counts
    n_total = 0
    # None where the paper's Table II has x (the single-arm planner across arms)
    pooled = {p: {c: 0 if TABLE_II[c][p] else None for c in CONDITIONS} for p in PLANNERS}
    parts = []

    def add(got: dict[str, dict[str, int]], sign: int) -> None:
        for p in PLANNERS:
            for c, k in got[p].items():
                if pooled[p][c] is not None:
                    pooled[p][c] += sign * k

    for folder in args.folders:
        have, n, got = counts(folder)
        twice = sorted(set(have) & set(pairs))
        if twice and not args.supersede:
            sys.exit(f"{folder}: pairs {twice} are in an earlier folder too; pool disjoint runs")
        for pair in twice:  # the earlier run of the pair no longer counts
            earlier = pairs[pair]
            n_pair, got_pair = pair_counts(earlier, pair)
            add(got_pair, -1)
            n_total -= n_pair
            part = next(q for q in parts if q["folder"] == str(earlier))
            part["superseded"] = [*part.get("superseded", []), pair]
        pairs.update({pair: folder for pair in have})
        n_total += n
        parts.append({"folder": str(folder), "pairs": have, "tasks_per_condition": n})
        add(got, 1)
    rows = []
    for c in CONDITIONS:
        cells = []
        for p in PLANNERS:
            k = pooled[p][c]
            cells.append("×" if k is None else f"{k}/{n_total}")
        for p in PLANNERS:
            paper = TABLE_II[c][p]
            cells.append("×" if paper is None else f"{paper[0]}/{paper[1]}")
        rows.append(f"| {c} | " + " | ".join(cells) + " |")
    md = [
        "# Validated Table II, pooled over paper-scale runs",
        "",
        "Written by `benchmarks/paper_pool.py` from the `metrics.json` of "
        + ", ".join(f"`{f}`" for f in args.folders)
        + f": {len(pairs)} robot × object pairs ({', '.join(sorted(pairs))}), "
        + "".join(
            f"{', '.join(q['superseded'])} of `{q['folder']}` superseded by a later run, "
            for q in parts
            if q.get("superseded")
        )
        + f"{n_total} tasks per condition. A success is a trajectory that passed the independent "
        "validator; each folder's `success.md` has the strata, failure causes and graph-level "
        "counts of its pairs.",
        "",
        "|  | Sgl-arm planner | Dual-arm planner | Auto planner "
        "| Sgl-arm planner (paper) | Dual-arm planner (paper) | Auto planner (paper) |",
        "|---|---|---|---|---|---|---|",
        *rows,
        "",
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".md").write_text("\n".join(md))
    result = {"parts": parts, "tasks_per_condition": n_total, "validated": pooled}
    args.out.with_suffix(".json").write_text(json.dumps(result, indent=2) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
