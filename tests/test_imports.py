"""What each kind of process the tests and users start imports: heavy libraries only where used.

A test run starts some hundred Python processes (notebook kernels, ``python -m gam`` commands,
Dask workers), and each pays for what gam imports at module level before it does anything:
pandas with pyarrow ~0.5 s of CPU, scipy.stats ~0.4 s, pandera ~0.3 s (and hypothesis on its
first validation), scikit-fem ~0.2 s, numba ~0.3 s. Each case below runs one kind of process
in a fresh interpreter and names the libraries it must not load, so that a module-level import
moved back to the top of a module fails here instead of quietly costing every process again.
(tests/test_cli_hostile.py checks the same for refused input files.)
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys

from conftest import ROOT

from gam.commands import COMMANDS

#: Every heavy library gam uses (top-level names, and scipy's subpackages by name).
HEAVY = ("pandas", "pyarrow", "pandera", "hypothesis", "scipy", "scipy.stats", "scipy.optimize",
         "scipy.integrate", "numba", "skfem", "matplotlib", "distributed", "dask", "pymoo")
#: A command's parser, ``--help`` and a refused option need none of them.
PARSER_FORBIDDEN = HEAVY
#: What the emulator's commands never need (its frames are built only for --log, --placements).
EMULATOR_FORBIDDEN = HEAVY
#: ``gam gws`` evaluating a grasp: the hulls need scipy.spatial and numba, nothing else heavy.
GWS_FORBIDDEN = ("pandas", "pyarrow", "pandera", "scipy.stats", "scipy.optimize",
                 "scipy.integrate", "skfem", "matplotlib", "distributed", "pymoo")
#: ``gam plate`` on point supports (finite elements): scikit-fem and scipy.sparse only.
PLATE_FORBIDDEN = ("pandas", "pyarrow", "pandera", "scipy.stats", "scipy.integrate", "numba",
                   "matplotlib", "distributed", "pymoo")
#: A Dask worker running sweep batches (the design search's task): no frames, no plots.
WORKER_FORBIDDEN = ("pandas", "pyarrow", "pandera", "matplotlib", "pymoo")
#: The notebooks' import cells: pandera is for reading trial CSVs and collating the ledger,
#: the cluster and the optimiser for the cells that start them.
NOTEBOOK_FORBIDDEN = ("pandera", "hypothesis", "distributed", "pymoo")


def _loaded(code: str, cwd=ROOT) -> dict:
    """Run ``code`` in a fresh interpreter (this checkout's gam first on the path), which fills
    the dict ``_found`` (lists of module names; a name no notebook binds); returns it."""
    probe = f"import json, sys\n_found = {{}}\n{code}\nprint('\\n' + json.dumps(_found))\n"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=cwd,
                          timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.rstrip().splitlines()[-1])


def _heavy(modules, forbidden) -> list[str]:
    return [m for m in forbidden if m in set(modules)]


def test_the_check_sees_what_a_process_loads():
    """The check itself can fail: a schema built on first use loads pandas and pandera in the
    process that asks for it (and is the schema the loaders validate with)."""
    code = ("from gam.trials import schemas\n"
            "_found['before'] = sorted(sys.modules)\n"
            "assert schemas.PULL_SCHEMA is schemas._schema('PULL_SCHEMA')\n"
            "assert schemas.PULL_SCHEMA.name == 'pull'\n"
            "_found['after'] = sorted(sys.modules)\n")
    found = _loaded(code)
    assert _heavy(found["before"], ("pandera", "hypothesis")) == []
    assert _heavy(found["after"], HEAVY) == ["pandas", "pyarrow", "pandera"]
    assert _heavy(["pandas.core", "scipy.spatial", "numbat"], HEAVY) == []     # names, not prefixes


#: Refused options and --help of every command, each in the same fresh interpreter in turn
#: (a refused option of ``gam plate`` used to import the solvers: 2.5 s of CPU).
PARSER_RUNS = {name: [[name, "--help"], [name, "--no-such-option"]] for name in COMMANDS}
PARSER_RUNS["plate"] += [["plate", "--mesh", "x"],
                         ["plate", "--mesh", "1000000", "--points", "corners"]]


def test_parsers_help_and_refused_options_load_no_heavy_library():
    code = ("import contextlib, io\nfrom gam import cli\n"
            f"for name, runs in {PARSER_RUNS!r}.items():\n"
            "    for argv in runs:\n"
            "        out, err = io.StringIO(), io.StringIO()\n"
            "        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):\n"
            "            try:\n"
            "                status = cli.main(argv)\n"
            "            except SystemExit as exc:\n"
            "                status = exc.code\n"
            "        assert status == (0 if argv[-1] == '--help' else 2), (argv, status)\n"
            "    _found[name] = sorted(sys.modules)\n")
    loaded = {name: _heavy(mods, PARSER_FORBIDDEN) for name, mods in _loaded(code).items()}
    assert list(loaded) == list(COMMANDS)
    # the modules are those loaded once a command has run (cumulative): the first command that
    # names a library is the one that loads it
    first = next((name for name in COMMANDS if loaded[name]), None)
    assert first is None, f"gam {first}'s parser or a refused option loads {loaded[first]}"


def test_the_emulator_commands_load_no_heavy_library(tmp_path):
    program = ROOT / "data" / "gcode" / "a3_corrected.gcode"
    code = ("from gam import cli\n"
            f"assert cli.main(['emulate', {str(program)!r}, '--json']) == 0\n"
            "assert cli.main(['gcode', 'pick-place', '--from', '250,250,5,5', '--to', "
            f"'180,180,5,5,5.5', '-o', {str(tmp_path / 'grid.gcode')!r}]) == 0\n"
            "_found['m'] = sorted(sys.modules)\n")
    assert _heavy(_loaded(code)["m"], EMULATOR_FORBIDDEN) == []


def test_gws_evaluating_a_grasp_loads_only_the_hull_libraries():
    grasp = ROOT / "data" / "grasps" / "four_point.toml"
    code = ("from gam import cli\n"
            f"assert cli.main(['gws', {str(grasp)!r}, '--json']) == 0\n"
            "_found['m'] = sorted(sys.modules)\n")
    assert _heavy(_loaded(code)["m"], GWS_FORBIDDEN) == []


def test_plate_on_point_supports_loads_only_the_finite_elements():
    code = ("from gam import cli\n"
            "assert cli.main(['plate', '--edges', 'FFFF', '--points', 'corners', '--mesh', '6', "
            "'--json']) == 0\n"
            "_found['m'] = sorted(sys.modules)\n")
    assert _heavy(_loaded(code)["m"], PLATE_FORBIDDEN) == []


def test_a_sweep_batch_loads_no_frames_and_no_plots():
    """What a Dask worker imports to run the design search's task (:func:`sweep_batch`)."""
    space = ROOT / "tests" / "data" / "design" / "tiny.toml"
    code = ("from gam.design import load_space\n"
            "from gam.design.search import surrogate_for, sweep_batch\n"
            f"space = load_space({str(space)!r})\n"
            "rows = sweep_batch(space, surrogate_for(space), 0, 4, 0)\n"
            "assert len(rows['k']) == 4\n"
            "_found['m'] = sorted(sys.modules)\n")
    assert _heavy(_loaded(code)["m"], WORKER_FORBIDDEN) == []


def _import_lines(nb) -> list[str]:
    """The import statements of a notebook's code cells, in order."""
    lines = []
    for cell in json.loads(nb.read_text())["cells"]:
        if cell["cell_type"] == "code":
            tree = ast.parse("".join(cell["source"]))
            lines += [ast.unparse(n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    return lines


def test_the_notebooks_imports_load_no_validation_and_no_cluster():
    """Every notebook's imports together (what a kernel runs before its first computation, and
    all a failing run pays for): pandera waits for a CSV to validate, Dask and pymoo for a sweep
    or an optimisation."""
    notebooks = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    lines = [line for nb in notebooks for line in _import_lines(nb)]
    assert any("gam.reports" in line for line in lines)          # the cells were found
    report = _loaded("\n".join(lines) + "\n_found['m'] = sorted(sys.modules)\n",
                     cwd=ROOT / "notebooks")
    assert _heavy(report["m"], NOTEBOOK_FORBIDDEN) == []
