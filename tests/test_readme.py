"""The README's catalogues stay in sync with the code."""

from __future__ import annotations

import re

from pipeline import schemas
from pipeline.registry import COMMANDS
from tests.conftest import ROOT


def _section(name: str) -> str:
    text = (ROOT / "README.md").read_text()
    m = re.search(rf"<!-- {name}:start -->\n(.*?)<!-- {name}:end -->", text, re.S)
    assert m, f"README has no {name} section"
    return m.group(1)


def test_table_catalogue_matches_schemas():
    assert _section("tables").strip() == schemas.markdown_catalogue().strip()


def test_stage_list_matches_registry():
    listed = re.findall(r"^\| `(\w+)` \|", _section("stages"), re.M)
    assert listed == list(COMMANDS)


def _quick_start() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"## Quick start.*?```bash\n(.*?)```", text, re.S)
    assert block, "README has no quick-start block"
    return [line.split("#")[0].strip() for line in block.group(1).splitlines() if line.strip()]


def test_quick_start_installs_from_the_lock_and_ci_runs_it():
    install_run, install_test = _quick_start()
    assert install_run == "pip install -e . -c requirements.lock && dvc repro"
    install, test = (part.strip() for part in install_test.split("&&"))
    ci = [line.split(" #")[0].strip() for line in (ROOT / ".ci/run").read_text().splitlines()]
    assert install in ci and test in ci, "`.ci/run` must run the README's test command as written"
    assert ci.index(install) < ci.index(test)


def test_every_dependency_is_bounded_and_locked_inside_its_range():
    import tomllib

    from packaging.requirements import Requirement

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    lock = dict(
        re.findall(r"^([A-Za-z0-9._\-]+)==(\S+)", (ROOT / "requirements.lock").read_text(), re.M)
    )
    lock = {re.sub(r"[-_.]+", "-", k).lower(): v for k, v in lock.items()}
    requirements = [*project["dependencies"]]
    for extra in project["optional-dependencies"].values():
        requirements += extra
    for line in requirements:
        req = Requirement(line)
        assert any(s.operator in ("<", "<=", "==", "~=") for s in req.specifier), (
            f"{line}: no upper bound"
        )
        assert any(s.operator in (">=", "==", "~=") for s in req.specifier), f"{line}: no lower"
        name = re.sub(r"[-_.]+", "-", req.name).lower()
        assert name in lock, f"{req.name} is not in requirements.lock: refresh the lock"
        assert req.specifier.contains(lock[name]), f"lock has {name}=={lock[name]}, not {line}"
