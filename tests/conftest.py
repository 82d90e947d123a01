"""Shared fixtures.

``executed(stem)`` runs one notebook through papermill (CI executes notebooks) into this test
session's results directory, once, and returns that directory; chapter tests read what the
notebook wrote from there. ``regenerated`` runs every notebook that way and collates the ledger.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SOURCE_DATE_EPOCH", "0")


def execute_notebook(nb: Path, results_dir: Path, **parameters) -> Path:
    """Execute ``nb`` with papermill, writing into ``results_dir``; returns the executed copy."""
    import papermill as pm

    out = Path(results_dir) / "notebooks" / nb.name
    out.parent.mkdir(parents=True, exist_ok=True)
    params = {"results_dir": str(results_dir), "data_dir": str(ROOT / "data"), **parameters}
    pm.execute_notebook(str(nb), str(out), parameters=params, cwd=str(ROOT / "notebooks"),
                        kernel_name="python3", progress_bar=False)
    return out


@pytest.fixture(scope="session")
def session_results(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("results")


@pytest.fixture(scope="session")
def executed(session_results):
    """``executed("03_plate_shear")`` -> results dir after running that notebook (once)."""
    done: set[str] = set()

    def run(stem: str) -> Path:
        if stem not in done:
            nb = ROOT / "notebooks" / f"{stem}.ipynb"
            assert nb.exists(), f"no notebook {nb}"
            execute_notebook(nb, session_results)
            done.add(stem)
        return session_results

    return run


@pytest.fixture(scope="session")
def regenerated(executed, session_results) -> Path:
    """A results directory regenerated from scratch by running every notebook."""
    from gam.ledger import collate

    for nb in NOTEBOOKS:
        executed(nb.stem)
    collate(session_results)
    return session_results


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT
