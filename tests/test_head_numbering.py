"""How ``M660 H`` numbers the heads relative to ``T`` (the profile's ``heads.m660_h_base``),
on small hand-written programs: which head an offset lands on under each reading, what the
A.3 pattern (a move between ``T6`` and ``M660 H7``) gives under both, and the generator."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gam.emulator import load_profile, load_workspace, pick_and_place_program, run_program
from gam.errors import InputError
from gam.reports import emulator as report

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "data" / "machines" / "hyrel.toml"


def profile(base: int):
    return load_profile(PROFILE).with_(m660_h_base=base)


def unset(text: str, base: int) -> list:
    r = run_program(text, profile(base))
    return [f for f in r.errors if f.code == "offset-unset"]


def test_the_shipped_profile_counts_h_like_t():
    assert load_profile(PROFILE).m660_h_base == 0


@pytest.mark.parametrize("h, base, ok", [(7, 0, False), (7, 1, True), (6, 0, True), (6, 1, False)])
def test_which_head_an_offset_lands_on(h, base, ok):
    # T6 then M660 H<h>: under base b the offset belongs to head h - b; head 6 moves at line 3
    found = unset(f"G28\nT6\nM660 H{h} Z0\nG0 X10 Y10 Z10\n", base)
    assert (found == []) is ok
    if not ok:
        assert found[0].line == 4 and "head 6 (selected by T6 at line 2)" in found[0].message
        # the message names the head the offset did land on, by its T number, and the H word
        assert f"head {h - base}'s (M660 H{h}, line 3) offset instead" in found[0].message


@pytest.mark.parametrize("base, late", [(0, "the program sets head 7's (M660 H7, line 4)"),
                                        (1, "M660 H7 comes only at line 4")])
def test_a_move_before_any_offset_is_an_error_in_either_reading(base, late):
    text = "G28\nT6\nG0 X10 Y10 Z10\nM660 H7 Z0\nG0 X20\n"
    found = unset(text, base)
    assert [f.line for f in found] == [3] and late in found[0].message


def test_study_states_only_what_both_readings_share():
    text = "G28\nT6\nG0 X10 Y10 Z10\nM660 H7 Z0\nG0 X20\n"
    ws = load_workspace(PROFILE)
    table = report.head_numbering_study(text, load_profile(PROFILE), ws)
    assert table["m660_h_base"].tolist() == [0, 1]
    assert table["offset_unset_lines"].tolist() == ["3", "3"]
    assert table["profile_default"].tolist() == [True, False]
    md = report.head_numbering_markdown(table)
    assert "In either reading, line 3 moves before line 4 sets any tool offset." in md
    assert "differ in which head's offset M660 sets" in md
    # a program whose offset comes first and addresses T's own number: clean only under base 0
    clean = report.head_numbering_study("T2\nM660 H2 Z0\nG28\nG0 X10 Y10 Z10\n",
                                        load_profile(PROFILE), ws)
    assert clean["offset_unset_lines"].tolist() == ["", "4"]
    assert "In either reading" not in report.head_numbering_markdown(clean)


@pytest.mark.parametrize("base, bad, good", [(0, "H10", "H9"), (1, "H0", "H10")])
def test_unknown_heads_follow_the_numbering(base, bad, good):
    # ten heads: H0 … H9 when H counts like T, H1 … H10 when it counts from 1
    r = run_program(f"M660 {bad} Z0\nM660 {good} Z0\n", profile(base))
    assert [(f.line, f.code) for f in r.errors] == [(1, "unknown-head")]


def test_generator_writes_the_profiles_numbering():
    picks = np.array([[250e-3, 250e-3]])
    places = np.array([[200e-3, 200e-3]])
    for base in (0, 1):
        text = pick_and_place_program(picks, places, head=6, m660_h_base=base)
        assert f"M660 H{6 + base} Z0" in text
        assert unset(text, base) == [] and len(unset(text, 1 - base)) == 1


def test_bad_numbering_names_the_field(tmp_path):
    p = tmp_path / "m.toml"
    p.write_text(PROFILE.read_text().replace("m660_h_base = 0", "m660_h_base = 2"))
    with pytest.raises(InputError) as e:
        load_profile(p)
    assert e.value.field == "heads.m660_h_base" and e.value.line is not None
