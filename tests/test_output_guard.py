"""One output rule for every command that writes (gam.io.guard_outputs): no command writes over
one of its own inputs — by the same name, a symlink, a hard link, or standard output appended
onto it — nor two outputs to one file. Each case: exit status 2, one line on stderr naming the
option, and the input byte for byte unchanged. In process (fast tier); the subprocess corpus is
tests/test_fuzz_cli.py.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from gam import cli

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"
PROFILE = DATA / "machines" / "hyrel.toml"
PROGRAM = DATA / "gcode" / "appendix_a3.gcode"
GRID = ["gcode", "pick-place", "--from", "250,250,5,5", "--to", "180,180,5,5,5.5"]


def _copy(src: Path, dst: Path) -> Path:
    dst.write_bytes(src.read_bytes())
    return dst


def _gam(argv, capsys, stdout_onto: Path | None = None):
    """``gam argv`` in process; with ``stdout_onto``, fd 1 is that file opened for appending
    (as ``>> FILE`` would: the shell has not truncated it)."""
    saved = None
    if stdout_onto is not None:
        saved = os.dup(1)
        fd = os.open(stdout_onto, os.O_WRONLY | os.O_APPEND)
        os.dup2(fd, 1)
        os.close(fd)
    try:
        try:
            rc = cli.main([str(a) for a in argv])
        except SystemExit as exc:
            rc = exc.code
    finally:
        if saved is not None:
            os.dup2(saved, 1)
            os.close(saved)
    return rc, capsys.readouterr()


@pytest.fixture
def inputs(tmp_path):
    """Private copies of one input of each kind (commands must not touch data/)."""
    return {"grasp": _copy(DATA / "grasps" / "four_point.toml", tmp_path / "g.toml"),
            "placement": _copy(DATA / "trials" / "placement.csv", tmp_path / "p.csv"),
            "pull": _copy(DATA / "trials" / "pull.csv", tmp_path / "pull.csv"),
            "space": _copy(TINY, tmp_path / "s.toml"),
            "program": _copy(PROGRAM, tmp_path / "a3.gcode"),
            "machine": _copy(PROFILE, tmp_path / "m.toml"),
            "model": _copy(DATA / "machines" / "placement_model.toml",
                           tmp_path / "placement_model.toml")}


def _cases(i, tmp_path):
    """(argv, stdout onto, the input at risk, words of the refusal)."""
    hard = tmp_path / "hard.parquet"
    os.link(i["space"], hard)
    link = tmp_path / "link.csv"
    link.symlink_to(i["program"])
    return [
        (["gws", i["grasp"]], i["grasp"], i["grasp"], "standard output"),
        (["plate", "--grasp", i["grasp"]], i["grasp"], i["grasp"], "standard output"),
        (["trials", "placement", i["placement"], "--bootstrap", "0"], i["placement"],
         i["placement"], "standard output"),
        (["trials", "pull", i["pull"]], i["pull"], i["pull"], "standard output"),
        (["design", "sweep", i["space"], "--n", "4", "--out", hard], None, i["space"],
         "is the input SPACE.toml"),
        (["design", "optimize", i["space"], "--out", tmp_path / "o.parquet", "--best-grasp",
          i["space"]], None, i["space"], "is the input SPACE.toml"),
        (["design", "optimize", i["space"], "--out", tmp_path / "o.parquet", "--best-grasp",
          tmp_path / "o.parquet"], None, i["space"], "must be a .toml"),
        (["design", "sweep", i["space"], "--n", "4", "--out", tmp_path / "o.parquet"],
         i["space"], i["space"], "standard output"),
        (["emulate", i["program"], "--log", i["program"]], None, i["program"],
         "is the input program"),
        (["emulate", i["program"], "--log", link], None, i["program"], "is the input program"),
        (["emulate", i["program"], "--machine", i["machine"], "--placements", i["machine"]],
         None, i["machine"], "is the input --machine"),
        (["emulate", i["program"], "--log", tmp_path / "x.csv", "--placements",
          tmp_path / "x.csv"], None, i["program"], "is also the output of --log"),
        (["emulate", i["program"]], i["program"], i["program"], "standard output"),
        ([*GRID, "--machine", i["machine"], "-o", i["machine"]], None, i["machine"],
         "is the input --machine"),
        ([*GRID, "--machine", i["machine"]], i["machine"], i["machine"], "standard output"),
        (["serve", "--tcp", "127.0.0.1:0", "--machine", i["machine"], "--report",
          i["machine"]], None, i["machine"], "is the input --machine"),
        (["serve", "--link", i["machine"], "--machine", i["machine"]], None, i["machine"],
         "is the input --machine"),
    ]


def test_no_command_writes_over_its_inputs(inputs, tmp_path, capsys):
    before = {p: p.read_bytes() for p in inputs.values()}
    for argv, onto, at_risk, words in _cases(inputs, tmp_path):
        rc, cap = _gam(argv, capsys, onto)
        assert rc == 2, (argv, cap.err)
        assert cap.err.count("\n") == 1 and words in cap.err, (argv, cap.err)
        assert at_risk.read_bytes() == before[at_risk], argv
    assert {p: p.read_bytes() for p in inputs.values()} == before
    assert not (tmp_path / "o.parquet").exists() and not (tmp_path / "x.csv").exists()


def test_ledger_collate_never_writes_over_a_part(tmp_path, capsys):
    (tmp_path / "ledger").mkdir()
    part = tmp_path / "ledger" / "p.csv"
    part.write_text("id,section,quantity,unit,thesis_value,computed_value,tolerance,status,note,"
                    "source\na,T 3.2,x,N,1,1,0.01,reproduced,,01_x\n")
    before = part.read_bytes()
    os.link(part, tmp_path / "ledger.md")
    rc, cap = _gam(["ledger", "collate", tmp_path], capsys)
    assert rc == 2 and cap.err.count("\n") == 1 and "destroy" in cap.err
    (tmp_path / "ledger.md").unlink()
    rc, cap = _gam(["ledger", "collate", tmp_path], capsys, stdout_onto=part)
    assert rc == 2 and "standard output" in cap.err
    assert part.read_bytes() == before and not (tmp_path / "ledger.csv").exists()


@pytest.mark.parametrize("argv", [
    ["design", "sweep", TINY, "--n", "4", "--out"],
    ["emulate", PROGRAM, "--log"],
    [*GRID, "-o"],
])
@pytest.mark.parametrize("name", ["a" * 300 + ".x", "a" * 300 + "/x.x", "nul\0.x"])
def test_output_names_the_system_cannot_take_are_one_line(argv, name, tmp_path, capsys):
    out = str(tmp_path / name)
    if argv[0] == "design":
        out = out.replace(".x", ".parquet")
    rc, cap = _gam([*argv, out], capsys)
    assert rc == 2 and cap.err.count("\n") == 1 and "Traceback" not in cap.err
    assert argv[-1] in cap.err
    assert os.listdir(tmp_path) == []


def test_a_write_that_fails_leaves_nothing(tmp_path, monkeypatch):
    """A full disk while the table is written: one InputError naming the output and its option;
    no temporary file is left and the old file is unchanged."""
    import errno

    import pandas as pd

    from gam import io
    from gam.errors import InputError

    target = tmp_path / "t.csv"
    target.write_text("old\n")

    def full(self, path, **kw):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, "to_csv", full)
    with pytest.raises(InputError, match="no space|No space") as e:
        io.write_csv(pd.DataFrame({"a": [1]}), target, field="--log")
    assert e.value.field == "--log" and str(target) in str(e.value)
    assert os.listdir(tmp_path) == ["t.csv"] and target.read_text() == "old\n"
