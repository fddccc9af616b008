"""reports/README.md indexes every tracked file under reports/, and names no file that is gone."""

from __future__ import annotations

import fnmatch
import re
import subprocess

from tests.conftest import ROOT

INDEX = ROOT / "reports" / "README.md"


def _indexed() -> list[str]:
    """The first column of the index table: paths or globs, relative to the project root."""
    text = INDEX.read_text()
    m = re.search(r"<!-- index:start -->\n(.*?)<!-- index:end -->", text, re.S)
    assert m, "reports/README.md has no index section"
    return re.findall(r"^\| `(reports/[^`]+)` \|", m.group(1), re.M)


def _tracked() -> list[str]:
    out = subprocess.run(
        ["git", "ls-files", "reports/"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return [p for p in out.splitlines() if (ROOT / p).exists()]


def test_every_tracked_report_file_is_in_the_index():
    entries = _indexed()
    assert len(entries) == len(set(entries)), "an index entry is listed twice"
    missing = [f for f in _tracked() if not any(fnmatch.fnmatchcase(f, e) for e in entries)]
    assert not missing, f"reports/README.md does not index: {', '.join(missing)}"


def test_every_indexed_file_exists():
    tracked = _tracked()
    gone = [e for e in _indexed() if not any(fnmatch.fnmatchcase(f, e) for f in tracked)]
    assert not gone, f"reports/README.md names files that are not in the tree: {', '.join(gone)}"


def test_globs_expand_to_the_files_they_stand_for():
    """``*`` in an entry stays within one folder: ``plans/*_example.png`` is not ``plans/x/y``."""
    for entry in _indexed():
        if "*" in entry:
            for f in _tracked():
                if fnmatch.fnmatchcase(f, entry):
                    assert f.count("/") == entry.count("/"), (entry, f)
