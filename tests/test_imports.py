"""What each kind of process the tests and users start imports: heavy libraries only where used.

A test run starts some hundred Python processes (notebook kernels, ``python -m gam`` commands,
Dask workers), and each pays for what gam imports at module level before it does anything:
pandas with pyarrow ~0.5 s of CPU, scipy.stats ~0.4 s, pandera ~0.3 s (and hypothesis on its
first validation), scikit-fem ~0.2 s, numba ~0.3 s. Each stage below does what one kind of
process does and names the libraries that kind must not load, so that a deferred import moved
back to the top of a module fails here instead of quietly costing every process again.
(tests/test_cli_hostile.py checks the same for refused input files.)

The stages run one after another in a few fresh interpreters (three processes, ~6 s of CPU, not
one per stage): a stage's check sees what it and the stages before it loaded, so each
interpreter orders its stages by growing needs — a library no stage up to one loads is loaded
by none of them alone.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys

import pytest
from conftest import ROOT

from gam.commands import COMMANDS

pytestmark = pytest.mark.slow          # three interpreters, each running every stage

#: Every heavy library gam uses (top-level names, and scipy's subpackages by name).
HEAVY = ("pandas", "pyarrow", "pandera", "hypothesis", "scipy", "scipy.stats", "scipy.optimize",
         "scipy.integrate", "numba", "skfem", "matplotlib", "distributed", "dask", "pymoo")
#: A command's parser, ``--help`` and a refused option need none of them; nor do gam emulate
#: and gam gcode (the emulator builds frames only for --log and --placements).
LIGHT_FORBIDDEN = HEAVY
#: ``gam plate`` on point supports (finite elements): scikit-fem and scipy.sparse only.
PLATE_FORBIDDEN = ("pandas", "pyarrow", "pandera", "scipy.stats", "scipy.integrate", "numba",
                   "matplotlib", "distributed", "pymoo")
#: ``gam gws`` evaluating a grasp: the hulls need scipy.spatial and numba, nothing else heavy.
GWS_FORBIDDEN = ("pandas", "pyarrow", "pandera", "scipy.stats", "scipy.optimize",
                 "scipy.integrate", "skfem", "matplotlib", "distributed", "pymoo")
#: A Dask worker running sweep batches (the design search's task): no frames, no plots.
WORKER_FORBIDDEN = ("pandas", "pyarrow", "pandera", "matplotlib", "pymoo")
#: The notebooks' import cells: pandera is for reading trial CSVs and collating the ledger,
#: the cluster and the optimiser for the cells that start them.
NOTEBOOK_FORBIDDEN = ("pandera", "hypothesis", "distributed", "pymoo")

#: --help and a refused option of every command (a refused option of ``gam plate`` used to
#: import its solvers: 2.5 s of CPU), in the order of :data:`gam.commands.COMMANDS`.
PARSER_RUNS = {name: [[name, "--help"], [name, "--no-such-option"]] for name in COMMANDS}
PARSER_RUNS["plate"] += [["plate", "--mesh", "x"],
                         ["plate", "--mesh", "1000000", "--points", "corners"]]
PROGRAM = ROOT / "data" / "gcode" / "a3_corrected.gcode"
GRASP = ROOT / "data" / "grasps" / "four_point.toml"
SPACE = ROOT / "tests" / "data" / "design" / "tiny.toml"

#: Code of the probe: ``stage(name)`` records the modules loaded so far; ``gam(argv, status)``
#: runs the command in this process, its output swallowed.
_PROBE = """\
import contextlib, io, json, sys
_stages = {}
def stage(name):
    _stages[name] = sorted(sys.modules)
def gam(argv, status=0):
    from gam import cli
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            got = cli.main([str(a) for a in argv])
        except SystemExit as exc:
            got = exc.code
    assert got == status, (argv, got, err.getvalue())
"""


def _stages(code: str) -> dict:
    """{stage: modules loaded by then} of ``code`` (which calls ``stage``), run in a fresh
    interpreter from this checkout."""
    probe = _PROBE + code + "\nprint('\\n' + json.dumps(_stages))\n"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT,
                          timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.rstrip().splitlines()[-1])


def _heavy(modules, forbidden) -> list[str]:
    """The names of ``forbidden`` that are loaded modules (whole names, not prefixes)."""
    return [m for m in forbidden if m in set(modules)]


@pytest.fixture(scope="module")
def light(tmp_path_factory):
    """Every command's parser, then gam emulate and gam gcode, then a trial schema."""
    grid = tmp_path_factory.mktemp("gcode") / "grid.gcode"
    return _stages(
        f"for name, runs in {PARSER_RUNS!r}.items():\n"
        "    for argv in runs:\n"
        "        gam(argv, 0 if argv[-1] == '--help' else 2)\n"
        "    stage(name)\n"
        f"gam(['emulate', {str(PROGRAM)!r}, '--json'])\n"
        "stage('emulate')\n"
        f"gam(['gcode', 'pick-place', '--from', '250,250,5,5', '--to', '180,180,5,5,5.5', '-o', "
        f"{str(grid)!r}])\n"
        "stage('gcode')\n"
        "from gam.trials import schemas\n"
        "stage('schemas imported')\n"
        "assert schemas.PULL_SCHEMA is schemas._schema('PULL_SCHEMA')\n"
        "assert schemas.PULL_SCHEMA.name == 'pull'\n"
        "stage('schema built')\n")


@pytest.fixture(scope="module")
def numeric():
    """A grasp evaluated by ``gam gws``, then a sweep batch (a Dask worker's task), then every
    notebook's import lines."""
    notebooks = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    lines = [line for nb in notebooks for line in _import_lines(nb)]
    assert any("gam.reports" in line for line in lines)          # the cells were found
    return _stages(
        f"gam(['gws', {str(GRASP)!r}, '--json'])\n"
        "stage('gws')\n"
        "from gam.design import load_space\n"
        "from gam.design.search import surrogate_for, sweep_batch\n"
        f"space = load_space({str(SPACE)!r})\n"
        "assert len(sweep_batch(space, surrogate_for(space), 0, 4, 0)['k']) == 4\n"
        "stage('sweep batch')\n"
        "def notebook_imports():\n"
        + "".join(f"    {line}\n" for line in lines)
        + "notebook_imports()\nstage('notebooks')\n")


def _import_lines(nb) -> list[str]:
    """The import statements of a notebook's code cells, in order."""
    lines = []
    for cell in json.loads(nb.read_text())["cells"]:
        if cell["cell_type"] == "code":
            tree = ast.parse("".join(cell["source"]))
            lines += [ast.unparse(n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    return lines


def test_the_check_sees_what_a_process_loads(light):
    """The check itself can fail: a trial schema, built on first use, loads pandas and pandera
    in the process that asks for it (and is the schema the loaders validate with)."""
    assert _heavy(light["schemas imported"], ("pandera", "hypothesis")) == []
    assert _heavy(light["schema built"], HEAVY) == ["pandas", "pyarrow", "pandera"]
    assert _heavy(["pandas.core", "scipy.spatial", "numbat"], HEAVY) == []


def test_parsers_help_and_refused_options_load_no_heavy_library(light):
    loaded = {name: _heavy(light[name], LIGHT_FORBIDDEN) for name in COMMANDS}
    # cumulative: the first command whose stage names a library is the one that loads it
    first = next((name for name in COMMANDS if loaded[name]), None)
    assert first is None, f"gam {first}'s parser or a refused option loads {loaded[first]}"


def test_the_emulator_commands_load_no_heavy_library(light):
    assert _heavy(light["emulate"], LIGHT_FORBIDDEN) == []
    assert _heavy(light["gcode"], LIGHT_FORBIDDEN) == []


def test_plate_on_point_supports_loads_only_the_finite_elements():
    found = _stages("gam(['plate', '--edges', 'FFFF', '--points', 'corners', '--mesh', '6', "
                    "'--json'])\nstage('plate')\n")
    assert _heavy(found["plate"], PLATE_FORBIDDEN) == []


def test_gws_evaluating_a_grasp_loads_only_the_hull_libraries(numeric):
    assert _heavy(numeric["gws"], GWS_FORBIDDEN) == []


def test_a_sweep_batch_loads_no_frames_and_no_plots(numeric):
    """What a Dask worker imports to run the design search's task (:func:`sweep_batch`)."""
    assert _heavy(numeric["sweep batch"], WORKER_FORBIDDEN) == []


def test_the_notebooks_imports_load_no_validation_and_no_cluster(numeric):
    """Every notebook's imports together (what a kernel runs before its first computation, and
    all a failing run pays for): pandera waits for a CSV to validate, Dask and pymoo for a sweep
    or an optimisation."""
    assert _heavy(numeric["notebooks"], NOTEBOOK_FORBIDDEN) == []
