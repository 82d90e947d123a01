"""The G-code tokenizer/parser: every command form of the A.3 dialect and malformed lines."""

from __future__ import annotations

import pytest

from gam.emulator.gcode import parse, parse_line
from gam.errors import InputError


@pytest.mark.parametrize("text, commands, words", [
    ("G0 X250 Y250 Z10", ("G0",), {"X": 250.0, "Y": 250.0, "Z": 10.0}),
    ("G1 X-2.5 Y.5 F1200", ("G1",), {"X": -2.5, "Y": 0.5, "F": 1200.0}),
    ("g1x1y2", ("G1",), {"X": 1.0, "Y": 2.0}),                 # case, no spaces
    ("G00 X1", ("G0",), {"X": 1.0}),                          # leading zero
    ("G1.0 X1", ("G1",), {"X": 1.0}),
    ("G4 P500", ("G4",), {"P": 500.0}),
    ("G4 S0.5", ("G4",), {"S": 0.5}),
    ("G28", ("G28",), {}),
    ("G28 X Y", ("G28",), {"X": None, "Y": None}),              # bare axis letters
    ("T6", ("T6",), {}),
    ("M660 H7 Z0", ("M660",), {"H": 7.0, "Z": 0.0}),
    ("M660 H7 Z-1.25 D0.8", ("M660",), {"H": 7.0, "Z": -1.25, "D": 0.8}),
    ("M6 T1", ("M6",), {"T": 1.0}),                           # T is an M-code's parameter
    ("G90 G0 X1", ("G90", "G0"), {"X": 1.0}),
    ("G91", ("G91",), {}),
    ("G92 X0 Y0 Z0", ("G92",), {"X": 0.0, "Y": 0.0, "Z": 0.0}),
    ("M400", ("M400",), {}),
    ("N10 G1 X1", ("G1",), {"X": 1.0}),                       # line number dropped
    ("G0 X1 ; comment (with parens", ("G0",), {"X": 1.0}),
    ("G0 (rapid) X1 (to x=1; really)", ("G0",), {"X": 1.0}),  # ';' inside ( ) is comment
    ("X5 Y6", (), {"X": 5.0, "Y": 6.0}),                       # modal motion
    ("G2.1 X1", ("G2.1",), {"X": 1.0}),
])
def test_command_forms(text, commands, words):
    b = parse_line(text, 3)
    assert b.line == 3 and b.commands == commands and b.words == words


@pytest.mark.parametrize("text", ["", "   ", "; only a comment", "(only a comment)", "%"])
def test_blank_and_comment_lines(text):
    assert parse_line(text) is None


@pytest.mark.parametrize("text, fragment", [
    ("G0 X1 5", "malformed"),              # number with no letter
    ("G0 X1.2.3", "malformed"),
    ("G0 X1 (unclosed", "unclosed"),
    ("G0 X1 )", "without '('"),
    ("G0 (a (b) c) X1", "nested"),
    ("G X1", "without a number"),
    ("G0 X1 X2", "twice"),
    ("G1 X1 *57", "malformed"),            # wrong checksum (the XOR of "G1 X1 " is 31)
    ("G-1", "negative"),
    ("G0 X=1", "malformed"),
])
def test_malformed_lines_raise_with_line_number(text, fragment):
    with pytest.raises(InputError) as exc:
        parse_line(text, 42, file="p.gcode")
    assert exc.value.line == 42
    assert "p.gcode:42:" in str(exc.value)
    assert fragment in str(exc.value)


def test_parse_program_keeps_line_numbers():
    text = "G28 ; home\n\n; comment\nT6\nG0 X1\n"
    blocks = parse(text)
    assert [b.line for b in blocks] == [1, 4, 5]
    assert [b.commands for b in blocks] == [("G28",), ("T6",), ("G0",)]


def test_parse_raise_reports_first_bad_line():
    with pytest.raises(InputError) as exc:
        parse("G28\nG0 X1\nG0 X1 5\nG0 Y1 2\n", file="bad.gcode")
    assert exc.value.line == 3


def test_parse_collect_skips_and_reports_all_bad_lines():
    blocks, problems = parse("G28\nG0 X1 5\nG0 X2\nG0 (x\n", errors="collect")
    assert [b.line for b in blocks] == [1, 3]
    assert [ln for ln, _ in problems] == [2, 4]


def test_appendix_a3_parses(root):
    blocks = parse((root / "data" / "gcode" / "appendix_a3.gcode").read_text())
    cmds = [b.commands[0] for b in blocks]
    assert cmds.count("G4") == 10 and cmds.count("G28") == 2
    assert blocks[1].commands == ("T6",) and blocks[3].words == {"H": 7.0, "Z": 0.0}


def test_a_letter_o_typed_for_a_zero_is_a_bad_number_of_its_word():
    """``G4 P5OO`` (O for 0) is a bad number for P, not 'word O given twice'; a bare word
    after a number (``G28 X0 Y``) stays legal."""
    from gam.emulator.gcode import parse_line
    from gam.errors import InputError

    for text, field in (("G4 P5OO", "P"), ("G0 X1O.5", "X")):
        with pytest.raises(InputError) as e:
            parse_line(text)
        assert e.value.field == field and "letter O where a zero was meant" in e.value.message
    parse_line("G28 X0 Y")
