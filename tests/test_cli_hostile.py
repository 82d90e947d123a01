"""Hostile values the red team found accepted or hanging, through the shared mechanisms, in
process (fast tier; the subprocess corpus under limits is tests/test_fuzz_cli.py):

* every numeric command-line option goes through :func:`gam.commands.ascii_int` /
  :func:`gam.commands.ascii_float` (or ``option_int``): ASCII digits only, finite, not
  subnormal — ``int("١٢")`` and ``float("٣")`` are numbers to Python, not to gam;
* a trial CSV cell that is subnormal is refused at its row and column, as TOML refuses it;
* ``--scheduler`` at a listener that is not a Dask scheduler (an HTTP server waits for a request
  and sends nothing; distributed's handshake would wait for ever) is refused within the
  connection timeout.
"""

from __future__ import annotations

import socket
import threading
from pathlib import Path

import pytest

from gam import cli, limits

ROOT = Path(__file__).resolve().parents[1]
PLACEMENT = ROOT / "data" / "trials" / "placement.csv"
PULL = ROOT / "data" / "trials" / "pull.csv"
TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"


def _gam(argv, capsys):
    try:
        rc = cli.main([str(a) for a in argv])
    except SystemExit as exc:
        rc = exc.code
    return rc, capsys.readouterr().err


@pytest.mark.parametrize("argv, option", [
    (["plate", "--mesh", "\u0661\u0662"], "--mesh"),
    (["plate", "--size", "\u0661", "5"], "--size"),
    (["plate", "--nu", "\uff10.3"], "--nu"),
    (["plate", "--thickness", "nan"], "--thickness"),
    (["plate", "--total-load", "5e-324"], "--total-load"),
    (["trials", "placement", PLACEMENT, "--bootstrap", "\u0661\u0660"], "--bootstrap"),
    (["trials", "placement", PLACEMENT, "--seed", "1_0"], "--seed"),
    (["trials", "placement", PLACEMENT, "--position-tol-mm", "5e-324"], "--position-tol-mm"),
    (["trials", "pull", PULL, "--lever-mm", "\u0663"], "--lever-mm"),
    (["design", "sweep", TINY, "--n", "\u0664", "--out", "o.parquet"], "--n"),
    (["design", "sweep", TINY, "--n", "4", "--seed", "9" * 30, "--out", "o.parquet"], "--seed"),
    (["design", "optimize", TINY, "--population", "\u0664", "--out", "o.parquet"],
     "--population"),
    (["gws", "four_point", "--uncertainty", "thesis_like", "--samples", "\u0661\u0660"],
     "--samples"),
    (["gws", "four_point", "--uncertainty", "thesis_like", "--seed", "\u0661"], "--seed"),
])
def test_numeric_options_take_ascii_finite_normal_numbers_only(argv, option, capsys):
    rc, err = _gam(argv, capsys)
    assert rc == 2 and err.count("\n") == 1 and option in err and "Traceback" not in err


def test_a_subnormal_csv_cell_is_refused_at_its_row_and_column(tmp_path, capsys):
    lines = PULL.read_text().splitlines()
    lines[3] = lines[3].rsplit(",", 1)[0] + ",5e-324"
    bad = tmp_path / "pull.csv"
    bad.write_text("\n".join(lines) + "\n")
    rc, err = _gam(["trials", "pull", bad], capsys)
    assert rc == 2 and err.count("\n") == 1
    assert f"{bad}:4: field 'force_N'" in err and "subnormal" in err


def _listener(behaviour: str):
    """A loopback listener that accepts and then sends nothing ("silent") or closes ("close")."""
    srv = socket.create_server(("127.0.0.1", 0))
    held = []

    def serve():
        try:
            conn, _ = srv.accept()
        except OSError:
            return
        if behaviour == "close":
            conn.close()
        else:
            held.append(conn)

    threading.Thread(target=serve, daemon=True).start()
    return srv, held


@pytest.mark.parametrize("behaviour, words", [("silent", "sends no Dask handshake"),
                                              ("close", "without a Dask handshake")])
def test_a_listener_that_is_not_a_scheduler_is_refused(behaviour, words, tmp_path, capsys,
                                                       monkeypatch):
    monkeypatch.setattr(limits, "SCHEDULER_TIMEOUT_S", 0.5)
    srv, held = _listener(behaviour)
    try:
        rc, err = _gam(["design", "sweep", TINY, "--n", "4", "--out", tmp_path / "o.parquet",
                        "--scheduler", f"tcp://127.0.0.1:{srv.getsockname()[1]}"], capsys)
    finally:
        srv.close()
        for c in held:
            c.close()
    assert rc == 2 and err.count("\n") == 1 and words in err and "--scheduler" in err
    assert not (tmp_path / "o.parquet").exists()


@pytest.mark.parametrize("argv, heavy", [
    (["gws", str(ROOT / "tests" / "data" / "hostile" / "grasp_mu_1e308.toml")], "gam.gws.quality"),
    (["gws", "four_point", "--samples", "0"], "gam.gws.quality"),
    (["trials", "placement", str(ROOT / "tests" / "data" / "hostile" / "placement_nul.csv")],
     "scipy.stats"),
])
def test_a_refused_input_does_not_wait_for_the_numerics(argv, heavy):
    """A file or option refused while it is read ends before the numeric modules load (numba
    kernels, scipy.stats: seconds of start-up per refusal otherwise), in a fresh interpreter."""
    import subprocess
    import sys

    code = ("import sys; from gam.cli import main; status = main(sys.argv[1:]); "
            f"print(status, {heavy!r} in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    assert done.stdout.split() == ["2", "False"], done.stdout + done.stderr
