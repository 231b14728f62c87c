"""The notebooks run top to bottom (nbclient) against the small committed results of
tests/data/results, and are committed without outputs.

The notebooks read their folder from the environment (EHFLS_RESULTS, EHFLS_COMPARISON,
EHFLS_EXPORT), defaulting to the committed results/ folders.
"""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from ehfls_tune.rig.gainfile import load_gain_file

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
DATA = Path(__file__).resolve().parents[1] / "data" / "results"
NAMES = ("pareto_explorer", "controller_comparison")


def _read(name: str):
    return nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)


@pytest.mark.parametrize("name", NAMES)
def test_committed_without_outputs(name):
    nb = _read(name)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and code[0].source.lstrip().startswith("# Parameters")
    for cell in code:
        assert cell.outputs == [] and cell.execution_count is None, cell.source[:60]


def _execute(name: str) -> nbformat.NotebookNode:
    nb = _read(name)
    NotebookClient(
        nb,
        kernel_name="python3",
        timeout=300,
        allow_errors=False,
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    ).execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors, errors
    return nb


def _n_images(nb) -> int:
    return sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.outputs)


def _text(nb) -> str:
    out = []
    for c in nb.cells:
        if c.cell_type == "code":
            for o in c.outputs:
                out.append(o.get("text", "") + o.get("data", {}).get("text/plain", ""))
    return "\n".join(out)


@pytest.mark.slow
def test_pareto_explorer_runs(tmp_path, monkeypatch):
    export = tmp_path / "choice.yaml"
    monkeypatch.setenv("EHFLS_RESULTS", str(DATA / "tiny_pareto"))
    monkeypatch.setenv("EHFLS_EXPORT", str(export))
    nb = _execute("pareto_explorer")
    assert _n_images(nb) >= 2  # the front, the replayed traces
    text = _text(nb)
    assert "knee = trial" in text
    # the knee was exported (it is feasible and certified in the test data) and loads
    g = load_gain_file(export)
    assert g.controller == "rasmc"
    assert g.doc.provenance.study == "tiny_pareto"


@pytest.mark.slow
def test_controller_comparison_runs(monkeypatch):
    monkeypatch.setenv("EHFLS_COMPARISON", str(DATA / "tiny_compare"))
    nb = _execute("controller_comparison")
    # RMSE bars + 3 controllers × 2 disturbances (Figs 5–10 analogue) + tuned errors together
    assert _n_images(nb) == 8
    text = _text(nb)
    assert "ComparisonResults(" in text and "rasmc" in text
