"""Hostile input: every bad program, profile or option ends as an error on its line (or an
InputError naming file, line and field) — never a hang, a traceback or a silently wrong number."""

from __future__ import annotations

import json
import math
import os
import stat
from pathlib import Path

import pytest

from gam.cli import main
from gam.emulator import load_profile, load_workspace, run_program
from gam.emulator.gcode import checksum, parse, parse_line, split_lines
from gam.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "data" / "machines" / "hyrel.toml"
A3 = ROOT / "data" / "gcode" / "appendix_a3.gcode"
HEAD = "G28\nT0\nM660 H0 Z0\n"          # homed, head 0 with its offset set (lines 1-3)


def run(text, **kw):
    return run_program(text, PROFILE, **kw)


def found(res):
    return [(f.line, f.code) for f in res.findings]


# ----------------------------------------------------------------------------- tokenizer
def test_bad_character_after_many_words_is_reported_not_backtracked():
    # the old whole-line pattern took exponential time here; 20 000 words must be immediate
    line = "G0 " + " ".join(f"{a}123456" for a in "XYZ") + " A1" * 20000 + " !"
    with pytest.raises(InputError, match="given twice|malformed"):
        parse_line(line, 7)
    line = "G0 X1 Y2 Z3 " + "(c)" * 50000 + " !"
    with pytest.raises(InputError, match="malformed G-code near '!'") as e:
        parse_line(line, 7)
    assert e.value.line == 7


@pytest.mark.parametrize("text", [
    "G" + "9" * 400, "T" + "9" * 400, "M660 H" + "9" * 400 + " Z0", "G4 P" + "9" * 400,
    "G1 X" + "9" * 400 + " F100", "G1 X1 F0." + "0" * 320 + "1",
])
def test_overflowing_and_subnormal_numbers_are_errors_on_their_line(text):
    res = run(HEAD + text + "\nG0 X1\n")
    assert (4, "malformed") in found(res)
    assert math.isfinite(res.cycle_time_s) and res.errors


def test_exponents_are_not_numbers():
    # F1e-320 is the words F1 and E-320: G1 does not take E
    res = run(HEAD + "G1 X1 F1e-320\n")
    assert found(res) == [(4, "unknown-word")]


def test_huge_finite_moves_give_errors_and_a_finite_time():
    big = "9" * 300
    res = run(HEAD + f"G1 X{big} Y{big} F100\nG0 X{big} Y-{big}\nG4 P1\n")
    lines = [ln for ln, c in found(res)]
    assert 4 in lines and 5 in lines and math.isfinite(res.cycle_time_s)
    # out-of-limits moves stop at the limits (software endstops): nothing overflows later
    assert res.moves[-1, 4] == pytest.approx(0.4) and res.moves[-1, 5] == pytest.approx(0.0)


def test_accumulated_time_overflow_is_an_error():
    dwell = "G4 S" + "9" * 308 + "\n"          # 1e308 s: the second one overflows the sum
    res = run(HEAD + dwell * 3)
    assert "malformed" in [c for _, c in found(res)] and math.isfinite(res.cycle_time_s)


# ----------------------------------------------------------------------------- line ends
@pytest.mark.parametrize("sep", ["\f", "\v", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"])
def test_only_newline_characters_end_lines(sep):
    # a commented-out move after the separator stays commented out
    res = run(HEAD + f"; note{sep}G0 X500\nG0 X500\n")
    assert found(res) == [(5, "out-of-limits")]
    # outside a comment the character is malformed, on the line it is written on
    res = run(HEAD + f"G0 X1{sep}G0 X2\nG0 X500\n")
    assert found(res) == [(4, "malformed"), (5, "out-of-limits")]


@pytest.mark.parametrize("eol", ["\n", "\r\n", "\r"])
def test_newline_conventions(eol):
    res = run(eol.join(["G28", "T0", "M660 H0 Z0", "", "G0 X500"]) + eol)
    assert found(res) == [(5, "out-of-limits")]


def test_split_lines_reference_cases():
    assert split_lines("a\r\nb\rc\nd") == ["a", "b", "c", "d"]
    assert split_lines("a\r\r\nb\n") == ["a", "", "b"]
    assert split_lines("\ufeffG28\n") == ["G28"]
    assert split_lines("") == []


def test_files_stream_with_the_same_lines(tmp_path):
    p = tmp_path / "p.gcode"
    p.write_bytes(b"\xef\xbb\xbfG28\r\nT0\rM660 H0 Z0\n\nG0 X500\r")
    assert found(run_program(p, PROFILE)) == [(5, "out-of-limits")]


def test_invalid_utf8_names_line_and_byte(tmp_path):
    p = tmp_path / "p.gcode"
    p.write_bytes(b"G28\nG0 X1 \xff\nG0 X500\n")
    res = run_program(p, PROFILE)
    f = res.findings[0]
    assert (f.line, f.code) == (2, "malformed")
    assert "byte 10 of the file" in f.message and "byte 7 of the line" in f.message
    assert (3, "out-of-limits") in found(res)


def test_chunk_boundaries_do_not_split_crlf(tmp_path, monkeypatch):
    import gam.emulator.gcode as g
    p = tmp_path / "p.gcode"
    p.write_bytes(b"G28\r\nT0\r\nM660 H0 Z0\r\nG0 X500\r\n")
    real = g._chunks
    monkeypatch.setattr(g, "_chunks", lambda fh, size=4: real(fh, 4))
    assert found(run_program(p, PROFILE)) == [(4, "out-of-limits")]


# ----------------------------------------------------------------------------- dialect
def test_line_numbers_and_checksums():
    body = "N12 G0 X500"
    good = f"{body}*{checksum(body)}"
    assert checksum("N3 G28") == 0x4E ^ 0x33 ^ 0x20 ^ 0x47 ^ 0x32 ^ 0x38   # by hand
    assert parse_line(good).commands == ("G0",) and parse_line(good).words == {"X": 500.0}
    assert parse_line("N10") is None and parse_line("N10 ; comment") is None
    bad = f"{body}*{(checksum(body) + 1) % 256}"
    res = run(HEAD + good + "\n" + bad + "\n")
    assert found(res) == [(4, "out-of-limits"), (5, "malformed")]
    assert "checksum" in res.findings[1].message


def test_string_commands_take_the_rest_of_the_line():
    b = parse_line("M117 Pick (chip 3) ; comment")
    assert b.commands == ("M117",) and b.text == "Pick (chip 3)" and b.words == {}
    # as in Marlin, '*' ends the text: it starts the checksum
    line = "N5 M117 hi there "
    assert parse_line(f"{line}*{checksum(line)}").text == "hi there"
    with pytest.raises(InputError, match="checksum"):
        parse_line("M117 5 * 3")
    res = run(HEAD + "M117 Hello: X500 G1 ()\nM118 echo\n")
    assert not res.findings


def test_lenient_downgrades_any_unknown_command():
    res = run(HEAD + "M104 S200\nG29\nM999 X1\n", lenient=True)
    assert res.findings and not res.errors


def test_g0_feed_modes(tmp_path):
    prof = load_profile(PROFILE)
    ws = load_workspace(PROFILE)
    text = HEAD + "G0 X100 F600\nG0 X0\n"
    times = {m: run_program(text, prof.with_(g0_feed=m), ws).cycle_time_s
             for m in ("shared", "one-shot", "rapid")}
    # shared: the second G0 also runs at 10 mm/s; one-shot: only the first; rapid: neither
    assert times["shared"] > times["one-shot"] > times["rapid"]
    # shared: F on G0 is the feed of a later G1 too (no no-feed error)
    res = run_program(HEAD + "G0 X1 F600\nG1 X2\n", prof.with_(g0_feed="shared"), ws)
    assert not res.errors


def test_release_onto_a_wafer_chip_is_a_collision():
    res = run(HEAD + "G0 X250 Y250 Z10\nG0 Z0.5\nG4 P500\nG0 Z10\n"
              "G0 X255.5 Y250.5\nG0 Z0.5\nG4 P500\nG0 Z10\n")
    assert found(res) == [(10, "place-on-chip")]          # the second dwell releases
    assert [e.status for e in res.places] == ["place-on-chip"]


def test_failed_attempts_are_logged():
    res = run_program(A3, PROFILE)
    log = res.log_frame()
    assert list(log["status"]).count("pick-no-chip") == 4
    assert list(log["status"]).count("place-empty") == 4
    assert len(res.events_frame()) == 2


# ----------------------------------------------------------------------------- profiles
PROFILE_CASES = [
    ("chip_size_mm = [5.0, 5.0]", "chip_size_mm = [0.0, 5.0]", "workspace.wafer.chip_size_mm"),
    ("gap_mm = 0.5", "gap_mm = -0.5", "workspace.wafer.gap_mm"),
    ("chip_thickness_mm = 0.5", "chip_thickness_mm = 0", "workspace.wafer.chip_thickness_mm"),
    ("rim_mm = 0.5", "rim_mm = 2.5", "workspace.wafer.rim_mm"),
    ("nx = 5", "nx = 100000000000000000000", "workspace.wafer.nx"),
    ("origin_mm = [250.0, 250.0]", "origin_mm = [nan, 250.0]", "workspace.wafer.origin_mm"),
    ("min_mm = [175.0, 175.0]", "min_mm = [230.0, 175.0]", "workspace.substrate.max_mm"),
    ("max_feed_mm_s = [150.0, 150.0, 15.0]", "max_feed_mm_s = [150.0, 1e-310, 15.0]",
     "axes.max_feed_mm_s"),
    ("max_accel_mm_s2 = [1500.0, 1500.0, 200.0]", "max_accel_mm_s2 = [1500.0, 0, 200.0]",
     "axes.max_accel_mm_s2"),
    ("homing_time_s = 0.0", "homing_time_s = -1.0", "axes.homing_time_s"),
    ("home_mm = [0.0, 0.0, 0.0]", "home_mm = [-5.0, 0.0, 0.0]", "axes.home_mm"),
    ("max_mm = [400.0, 300.0, 200.0]", "max_mm = [400.0, 0.0, 200.0]", "axes.max_mm"),
    ("count = 10", "count = 0", "heads.count"),
    ("default = 0", "default = 10", "heads.default"),
    ("offsets_mm = {}", "offsets_mm = {12 = 1.0}", "heads.offsets_mm.12"),
    ('on = ["M7"]', 'on = ["G1"]', "vacuum.on"),
    ('on = ["M7"]', 'on = ["M9"]', "vacuum.off"),
    ('on = ["M7"]', 'on = ["X7"]', "vacuum.on"),
    ("pick_dwell_min_s = 0.25", "pick_dwell_min_s = nan", "events.pick_dwell_min_s"),
    ("pick_height_mm = 0.5", "pick_height_mm = 500", "events.pick_height_mm"),
    ("height_tolerance_mm = 0.05", "height_tolerance_mm = -0.05", "events.height_tolerance_mm"),
    ("capture_range_mm = 0.25", "capture_range_mm = -0.25", "events.capture_range_mm"),
    ("safe_travel_height_mm = 2.0", "safe_travel_height_mm = -2.0",
     "safety.safe_travel_height_mm"),
    ('unknown_commands = "error"', 'unknown_commands = "maybe"', "safety.unknown_commands"),
    ('g0_feed = "one-shot"', 'g0_feed = "fast"', "dialect.g0_feed"),
    ('string_commands = ["M117", "M118"]', 'string_commands = ["M660"]',
     "dialect.string_commands"),
    ('design = "four_point"', 'design = "4point"', "workspace.gripper.design"),
]


@pytest.mark.parametrize("old, new, field", PROFILE_CASES, ids=[c[2] for c in PROFILE_CASES])
def test_every_profile_field_is_range_checked(tmp_path, old, new, field):
    text = PROFILE.read_text()
    assert old in text
    p = tmp_path / "m.toml"
    p.write_text(text.replace(old, new, 1))
    with pytest.raises(InputError) as e:
        load_profile(p)
        load_workspace(p)
    assert e.value.field == field and e.value.file == str(p)
    # the line named is the field's own (or, for a pair of fields, its partner's)
    written = p.read_text().splitlines()[e.value.line - 1]
    assert str(e.value).startswith(f"{p}:{e.value.line}: field '{field}': ")
    assert written.split("=")[0].strip() in (new.split("=")[0].strip(), field.split(".")[-1])


def test_capture_range_of_half_the_pitch_is_refused():
    prof = load_profile(PROFILE).with_(capture_range=2.75e-3)
    with pytest.raises(InputError, match="half the wafer pitch"):
        run_program(HEAD, prof, load_workspace(PROFILE))


# ----------------------------------------------------------------------------- CLI
def _cli(capsys, *argv):
    rc = main(["emulate", *map(str, argv)])
    out, err = capsys.readouterr()
    assert rc in (0, 2)
    return rc, out, err


@pytest.mark.parametrize("wafer", ["nan,250,5,5", "250,inf,5,5", "250,250,5,-1",
                                   "250,250,12345678901234567890,5", "250,250,1e3,5",
                                   "250,250,5.5,5", "1e400,0"])
def test_wafer_option_rejects_bad_values(capsys, wafer):
    rc, out, err = _cli(capsys, A3, "--wafer", wafer)
    assert rc == 2 and "--wafer" in err and err.count("\n") == 1


def test_huge_wafer_costs_nothing(capsys):
    rc, out, err = _cli(capsys, A3, "--json", "--wafer", "250,250,100000,100000")
    assert rc == 2 and json.loads(out)["picks"] == 1


def test_outputs_refuse_directories_and_special_files(tmp_path, capsys):
    rc, _, err = _cli(capsys, A3, "--log", tmp_path)
    assert rc == 2 and "--log" in err and "directory" in err and err.count("\n") == 1
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    rc, _, err = _cli(capsys, A3, "--placements", fifo)
    assert rc == 2 and "regular file" in err


def test_outputs_through_a_symlink_keep_the_link(tmp_path, capsys):
    target, link = tmp_path / "real.csv", tmp_path / "link.csv"
    target.write_text("old\n")
    link.symlink_to(target)
    old = os.umask(0o022)
    try:
        _cli(capsys, A3, "--log", link)
    finally:
        os.umask(old)
    assert link.is_symlink() and target.read_text().startswith("kind,chip")
    assert stat.S_IMODE(target.stat().st_mode) == 0o644


def test_gripper_by_name_or_path(tmp_path, capsys):
    rc, out, _ = _cli(capsys, A3, "--json", "--gripper", "three_point")
    assert json.loads(out)["picks"] == 1
    rc, out, _ = _cli(capsys, A3, "--json", "--gripper", ROOT / "data/grasps/surface.toml")
    assert json.loads(out)["picks"] == 1
    rc, _, err = _cli(capsys, A3, "--gripper", "no_such_gripper")
    assert rc == 2 and "no such grasp file" in err
    rc, _, err = _cli(capsys, A3, "--gripper", "bad name!")
    assert rc == 2 and "--gripper" in err


def test_cli_never_tracebacks_on_hostile_programs(tmp_path, capsys):
    cases = [b"\xff\xfe\x00", b"G0 X" + b"9" * 400 + b"\n", b"(" * 1000, b"\x00\x01\x02",
             b"G4 P" + b"1" * 5000, b"N1*999999999\n", b"M117 \xc3\n"]
    for i, data in enumerate(cases):
        p = tmp_path / f"h{i}.gcode"
        p.write_bytes(data)
        rc, _, err = _cli(capsys, p)
        assert rc == 2 and err.count("\n") == 1


def test_parse_collects_every_problem():
    blocks, problems = parse("G0 X" + "9" * 400 + "\nG0 X1\nG1 X1*1\n", errors="collect")
    assert [ln for ln, _ in problems] == [1, 3] and [b.line for b in blocks] == [2]


def test_bad_seed_and_machine_options_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["emulate", str(A3), "--seed", "-1"])
    assert e.value.code == 2 and "--seed" in capsys.readouterr().err
    rc, _, err = _cli(capsys, A3, "--machine", tmp_path)
    assert rc == 2 and "not a regular file" in err


def test_over_long_lines_are_skipped_with_an_error(tmp_path, monkeypatch):
    import gam.emulator.gcode as g
    monkeypatch.setattr(g, "MAX_LINE_BYTES", 16)
    real = g._chunks
    monkeypatch.setattr(g, "_chunks", lambda fh, size=4: real(fh, 4))
    p = tmp_path / "p.gcode"
    p.write_bytes(b"G28\nT0\nM660 H0 Z0\n" + b"G0 X1 " * 20 + b"\r\nG0 X500\n")
    res = run_program(p, PROFILE)
    assert found(res) == [(4, "malformed"), (5, "out-of-limits")]
    assert "longer than 16 bytes" in res.findings[0].message
