"""The README's catalogues stay in sync with the code."""

from __future__ import annotations

import re

from pipeline import schemas
from pipeline.stages import STAGES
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
    assert listed == list(STAGES)
