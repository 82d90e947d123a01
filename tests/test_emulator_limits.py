"""``gam emulate`` and ``gam gcode`` at their stated limits: over-long lines and programs,
special files, outputs that would overwrite an input, a full stdout, over-long output names,
non-ASCII digits. Each case ends with exit 2 and one line, quickly, and no input changes."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

import gam.emulator.gcode as g
from gam.cli import main
from gam.emulator import run_program
from gam.errors import InputError

#: Slow tier (full disks, FIFOs and oversized programs in subprocesses): run by make test, not by make check.
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
A3 = ROOT / "data" / "gcode" / "appendix_a3.gcode"
PROFILE = ROOT / "data" / "machines" / "hyrel.toml"
GRID = ["gcode", "pick-place", "--from", "250,250,5,5", "--to", "180,180,5,5,5.5"]


def _cli(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def test_a_16_mb_line_is_skipped_unread_as_one_error(tmp_path):
    p = tmp_path / "long.gcode"
    p.write_bytes(b"G28\nM660 H0 Z0\n" + b"G4 " * ((16 << 20) // 3) + b"\nG0 X10\n")
    t = time.perf_counter()
    res = run_program(p, PROFILE, record_moves=False)
    assert time.perf_counter() - t < 10
    assert [(f.line, f.code) for f in res.findings] == [(3, "malformed")]
    assert f"longer than {g.MAX_LINE_BYTES} bytes" in res.findings[0].message
    assert res.n_lines == 3                        # G28, M660 and the G0 after it ran


def test_a_line_of_4096_bytes_is_read_one_more_is_not(tmp_path):
    p = tmp_path / "p.gcode"
    ok = b"G28 ;" + b"c" * (g.MAX_LINE_BYTES - 5)
    p.write_bytes(ok + b"\n" + ok + b"c\n")
    assert [(f.line, f.code) for f in run_program(p, PROFILE).findings] == [(2, "malformed")]


def test_a_program_over_the_size_limit_is_refused_before_reading(tmp_path, capsys):
    p = tmp_path / "huge.gcode"
    with open(p, "wb") as fh:                      # sparse: 200 MB that take no disk
        fh.truncate(200 << 20)
    t = time.perf_counter()
    rc, _, err = _cli(capsys, "emulate", p)
    assert rc == 2 and time.perf_counter() - t < 10 and err.count("\n") == 1
    assert f"209,715,200 bytes, more than the {g.MAX_PROGRAM_BYTES:,}" in err


def test_a_program_over_the_line_limit_is_refused_before_it_runs(tmp_path, monkeypatch,
                                                                 capsys):
    monkeypatch.setattr(g, "MAX_PROGRAM_LINES", 10)
    p = tmp_path / "p.gcode"
    for text in ("G28\n" * 10, "G28\r\n" * 10, "G28\r" * 9 + "G28"):
        p.write_text(text, newline="")
        assert _cli(capsys, "emulate", p)[0] == 0, text
    for text in ("G28\n" * 11, "G28\r" * 11, "\n" * 11):
        p.write_text(text, newline="")
        rc, out, err = _cli(capsys, "emulate", p)
        assert rc == 2 and f"{p}:11: the program has more than 10 lines" in err and out == ""


def test_line_ends_are_counted_across_read_chunks(tmp_path):
    p = tmp_path / "p.gcode"
    p.write_bytes(b"x" * ((1 << 20) - 1) + b"\r\n" + b"G28\r\rG28\n")
    assert g._count_lines(p) == 4


def test_the_streamed_line_limit_holds_too(tmp_path, monkeypatch):
    from gam.emulator import read_lines

    monkeypatch.setattr(g, "MAX_PROGRAM_LINES", 10)
    p = tmp_path / "p.gcode"
    p.write_text("G28\n" * 11)
    with pytest.raises(InputError, match="more than 10 lines"):
        list(read_lines(p))


def test_at_most_16_commands_on_a_line():
    ok = run_program("G28\nM660 H0 Z0\n" + "G4 P1 " + "G90 " * 15 + "\n", PROFILE)
    assert ok.findings == ()
    bad = run_program("G28\nM660 H0 Z0\n" + "G90 " * 17 + "\n", PROFILE)
    assert [(f.line, f.code) for f in bad.findings] == [(3, "malformed")]
    assert "more than 16 commands" in bad.findings[0].message


@pytest.mark.parametrize("digits", ["\u0661\u0662", "\uff11\uff12", "1\u00b2"])
def test_non_ascii_digits_are_malformed_in_gcode(digits):
    res = run_program(f"G28\nM660 H0 Z0\nG0 X{digits}\n", PROFILE)
    assert [(f.line, f.code) for f in res.findings] == [(3, "malformed")]


def _fifo(tmp_path) -> Path:
    f = tmp_path / "fifo"
    os.mkfifo(f)
    return f


@pytest.mark.parametrize("where", ["program", "--machine", "--model"])
@pytest.mark.parametrize("special", ["fifo", "/dev/zero", "dir"])
def test_special_files_are_refused_before_reading(tmp_path, where, special):
    path = {"fifo": _fifo(tmp_path) if special == "fifo" else None, "/dev/zero": "/dev/zero",
            "dir": tmp_path}[special]
    args = {"program": [path], "--machine": [A3, "--machine", path],
            "--model": [A3, "--placements", tmp_path / "pl.csv", "--model", path]}[where]
    # in a child process, bounded: a FIFO that were opened would block for ever
    r = subprocess.run([sys.executable, "-m", "gam", "emulate", *map(str, args)], cwd=ROOT,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and re.search("not a (regular )?file", r.stderr)
    assert not (tmp_path / "pl.csv").exists()


def test_outputs_that_are_inputs_are_refused_and_nothing_changes(tmp_path, capsys):
    prog, machine = tmp_path / "p.gcode", tmp_path / "m.toml"
    prog.write_bytes(A3.read_bytes())
    machine.write_bytes(PROFILE.read_bytes())
    os.link(prog, tmp_path / "hard.gcode")
    (tmp_path / "alias.gcode").symlink_to(prog)
    cases = [
        (["emulate", prog, "--log", prog], "is the input program"),
        (["emulate", prog, "--log", tmp_path / "hard.gcode"], "is the input program"),
        (["emulate", prog, "--log", tmp_path / "alias.gcode"], "is the input program"),
        (["emulate", prog, "--machine", machine, "--log", machine], "is the input --machine"),
        (["emulate", prog, "--log", tmp_path / "x", "--placements", tmp_path / "x"],
         "is also the output of --log"),
        (["emulate", prog, "--placements", prog], "is the input program"),
        ([*GRID, "--machine", machine, "-o", machine], "is the input --machine"),
    ]
    for args, what in cases:
        rc, out, err = _cli(capsys, *args)
        assert rc == 2 and err.count("\n") == 1 and what in err, (args, err)
        assert out == ""
    assert prog.read_bytes() == A3.read_bytes() and machine.read_bytes() == PROFILE.read_bytes()
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("args", [["emulate", str(A3)], ["emulate", str(A3), "--json"], GRID])
def test_a_full_stdout_is_one_line_and_exit_2(args):
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "gam", *args], cwd=ROOT, stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "No space left on device" in r.stderr and r.stderr.count("\n") == 1


@pytest.mark.parametrize("args", [["emulate", str(A3), "--log"], [*GRID, "-o"],
                                  ["emulate", str(A3), "--placements"]])
def test_an_over_long_output_name_is_refused_before_the_work(tmp_path, capsys, args):
    rc, out, err = _cli(capsys, *args, tmp_path / ("a" * 300 + ".csv"))
    assert rc == 2 and err.count("\n") == 1 and "the file name is 304 bytes long" in err
    rc, out, err = _cli(capsys, *args, tmp_path / ("a" * 300) / "x.csv")
    assert rc == 2 and err.count("\n") == 1 and "file name too long" in err.lower()
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("option, value", [
    ("--from", "250,250,\u0665,5"), ("--to", "180,180,5,5,\uff15.5"), ("--chips", "\u0663"),
    ("--head", "\u00b2"), ("--dwell-ms", "\u0663\u0660\u0660"), ("--chips", "1" * 400),
    ("--head", "1_0"),
])
def test_gcode_options_take_ascii_digits_only(capsys, option, value):
    args = [*GRID, option, value] if option not in ("--from", "--to") else [
        a if a != ("250,250,5,5" if option == "--from" else "180,180,5,5,5.5") else value
        for a in GRID]
    rc, out, err = _cli(capsys, *args)
    assert rc == 2 and out == "" and err.count("\n") == 1 and option in err


def test_option_helpers_refuse_unicode_digits():
    from gam.commands import option_float, option_int
    for bad in ("\u0661", "\uff11", "\u00b2", "1" * 500, "nan"):
        with pytest.raises(InputError):
            option_float(bad, "--x")
        with pytest.raises(InputError):
            option_int(bad, "--x", 0, 10, "a count")
    assert option_float("1.5e3", "--x") == 1500.0 and option_int("+7", "--x", 0, 10, "n") == 7


def test_the_clear_box_shortcut_never_hides_a_low_travel(monkeypatch):
    import numpy as np

    from gam.emulator.tracker import ChipTracker

    rng = np.random.default_rng(3)
    # low moves around the A.3 wafer (chips at 250…272 mm) and over placed chips at 200 mm
    pts = rng.uniform([185, 185], [285, 285], size=(300, 2))
    body = "".join(f"G0 X{x:.3f} Y{y:.3f} Z{z}\n" + ("G4 P500\nG0 Z10\n" if i % 7 == 0 else "")
                   for i, ((x, y), z) in enumerate(zip(pts, rng.choice([0.5, 1.0, 10.0], 300),
                                                       strict=True)))
    prog = "G28\nT0\nM660 H0 Z0\n" + body

    def strikes():
        res = run_program(prog, PROFILE, record_moves=False, max_findings_per_code=100_000)
        return [(f.line, f.code) for f in res.findings]

    fast = strikes()
    monkeypatch.setattr(ChipTracker, "clear_box", lambda self, *box: False)
    assert fast == strikes() and ("low-travel" in {c for _, c in fast})
