"""``dvc.yaml`` sees what every stage uses: its code (the import closure), its parameters.

A stage's code dependencies are derived from the imports of ``pipeline/stages/<stage>.py``
followed through ``pipeline.*`` (static analysis, function-level imports included). Left out on
purpose: ``pipeline/config.py`` (types only; the values are ``params:``), the entry point and the
registry (``__main__``, ``runner``, ``names``, ``registry``: dispatch, the same for every stage).
A package folder the stage imports wholly is listed as the folder (:func:`code_dep_list`).
Its parameters are the config sections its code reads (``cfg.<section>``): each must be a
``params:`` entry of the file that holds the values.
"""

from __future__ import annotations

import importlib
import re
import subprocess
from functools import cache

import pytest
import yaml

from pipeline.registry import STAGES
from pipeline.runner import build_stages
from tests.conftest import ROOT, imports_of, module_file

DISPATCH = {"pipeline", "pipeline.config", "pipeline.__main__", "pipeline.runner"}
DISPATCH |= {"pipeline.cli", "pipeline.registry"}
# config sections whose values live in a params file, and that file
SECTION_FILES = {"scale": "conf/scale/default.yaml", "motion": "conf/motion/default.yaml"}
SECTION_FILES["scene"] = "conf/scene/empty.yaml"  # the default cell (the queries' scene)
STAGE_SECTIONS = {"task": "plan"}  # section -> conf/stage/<name>.yaml, where they differ
IGNORED = {"paths", "compute", "progress", "dataset", "robot", "object", "gripper", "stage"}
IGNORED |= {"name", "urdf"}  # fields of a RobotConfig that robots.py calls `cfg`


@cache
def closure(module: str) -> frozenset[str]:
    todo, seen = [module], set()
    while todo:
        m = todo.pop()
        if m in seen or m in DISPATCH:
            continue
        seen.add(m)
        path = module_file(m)
        assert path is not None, m
        todo += sorted(imports_of(path) - seen)
    return frozenset(seen)


def closure_files(stage: str) -> set[str]:
    files = {module_file(m) for m in closure(STAGES[stage].module)}
    return {p.relative_to(ROOT).as_posix() for p in files if p is not None}


def package_files(package: str) -> set[str]:
    """Every ``.py`` file under ``package`` (a folder of ``pipeline/``), subpackages included."""
    return {p.relative_to(ROOT).as_posix() for p in (ROOT / package).rglob("*.py")}


def code_dep_list(stage: str) -> list[str]:
    """A stage's code deps as dvc.yaml lists them: a package folder whose every file (its
    subpackages' too) is in the import closure is one dep (one line of dvc.lock instead of one
    per file: DVC rewrites the lock after every stage), the other files one each; packages and
    their files first, then ``pipeline/*.py``."""
    files = closure_files(stage)
    folders = sorted({f.rsplit("/", 1)[0] for f in files if f.count("/") > 1})
    whole = [d for d in folders if package_files(d) <= files]
    whole = [d for d in whole if not any(d.startswith(w + "/") for w in whole)]
    rest = [f for f in files if not any(f.startswith(w + "/") for w in whole)]
    return sorted([*whole, *rest], key=lambda p: (p.count("/") == 1, p))


@cache
def dvc_stages() -> dict:
    return yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"]


def stage_body(stage: str) -> dict:
    """A stage's fields (under ``do:`` for a ``foreach`` stage)."""
    body = dvc_stages()[stage]
    return body.get("do", body)


def code_deps(stage: str) -> list[str]:
    deps = stage_body(stage)["deps"]
    return [d for d in deps if d.startswith("pipeline")]


def covered(path: str, deps: list[str]) -> bool:
    return any(path == d or path.startswith(d.rstrip("/") + "/") for d in deps)


def test_dvc_stages_are_the_registry_stages():
    assert list(dvc_stages()) == list(STAGES)


@pytest.mark.parametrize("stage", list(STAGES))
def test_code_deps_cover_the_import_closure(stage):
    deps = code_deps(stage)
    missing = sorted(f for f in closure_files(stage) if not covered(f, deps))
    assert not missing, f"dvc.yaml stage {stage} misses deps: {missing}"
    files = closure_files(stage)
    stale = [d for d in deps if not any(covered(f, [d]) for f in files)]
    assert not stale, f"dvc.yaml stage {stage} lists code it does not import: {stale}"
    partial = [d for d in deps if not d.endswith(".py") and not package_files(d) <= files]
    assert not partial, f"dvc.yaml stage {stage}: folders it imports only part of: {partial}"
    assert "pipeline/config.py" not in deps  # types only: parameter values are params
    want = code_dep_list(stage)
    assert deps == want, f"dvc.yaml stage {stage}: list its code deps as\n- " + "\n- ".join(want)


def sections_read(stage: str) -> set[str]:
    """Config sections the stage's code reads (``cfg.<section>``), values in params files."""
    text = "\n".join((ROOT / f).read_text() for f in sorted(closure_files(stage)))
    found = set(re.findall(r"\bcfg\.(\w+)\b", text))
    return found - IGNORED


def params_of(stage: str) -> dict[str, object]:
    out: dict[str, object] = {}
    for entry in stage_body(stage).get("params", []):
        if isinstance(entry, dict):
            out.update(entry)
        else:
            out.setdefault("params.yaml", []).append(entry)  # type: ignore[union-attr]
    return out


@pytest.mark.parametrize("stage", list(STAGES))
def test_params_cover_the_sections_the_stage_reads(stage):
    params = params_of(stage)
    assert f"conf/stage/{stage}.yaml" in params, f"{stage}: its own parameters are not params"
    for section in sorted(sections_read(stage)):
        if section == "seed":
            assert "seed" in (params.get("conf/config.yaml") or []), f"{stage} reads cfg.seed"
            continue
        path = (
            SECTION_FILES.get(section) or f"conf/stage/{STAGE_SECTIONS.get(section, section)}.yaml"
        )
        assert (ROOT / path).is_file(), f"{stage} reads cfg.{section}: no {path}"
        assert path in params, f"dvc.yaml stage {stage} reads cfg.{section}: add params {path}"
    assert not any(d.startswith("conf/stage/") for d in stage_body(stage)["deps"])


def _vars() -> dict:
    doc = yaml.safe_load((ROOT / "dvc.yaml").read_text())
    return {k: v for entry in doc["vars"] if isinstance(entry, dict) for k, v in entry.items()}


def _dataset() -> dict:
    return yaml.safe_load((ROOT / "conf/config.yaml").read_text())["dataset"]


def test_robot_gripper_vars_match_the_robot_configs():
    robots = _vars()["robots"]
    for name, entry in robots.items():
        assert entry["name"] == name
        cfg = yaml.safe_load((ROOT / "conf/robot" / f"{name}.yaml").read_text())
        chosen = [d for d in cfg["defaults"] if isinstance(d, dict)]
        assert chosen == [{"override /gripper@_global_.gripper": entry["gripper"]}], entry
    assert list(robots) == _dataset()["robots"]


def test_pairs_are_the_dataset_robots_by_objects():
    v, dataset = _vars(), _dataset()
    want = {
        f"{r}-{o}": {"robot": v["robots"][r], "object": o}
        for r in dataset["robots"]
        for o in dataset["objects"]
    }
    assert v["pairs"] == want and list(v["pairs"]) == list(want)


def test_stage_names_carry_the_robot_and_object_names():
    """``dvc stage list`` names (ikcd@nextage-ttube), in build order, as the runner counts them."""
    listed = subprocess.run(
        ["dvc", "stage", "list", "--name-only"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    assert listed == build_stages(ROOT / "dvc.yaml")
    dataset = _dataset()
    for stage, c in STAGES.items():
        rows = [n.partition("@")[2] for n in listed if n.startswith(f"{stage}@")]
        if stage in ONE_PROCESS:
            assert stage in listed and not rows, stage
        elif c.axes == ("robot", "object"):
            assert rows == [f"{r}-{o}" for r in dataset["robots"] for o in dataset["objects"]]
    assert "ikcd@nextage-ttube" in listed and "render" in listed and "report" in listed


# the cheap stages: one DVC stage (one process) for every name of the dataset, outputs listed
# per name (DVC owns and removes exactly these folders, never a user's own object's)
ONE_PROCESS = {
    "mesh": "data/processed/mesh/{object}",
    "placements": "data/processed/placements/{object}",
    "grasps": "data/processed/grasps/{gripper}/{object}",
    "poses": "data/processed/poses/{robot}/{object}",
    "graph": "data/processed/graph/{robot}/{object}",
    "execution": "data/processed/execution/{robot}/{object}",
    "render": "reports/figures/plans/{robot}_ttube_example.{ext}",
}


@pytest.mark.parametrize("stage", sorted(ONE_PROCESS))
def test_one_process_stages_list_an_output_per_name_of_the_dataset(stage):
    dataset, robots = _dataset(), _vars()["robots"]
    body = dvc_stages()[stage]
    assert "foreach" not in body and "matrix" not in body
    assert body["cmd"].split()[:4] == ["python", "-m", "pipeline", f"stage={stage}"]
    assert not any(a in body["cmd"] for a in ("robot=", "gripper=")), body["cmd"]
    grid = [
        {"robot": r, "object": o, "gripper": g, "ext": e}
        for r in dataset["robots"]
        for o in dataset["objects"]
        for g in dataset["grippers"]
        for e in ("png", "gif")
        if stage not in ("poses", "graph", "execution") or g == robots[r]["gripper"]
    ]
    if stage == "render":
        grid = [row for row in grid if row["object"] == "ttube"]
    want = {ONE_PROCESS[stage].format(**row) for row in grid}
    outs = [next(iter(o)) if isinstance(o, dict) else o for o in body["outs"]]
    assert sorted(outs) == sorted(want), stage
    deps = set(body["deps"])
    # every output folder a run reads is a dependency (the stage upstream, per name)
    for path in outs:
        parts = path.split("/")
        if stage == "placements":
            assert f"data/processed/mesh/{parts[3]}" in deps
        if stage == "poses":
            grip = robots[parts[3]]["gripper"]
            assert {f"data/processed/placements/{parts[4]}", f"conf/robot/{parts[3]}.yaml"} <= deps
            assert f"data/processed/grasps/{grip}/{parts[4]}" in deps
        if stage == "graph":
            pair = "/".join(parts[3:5])
            assert {f"data/processed/ikcd/{pair}", f"data/processed/handover/{pair}"} <= deps
        if stage == "execution":
            grip = robots[parts[3]]["gripper"]
            assert f"data/processed/queries/{'/'.join(parts[3:5])}" in deps
            assert {f"conf/robot/{parts[3]}.yaml", f"conf/gripper/{grip}.yaml"} <= deps


def _outs_and_deps() -> set[str]:
    paths = set()
    for body in dvc_stages().values():
        body = body.get("do", body)
        for field in ("deps", "outs", "metrics", "plots"):
            for entry in body.get(field, []):
                paths.add(next(iter(entry)) if isinstance(entry, dict) else entry)
    return paths


def test_wall_times_are_neither_dvc_outputs_nor_committed(monkeypatch):
    """A rebuild leaves ``git status`` clean: every DVC output and dependency hash in dvc.lock is
    the same on every build, so nothing holding wall times is one; those files are git-ignored,
    not tracked, and their reference copies are committed in reports/reference/."""
    from pipeline.stages.report import TIMED_FILES

    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    assert importlib.import_module("rebuild").TIMED == TIMED_FILES
    timed = [f"reports/{rel}" for rel in TIMED_FILES]
    paths = _outs_and_deps()
    assert not [p for p in paths if p in timed or p.startswith("reports/timings")], paths
    probe = [*timed, "reports/timings/mesh/ttube.json", "reports/timings/queries/x/y.parquet"]
    ignored = subprocess.run(
        ["git", "check-ignore", "--no-index", *probe], cwd=ROOT, capture_output=True, text=True
    ).stdout.split()
    assert ignored == probe
    tracked = subprocess.run(
        ["git", "ls-files", "reports"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    assert not [p for p in tracked if p in timed or p.startswith("reports/timings/")]
    assert {f"reports/reference/{rel}" for rel in TIMED_FILES} <= set(tracked)
    # the committed report outputs of dvc.yaml are not git-ignored (they are committed)
    report_outs = [p for p in paths if p.startswith("reports/") and "." in p.rsplit("/", 1)[-1]]
    kept = subprocess.run(
        ["git", "check-ignore", "--no-index", *report_outs],
        cwd=ROOT,
        capture_output=True,
        text=True,
    ).stdout.split()
    assert not kept, f"DVC outputs under reports/ that git ignores: {kept}"


def test_closure_follows_function_level_imports_and_packages():
    files = closure_files("queries")
    assert "pipeline/motion/replanning.py" in files and "pipeline/motion/__init__.py" in files
    assert "pipeline/regrasp/search.py" in files
    assert not any(f.startswith("pipeline/regrasp") for f in closure_files("ikcd"))


@pytest.mark.slow
def test_dvc_params_diff_shows_a_changed_parameter(tmp_path):
    import subprocess

    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    subprocess.run(["git", "-C", str(clone), "checkout", "-q", "-B", "t"], check=True)
    path = clone / "conf/stage/ikcd.yaml"
    path.write_text(path.read_text().replace("lift_m: 0.05", "lift_m: 0.07"))
    r = subprocess.run(
        ["dvc", "params", "diff"], cwd=clone, capture_output=True, text=True, check=True
    )
    assert re.search(r"conf/stage/ikcd\.yaml\s+lift_m\s+0\.05\s+0\.07", r.stdout), r.stdout


def test_the_lock_is_current():
    """``dvc status`` finds no stage whose code, inputs or parameters changed since
    ``dvc.lock`` was written: a change that affects a stage comes with a refreshed lock
    (``dvc repro``), so a fresh clone's ``dvc repro`` reruns nothing it need not. Outputs that
    are merely absent (a fresh clone has no ``data/processed/``) are not counted."""
    import json
    import shutil

    dvc = shutil.which("dvc")
    if dvc is None:
        pytest.skip("dvc is not installed")
    r = subprocess.run(
        # dvc.yaml only: an experiment's generated pipeline (experiments/) has its own lock
        [dvc, "status", "--json", "dvc.yaml"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    # an upstream stage's output that is not built yet (a fresh clone) is a "deleted" dep
    built = {
        o["path"]
        for body in yaml.safe_load((ROOT / "dvc.lock").read_text())["stages"].values()
        for o in body.get("outs", [])
    }

    def unbuilt(path: str) -> bool:  # an output, or a folder of outputs (report's queries/)
        return path in built or any(o.startswith(path.rstrip("/") + "/") for o in built)

    stale: dict[str, list[str]] = {}
    for stage, entries in json.loads(r.stdout or "{}").items():
        for entry in entries:
            if isinstance(entry, dict):
                for kind in ("changed deps", "changed params"):
                    changed = entry.get(kind, {})
                    stale.setdefault(stage, []).extend(
                        p for p, how in changed.items() if not (how == "deleted" and unbuilt(p))
                    )
    stale = {s: files for s, files in stale.items() if files}
    assert not stale, (
        f"dvc.lock is stale for {len(stale)} stage(s), e.g. {next(iter(stale.items()))}: "
        "run `dvc repro` and commit dvc.lock"
    )
