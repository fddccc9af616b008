"""notebooks/analysis.ipynb runs top to bottom on the smoke dataset's outputs."""

from __future__ import annotations

import nbformat
import pytest
from nbclient import NotebookClient

from tests.conftest import ROOT, ensure_queries


@pytest.fixture(scope="module")
def smoke_outputs(smoke_data):
    tmp, _ = smoke_data
    ensure_queries(tmp)
    return tmp


def test_notebook_executes_and_draws_the_figures(smoke_outputs, monkeypatch):
    monkeypatch.setenv("PIPELINE_PROCESSED", str(smoke_outputs / "processed"))
    monkeypatch.setenv("PIPELINE_REPORTS", str(smoke_outputs / "reports"))
    nb = nbformat.read(ROOT / "notebooks" / "analysis.ipynb", as_version=4)
    client = NotebookClient(
        nb,
        timeout=180,
        kernel_name="python3",
        resources={"metadata": {"path": str(ROOT / "notebooks")}},
    )
    client.execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 4  # success, online, offline, counts
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert str(smoke_outputs / "processed") in text and "12 tasks over 1 robot x object" in text
    # one pair of the dataset's 15: the notebook says so, and names what it lacks
    assert "WARNING: reads 1 of the dataset's 15 robot x object pairs" in text
    assert "hrp5p/drill" in text
    table2 = next(o for o in outputs if "paper auto" in str(o.get("data", {})))
    assert "paper single" in str(table2["data"])


def test_the_readme_command_for_the_notebook_is_installed():
    """``jupyter execute`` (nbclient, in the test extra and the lock) is what the README says."""
    import shutil

    assert shutil.which("jupyter-execute") is not None
    assert "jupyter execute" in (ROOT / "README.md").read_text()
