"""Fuzzing the emulator's inputs: mutated programs (text and bytes) and mutated machine
profiles. Each run must end with an EmulationResult or an InputError — never another exception
— and quickly (hypothesis' deadline). Seeded (derandomize) and bounded (max_examples)."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gam.emulator import EmulationResult, load_profile, load_workspace, run_program
from gam.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "data" / "machines" / "hyrel.toml"
A3_LINES = (ROOT / "data" / "gcode" / "appendix_a3.gcode").read_text().split("\n")
PROFILE_LINES = PROFILE.read_text().split("\n")
PROF = load_profile(PROFILE)
WS = load_workspace(PROFILE)

# a NumPy overflow warning is a number silently gone wrong: fail on it
pytestmark = pytest.mark.filterwarnings("error")

FUZZ = settings(derandomize=True, max_examples=50, deadline=3000, database=None,
                suppress_health_check=[HealthCheck.too_slow])

# characters that have broken G-code parsers: separators, comment and checksum marks,
# signs, points, control characters, Unicode line separators, non-ASCII letters
ODD = st.sampled_from(list("GMTNXYZFPSHD*;()%+-. \t\r\n\f\v\x00\x1c\x85\u2028é9") + [
    "9" * 400, "9" * 300, "0." + "0" * 330 + "1", "0." + "0" * 290 + "1", "M117 ", "N7 ",
    "*0", "M7", "M9", "G91", "G92", "G28", "G4 P", "T99", "M660 H6 Z", "M2", "G1 F", "Z1 "])


@st.composite
def mutated_program(draw):
    lines = list(A3_LINES)
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["insert", "delete", "replace", "duplicate", "splice"]))
        if op == "insert":
            j = draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:j] + draw(ODD) + lines[i][j:]
        elif op == "delete":
            del lines[i]
            if not lines:
                lines = [""]
        elif op == "replace":
            lines[i] = "".join(draw(st.lists(ODD, max_size=8)))
        elif op == "duplicate":
            lines[i:i] = [lines[i]] * draw(st.integers(1, 5))
        else:
            lines[i] = lines[i] + " " + lines[draw(st.integers(0, len(lines) - 1))]
    return "\n".join(lines)


def _check(res):
    assert isinstance(res, EmulationResult)
    assert math.isfinite(res.cycle_time_s) and res.cycle_time_s >= 0
    assert all(f.line >= 1 for f in res.findings)
    res.summary()
    res.log_frame()


@FUZZ
@given(mutated_program(), st.booleans())
def test_mutated_programs(text, lenient):
    _check(run_program(text, PROF, WS, lenient=lenient))


@FUZZ
@given(mutated_program(), st.binary(max_size=8), st.integers(0, 2000))
def test_mutated_program_files(text, junk, at):
    data = text.encode("utf-8")
    data = data[:at] + junk + data[at:]
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "p.gcode"
        p.write_bytes(data)
        _check(run_program(p, PROF, WS))


VALUES = st.one_of(
    st.integers(-10 ** 25, 10 ** 25).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(
        lambda x: "nan" if x != x else ("inf" if x == math.inf else "-inf" if x == -math.inf
                                        else repr(x))),
    st.sampled_from(["1e-310", "0", "-0.0", "true", '"M7"', '"G1"', '"x"', "[]", "[0, 0]",
                     "[1e-320, 1, 1]", "[-1, -1, -1]", "[5, 5, 5, 5]", "{}", '["M7", "M7"]',
                     "{0 = 1e308}", '"shared"', '"warning"']),
    st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=2, max_size=3).map(str),
)


@st.composite
def mutated_profile(draw):
    lines = list(PROFILE_LINES)
    keyed = [i for i, ln in enumerate(lines) if "=" in ln and not ln.lstrip().startswith("#")]
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.sampled_from(keyed))
        key = lines[i].split("=", 1)[0]
        lines[i] = f"{key}= {draw(VALUES)}"
    return "\n".join(lines) + "\n"


@FUZZ
@given(mutated_profile())
def test_mutated_profiles(text):
    with tempfile.TemporaryDirectory() as d:
        machines = Path(d) / "data" / "machines"
        machines.mkdir(parents=True)
        p = machines / "m.toml"
        p.write_text(text, encoding="utf-8")
        try:
            prof, ws = load_profile(p), load_workspace(p)
            res = run_program("\n".join(A3_LINES), prof, ws)
        except InputError as exc:
            assert exc.file == str(p) or exc.field is not None
            return
        _check(res)
