"""``gam gws`` as a user runs it: exit codes and one-line messages.

Two tests run the real entry point (``python -m gam`` in a subprocess: JSON and one
refusal); the others call :func:`gam.cli.main`, the function that entry point runs, in this
process (``gam`` below) — the same parser and the same one top-level handler, without the
second or so of interpreter start and imports each subprocess costs.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from gam import cli

ROOT = Path(__file__).resolve().parents[1]
VENV_PY = ROOT / ".venv" / "bin" / "python"
PY = str(VENV_PY) if VENV_PY.exists() else sys.executable
FOUR = ROOT / "data" / "grasps" / "four_point.toml"


def gam_process(*args):
    """``python -m gam gws ARGS`` from the checkout: the real entry point."""
    return subprocess.run([PY, "-m", "gam", "gws", *map(str, args)], capture_output=True,
                          text=True, cwd=ROOT, timeout=120)


@pytest.fixture
def gam(capsys, monkeypatch):
    """``gam gws ARGS`` in this process (from the checkout, as :func:`gam_process`): a
    CompletedProcess with the exit status and what was written to stdout and stderr."""
    def run(*args):
        argv = ["gws", *map(str, args)]
        monkeypatch.chdir(ROOT)
        capsys.readouterr()
        try:
            rc = cli.main(argv)
        except SystemExit as exc:          # argparse: --help, a usage error
            rc = exc.code
        out = capsys.readouterr()
        return subprocess.CompletedProcess(["gam", *argv], rc, out.out, out.err)
    return run


def test_json_keys_and_values():
    r = gam_process(FOUR, "--json", "--listing")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert list(doc) == ["epsilon", "failure_direction", "listing"]
    assert list(doc["epsilon"]) == ["FxFyFz", "TxTyTz", "FzTyTz", "FzTxTy", "all"]
    assert list(doc["listing"]) == ["FxFyFz", "TxTyTz", "FzTxTy"]
    assert len(doc["failure_direction"]["all"]) == 6 and len(doc["failure_direction"]["FzTyTz"]) == 3
    for v in doc["failure_direction"].values():
        assert sum(x * x for x in v) == pytest.approx(1.0)
    # the force subspace does not depend on the torque reference: corrected = listing
    assert doc["epsilon"]["FxFyFz"] == pytest.approx(doc["listing"]["FxFyFz"], abs=1e-12)
    assert all(v > 0 for v in doc["epsilon"].values())


def test_listing_only_when_asked_and_model_switch(tmp_path, gam):
    # 4 rays: the 6-D L∞ hull of 5^5 sums instead of 9^5 (the latter takes a minute)
    four = tmp_path / "four4.toml"
    four.write_text(FOUR.read_text().replace("\nn_rays = 8\n", "\nn_rays = 4\n"))
    a = json.loads(gam(four, "--json").stdout)
    assert "listing" not in a
    b = json.loads(gam(four, "--json", "--model", "Linf").stdout)
    # L∞ (Minkowski sum) contains the L1 union scaled... at least it is never smaller here
    assert b["epsilon"]["all"] >= a["epsilon"]["all"]


def test_human_readable(gam):
    r = gam(FOUR, "--listing")
    assert r.returncode == 0
    assert "FzTyTz" in r.stdout and "Listing A.1" in r.stdout and "four_point" in r.stdout


def _bad(tmp_path, old, new, gam=gam_process):
    p = tmp_path / "bad.toml"
    p.write_text(FOUR.read_text().replace(old, new, 1))
    return p, gam(p, "--json")


def _one_line_error(r):
    assert r.returncode == 2
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr
    return lines[0]


def test_missing_field(tmp_path):
    p, r = _bad(tmp_path, "mu = 0.3\n", "")
    msg = _one_line_error(r)
    assert str(p) in msg and "'grasp.mu'" in msg and "missing" in msg


def test_wrong_type(tmp_path, gam):
    p, r = _bad(tmp_path, "\nn_rays = 8", "\nn_rays = \"eight\"", gam)
    msg = _one_line_error(r)
    assert str(p) in msg and "'grasp.n_rays'" in msg and "integer" in msg


def test_contact_in_no_go_zone(tmp_path, gam):
    p, r = _bad(tmp_path, "position_mm = [-2.2, 2.2, 0.25]", "position_mm = [1.0, 0.0, 0.25]",
                gam)
    msg = _one_line_error(r)
    assert str(p) in msg and "'contacts[1].position_mm'" in msg and "no-go zone" in msg


def test_nonexistent_file(tmp_path, gam):
    msg = _one_line_error(gam(tmp_path / "nope.toml"))
    assert "nope.toml" in msg and "no such file" in msg


def test_bad_model_is_a_usage_error(gam):
    r = gam(FOUR, "--model", "L2")
    assert r.returncode == 2 and "Traceback" not in r.stderr


def test_name_or_path(tmp_path, gam):
    by_name = gam("four_point", "--json")
    assert by_name.returncode == 0, by_name.stderr
    mine = tmp_path / "mine.toml"
    mine.write_text(FOUR.read_text().replace('name = "four_point"', 'name = "Mine-1"'))
    by_path = gam(mine, "--json")
    assert by_path.returncode == 0, by_path.stderr
    assert json.loads(by_name.stdout) == json.loads(by_path.stdout)


@pytest.mark.parametrize("arg, needle", [("no_such_gripper", "no_such_gripper.toml"),
                                          ("bad name", "neither a gripper name")])
def test_unknown_name_is_one_line(arg, needle, gam):
    line = _one_line_error(gam(arg))
    assert needle in line
