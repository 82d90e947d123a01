"""The notebooks as a user meets them: stored clean, parameterised, executed by papermill,
and the committed tables and ledger equal to what they regenerate."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conftest import NOTEBOOKS, ROOT

COMMITTED = ["tables", "ledger"]


def _cells(nb: Path):
    return json.loads(nb.read_text())["cells"]


def test_there_are_notebooks():
    assert NOTEBOOKS, "no notebooks/NN_*.ipynb found"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_stored_without_outputs(nb):
    for cell in _cells(nb):
        if cell["cell_type"] == "code":
            assert not cell.get("outputs"), f"{nb.name}: a code cell carries outputs"
            assert cell.get("execution_count") is None, f"{nb.name}: execution counts stored"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_has_parameters_cell(nb):
    tagged = [c for c in _cells(nb) if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, f"{nb.name}: needs exactly one cell tagged 'parameters'"
    src = "".join(tagged[0]["source"])
    assert "results_dir" in src and "data_dir" in src, f"{nb.name}: parameters need results_dir, data_dir"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_stays_thin(nb):
    """Narrative, parameters, calls into gam and plots: no algorithm code in notebooks."""
    for cell in _cells(nb):
        if cell["cell_type"] != "code":
            continue
        src = "".join(cell["source"])
        assert "\ndef " not in "\n" + src and "\nclass " not in "\n" + src, (
            f"{nb.name}: define functions in gam, not in the notebook:\n{src[:200]}")


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_executed(regenerated, nb):
    out = regenerated / "notebooks" / nb.name
    assert out.exists()
    assert (regenerated / "ledger" / f"{nb.stem}.csv").exists(), f"{nb.name} wrote no ledger part"


def _files(base: Path, sub: str) -> dict[str, bytes]:
    d = base / sub
    return {str(p.relative_to(base)): p.read_bytes() for p in sorted(d.rglob("*.csv"))} if d.exists() else {}


@pytest.mark.parametrize("sub", COMMITTED)
def test_committed_results_are_current(regenerated, sub):
    """Committed tables and ledger equal the regenerated ones byte for byte (`make all` to refresh)."""
    committed, fresh = _files(ROOT / "results", sub), _files(regenerated, sub)
    assert sorted(committed) == sorted(fresh), "committed and regenerated file sets differ; run make all"
    stale = [k for k in fresh if committed[k] != fresh[k]]
    assert not stale, f"stale committed results (run make all and commit): {stale}"


def test_committed_ledger_is_current(regenerated):
    for name in ("ledger.csv", "ledger.md"):
        assert (ROOT / "results" / name).read_bytes() == (regenerated / name).read_bytes(), (
            f"results/{name} is stale; run make all and commit")


def test_ledger_statuses_are_valid(regenerated):
    import pandas as pd

    from gam.ledger import STATUSES

    df = pd.read_csv(regenerated / "ledger.csv", keep_default_na=False)
    assert len(df) > 0
    assert set(df["status"]) <= set(STATUSES)
    assert not df["id"].duplicated().any(), "a thesis claim appears twice in the ledger"
    assert (df.loc[df["status"] != "reproduced", "note"].str.len() > 0).all()
