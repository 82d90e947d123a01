"""Shared fixtures.

``executed(stem)`` runs one notebook through papermill (CI executes notebooks) into this test
session's results directory, once, and returns that directory; chapter tests read what the
notebook wrote from there. ``regenerated`` runs every notebook that way and collates the ledger.
``on_user_inputs(stem)`` runs one on a user's own files (tests/user_inputs.py) and
``emulated_campaign`` notebook 05 on what notebook 06 emulated there, each once per test run,
for every module that checks something of that run.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
#: The notebooks with the longest thesis-input runs, longest first (papermill's recorded
#: durations of `make all`, 2026-12-17: 03 52 s, 02 36 s, 08 34 s, 07 19 s, 06 17 s, 05 14 s,
#: 04 10 s, 01 8 s). ``regenerated`` runs them in this order, so the two xdist workers that
#: share the executions finish together instead of one waiting for the other's last long
#: notebook; only the order depends on it (a notebook not named here runs last).
LONGEST_NOTEBOOKS_FIRST = ("03_plate_shear", "02_grasp_wrench_space", "08_robustness",
                           "07_design_space", "06_machine_emulator", "05_placement")


def _longest_first(notebooks: list[Path]) -> list[Path]:
    order = {stem: i for i, stem in enumerate(LONGEST_NOTEBOOKS_FIRST)}
    return sorted(notebooks, key=lambda nb: order.get(nb.stem, len(order)))

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SOURCE_DATE_EPOCH", "0")
# The kernels show tables in full, as `make notebooks` runs them (mk/ipython: pandas options).
os.environ.setdefault("IPYTHONDIR", str(ROOT / "mk" / "ipython"))
# One BLAS thread per process (read when numpy/scipy load OpenBLAS, after this line; the
# subprocesses and notebook kernels the tests start inherit it): the tests run as two xdist
# workers on two cores, and each worker's second OpenBLAS thread only competes with the other
# worker (measured: a sixth less CPU for the same plate/hull tests, a quarter less wall time).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def execute_notebook(nb: Path, results_dir: Path, **parameters) -> Path:
    """Execute ``nb`` with papermill, writing into ``results_dir``; returns the executed copy."""
    import papermill as pm

    out = Path(results_dir) / "notebooks" / nb.name
    out.parent.mkdir(parents=True, exist_ok=True)
    params = {"results_dir": str(results_dir), "data_dir": str(ROOT / "data"), **parameters}
    pm.execute_notebook(str(nb), str(out), parameters=params, cwd=str(ROOT / "notebooks"),
                        kernel_name="python3", progress_bar=False)
    return out


@contextlib.contextmanager
def _locked(path: Path):
    """An exclusive lock on ``path`` (created), held for the block: pytest-xdist's workers share
    the executed notebooks, and the first to ask runs each one."""
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


@pytest.fixture(scope="session")
def session_results(tmp_path_factory) -> Path:
    """The results directory of this test run, shared by every xdist worker."""
    base = tmp_path_factory.getbasetemp()
    shared = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    out = shared / "shared-results"
    out.mkdir(exist_ok=True)
    return out


@pytest.fixture(scope="session")
def executed(session_results):
    """``executed("03_plate_shear")`` -> results dir after running that notebook (once per test
    run, whichever worker asks first)."""

    def run(stem: str) -> Path:
        nb = ROOT / "notebooks" / f"{stem}.ipynb"
        assert nb.exists(), f"no notebook {nb}"
        done = session_results / f".{stem}.done"
        with _locked(session_results / f".{stem}.lock"):
            if not done.exists():
                execute_notebook(nb, session_results)
                done.touch()
        return session_results

    return run


def _run_free_notebooks(session_results: Path) -> None:
    """Execute, once, every notebook that no other xdist worker is executing right now, skipping
    (not waiting for) those whose lock is held: two workers that both need every notebook share
    the executions instead of one waiting while the other runs them one after another. The
    longest first (:data:`LONGEST_NOTEBOOKS_FIRST`), so neither worker ends on a long one."""
    for nb in _longest_first(NOTEBOOKS):
        done = session_results / f".{nb.stem}.done"
        if done.exists():
            continue
        with open(session_results / f".{nb.stem}.lock", "a") as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                continue                     # another worker runs it; `executed` waits below
            try:
                if not done.exists():
                    execute_notebook(nb, session_results)
                    done.touch()
            finally:
                fcntl.flock(f, fcntl.LOCK_UN)


@pytest.fixture(scope="session")
def regenerated(executed, session_results) -> Path:
    """A results directory regenerated from scratch by running every notebook."""
    from gam.ledger import collate

    _run_free_notebooks(session_results)
    for nb in NOTEBOOKS:
        executed(nb.stem)                    # waits for those another worker was running
    with _locked(session_results / ".ledger.lock"):
        if not (session_results / ".ledger.done").exists():
            collate(session_results)
            (session_results / ".ledger.done").touch()
    return session_results


@pytest.fixture(scope="session")
def user_inputs(session_results) -> dict:
    """A user's own files (tests/user_inputs.py), written once per test run into the shared
    results directory; their paths by role."""
    import user_inputs as ui

    d = session_results / "user-inputs"
    with _locked(session_results / ".user-inputs.lock"):
        if not (session_results / ".user-inputs.done").exists():
            ui.write(d)
            (session_results / ".user-inputs.done").touch()
    return ui.paths(d)


@pytest.fixture(scope="session")
def on_user_inputs(session_results, user_inputs):
    """``on_user_inputs("01_workspace_wrench_matrix")`` -> the results dir of that notebook run
    on the user's files with :func:`user_inputs.parameters` (once per test run, whichever
    worker asks first, like :func:`executed`): modules that check different things of one run
    on other inputs share its execution."""
    import user_inputs as ui

    def run(stem: str) -> Path:
        out = session_results / "user-runs" / stem
        done = session_results / f".user-{stem}.done"
        with _locked(session_results / f".user-{stem}.lock"):
            if not done.exists():
                execute_notebook(ROOT / "notebooks" / f"{stem}.ipynb", out,
                                 **ui.parameters(stem, user_inputs))
                done.touch()
        return out

    return run


@pytest.fixture(scope="session")
def emulated_campaign(session_results, on_user_inputs):
    """(results dir, CSV): notebook 05 run once per test run on the campaign that notebook 06
    emulated on the user's inputs (:func:`on_user_inputs`: rim5 alone, six placements), with
    rim5 as the candidate. One run serves two checks: that 05 reads an emulated campaign as 06
    wrote it (test_emulator_notebook) and what 05 says of a lab file with a single gripper that
    is not the thesis' (test_ch4_notebooks)."""
    csv = on_user_inputs("06_machine_emulator") / "tables" / "emulated_placement.csv"
    out = session_results / "user-runs" / "05_on_emulated_campaign"
    done = session_results / ".emulated-campaign.done"
    with _locked(session_results / ".emulated-campaign.lock"):
        if not done.exists():
            # 99 bootstrap resamples, not gam's 9999: no test reads the intervals' digits
            execute_notebook(ROOT / "notebooks" / "05_placement.ipynb", out, data_path=str(csv),
                             candidate="rim5", n_bootstrap=99, data_note="emulated campaign")
            done.touch()
    return out, csv


#: The slowest test modules, slowest first (seconds of one full run, measured 2026-12-17 with
#: --durations on a loaded machine: only the order matters). The modules are collected in this
#: order, the others after them as pytest finds them, and ``make test`` hands whole modules to
#: the two xdist workers in collection order (``--dist loadscope --no-loadscope-reorder``): the
#: longest first, so no worker starts a two-minute module while the other is nearly done. A
#: module missing here is only scheduled later; nothing else depends on the list.
#: test_book and test_notebooks lead: both wait for every thesis notebook (``regenerated``),
#: which the two workers then execute together from the start, and the book build that follows
#: is the longest chain of the run; every other module can run beside it.
SLOWEST_FIRST = (
    "test_book", "test_notebooks", "test_design_faults", "test_readme", "test_other_inputs",
    "test_cli_gws", "test_design_distributed", "test_plate_notebook", "test_ch3_notebooks",
    "test_ch4_notebooks", "test_plate_supports", "test_emulator_notebook",
    "test_design_notebook", "test_influence",
)


def _module_rank(item) -> int:
    stem = Path(str(item.fspath)).stem
    return SLOWEST_FIRST.index(stem) if stem in SLOWEST_FIRST else len(SLOWEST_FIRST)


def pytest_collection_modifyitems(config, items):
    """Tests that execute notebooks (through the fixtures above) carry the ``notebooks``
    marker, so ``make check`` can leave them out without a list to keep in step; the slowest
    modules come first (:data:`SLOWEST_FIRST`; a stable sort keeps each module's own order)."""
    for item in items:
        if {"executed", "regenerated", "on_user_inputs"} & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.notebooks)
    items.sort(key=_module_rank)


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT
