"""The Makefile's dependency graph, checked with ``make -n`` in a copy of the repository (no
notebook is executed): each executed notebook depends on the gam sources it imports and the
data it reads, not on everything; a deleted output reruns the notebook that wrote it; with
everything up to date ``make all`` has nothing to do."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "mk"))
import nbdeps  # noqa: E402  (a script directory, not a package)

# slow: each test runs make (dry runs) in a scratch tree
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")]


@pytest.fixture()
def tree(tmp_path):
    """A copy of what the Makefile reads, with every target up to date: executed notebooks,
    their output manifests, the ledger and the book, each newer than its prerequisites."""
    for d in ("gam", "notebooks", "data", "book", "mk"):
        shutil.copytree(ROOT / d, tmp_path / d, ignore=shutil.ignore_patterns("__pycache__"))
    for f in ("Makefile", "environment.txt", "pyproject.toml"):
        shutil.copy2(ROOT / f, tmp_path / f)
    old = time.time() - 3600
    for p in tmp_path.rglob("*"):
        os.utime(p, (old, old))
    (tmp_path / "stamp").touch()
    os.utime(tmp_path / "stamp", (old + 1, old + 1))
    res = tmp_path / "results"
    (res / "notebooks").mkdir(parents=True)
    (res / "figures").mkdir()
    (tmp_path / "build").mkdir()
    notebooks = sorted(str(p.relative_to(tmp_path)) for p in (tmp_path / "notebooks").glob("*.ipynb"))
    deps = subprocess.run([sys.executable, "mk/nbdeps.py", *notebooks], cwd=tmp_path,
                          capture_output=True, text=True, check=True).stdout
    (tmp_path / "build" / "notebook-deps.mk").write_text(deps)
    stages = {tmp_path / "build" / "notebook-deps.mk": 50}
    for nb in sorted((tmp_path / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        fig = res / "figures" / f"{nb.stem}.png"
        fig.write_bytes(b"png")
        (res / "notebooks" / f"{nb.stem}.outputs").write_text(f"results/figures/{fig.name}\n")
        (res / "notebooks" / nb.name).write_text("{}")
        stages.update({fig: 100, res / "notebooks" / f"{nb.stem}.outputs": 150,
                       res / "notebooks" / nb.name: 200})
    for name in ("ledger.csv", "ledger.md"):
        (res / name).write_text("id\n")
        stages[res / name] = 300
    (res / "book").mkdir()
    (res / "book" / "index.html").write_text("")
    stages[res / "book" / "index.html"] = 400
    # Times in build order, all in the past: a file touched now is newer than every target.
    for path, dt in stages.items():
        os.utime(path, (old + dt, old + dt))
    return tmp_path


def bump(path: Path) -> None:
    """Make ``path`` newer than every target (all of which the fixture dated in the past)."""
    os.utime(path, None)


def run(tree: Path, *targets: str) -> str:
    out = subprocess.run(["make", "-n", "-C", str(tree), f"STAMP={tree / 'stamp'}",
                          "PYTHON=" + sys.executable, *targets],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return out.stdout


def reruns(output: str) -> set[str]:
    return {line.split()[-1].split("/")[-1] for line in output.splitlines()
            if "bin/papermill" in line}


def test_up_to_date_tree_has_nothing_to_do(tree):
    assert "papermill" not in run(tree, "all")
    assert reruns(run(tree, "all")) == set()


def test_deleted_output_reruns_only_its_notebook(tree):
    (tree / "results" / "figures" / "03_plate_shear.png").unlink()
    assert reruns(run(tree, "all")) == {"03_plate_shear.ipynb"}


def test_gam_source_reruns_only_the_notebooks_that_import_it(tree):
    bump(tree / "gam" / "plate" / "fem.py")
    done = reruns(run(tree, "all"))
    assert "03_plate_shear.ipynb" in done
    assert "05_placement.ipynb" not in done and "06_machine_emulator.ipynb" not in done


def _undeclared(tree: Path) -> set[str]:
    """Notebooks missing from the Makefile's data table (they depend on all of data/)."""
    declared = set(re.findall(r"^DATA_(\S+)\s*:=", (tree / "Makefile").read_text(), re.M))
    return {p.name for p in (tree / "notebooks").glob("[0-9][0-9]_*.ipynb")
            if p.stem not in declared}


def test_data_file_reruns_only_the_notebooks_that_read_it(tree):
    bump(tree / "data" / "gcode" / "appendix_a3.gcode")
    assert reruns(run(tree, "all")) == {"06_machine_emulator.ipynb"} | _undeclared(tree)


def test_book_source_rebuilds_only_the_book(tree):
    bump(tree / "book" / "index.md")
    out = run(tree, "all")
    assert reruns(out) == set() and "book/build.py" in out


def test_nbdeps_follows_imports_transitively():
    deps = nbdeps.closure({"gam.plotting.trials"})
    names = {str(p.relative_to(ROOT)) for p in deps}
    # direct, relative (from ..facts) and package __init__ imports are all followed
    assert {"gam/__init__.py", "gam/plotting/__init__.py", "gam/plotting/trials.py",
            "gam/facts.py", "gam/placement.py"} <= names
    assert not any(n.startswith("gam/emulator/") for n in names)
