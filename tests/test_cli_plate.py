"""``gam plate`` as a user meets it: JSON keys, nulls for singular quantities, exit 2 on bad input."""

from __future__ import annotations

import json

import pytest

from gam.cli import main

KEYS = ("w_max", "Mx_max", "My_max", "Qx_max", "Qy_max", "Vx_max", "Vy_max", "corner_reaction")


def run(capsys, *argv):
    rc = main(["plate", *argv])
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_simply_supported_square_json(capsys):
    rc, out, _ = run(capsys, "--size", "5", "5", "--nu", "0.3", "--edges", "SSSS", "--json")
    assert rc == 0
    res = json.loads(out)
    assert all(k in res for k in KEYS) and res["singular"] == []
    assert res["w_max"] == pytest.approx(0.00406, rel=5e-3)
    assert res["Qx_max"] == pytest.approx(0.338, rel=5e-3)
    assert res["Vx_max"] == pytest.approx(0.420, rel=5e-3)
    assert res["corner_reaction"] == pytest.approx(0.065, rel=5e-3)
    assert res["method"] == "series"


def test_fem_and_series_agree_through_the_cli(capsys):
    _, a, _ = run(capsys, "--size", "4", "6", "--edges", "SSFF", "--json", "--method", "series")
    _, b, _ = run(capsys, "--size", "4", "6", "--edges", "SSFF", "--json", "--method", "fem",
                  "--mesh", "12")
    a, b = json.loads(a), json.loads(b)
    for k in ("w_max", "Mx_max", "Qx_max"):
        assert b[k] == pytest.approx(a[k], rel=1e-3)


def test_corner_points_singular_shear_is_null(capsys):
    rc, out, _ = run(capsys, "--size", "5", "5", "--nu", "0.25", "--edges", "FFFF",
                     "--points", "corners", "--mesh", "8", "--json")
    assert rc == 0
    res = json.loads(out)
    assert res["Qx_max"] is None and "Qx_max" in res["singular"]
    assert res["corner_reaction"] == pytest.approx(0.25, rel=1e-6)
    assert sum(res["point_reactions"]) == pytest.approx(1.0, rel=1e-9)


def test_points_in_mm_and_text_output(capsys):
    rc, out, _ = run(capsys, "--edges", "FFFF", "--points", "0.5:0.5,4.5:0.5,2.5:4.5",
                     "--mesh", "16")
    assert rc == 0 and "singular" in out and "point reactions" in out


@pytest.mark.parametrize("argv", [
    ["--edges", "SSXS"],
    ["--edges", "SSS"],
    ["--size", "5", "-1"],
    ["--size", "5", "nan"],
    ["--nu", "0.6"],
    ["--edges", "FFFF"],                               # a mechanism
    ["--edges", "FFFF", "--points", "0:0,9:9,1:1"],    # outside the plate
    ["--edges", "FFFF", "--points", "1:2:3"],
    ["--edges", "FFFF", "--points", "a:b,1:1,2:2"],
    ["--edges", "CCCC", "--method", "series"],
    ["--edges", "SSSS", "--method", "magic"],
    ["--edges", "SSSS", "--method", "fem", "--mesh", "1"],
    ["--size", "5"],
    ["--edges", "FFFF", "--points", "0.5:0.5,4.5:0.5,2.5:4.5", "--mesh", "4"],  # no refinement
])
def test_bad_arguments_exit_2(capsys, argv):
    try:
        rc = main(["plate", *argv])
    except SystemExit as exc:  # argparse's own errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2
    assert "Traceback" not in err and err.strip()


def test_load_gives_units_textbook_values(capsys):
    # simply supported square, 0.75 N over 5 × 5 mm: q = 0.03 N/mm², q a = 0.15 N/mm;
    # T&WK Table 8: Qx max = 0.338 q a = 0.0507 N/mm, τ = 3Q/(2t) = 152 kPa at t = 0.5 mm;
    # w = 0.00406 q a⁴/D
    for load in (["--q", "0.03"], ["--total-load", "0.75"]):
        rc, out, _ = run(capsys, "--edges", "SSSS", "--json", *load)
        assert rc == 0
        res = json.loads(out)
        d = res["dimensional"]
        assert d["load"]["q_N_per_mm2"] == pytest.approx(0.03)
        assert d["load"]["qa_N_per_mm"] == pytest.approx(0.15)
        assert d["load"]["total_N"] == pytest.approx(0.75)
        assert d["Qx_max_N_per_mm"] == pytest.approx(0.338 * 0.15, rel=5e-3)
        assert d["tau_Qx_max_kPa"] == pytest.approx(1.5 * 0.338 * 0.15 / 0.5 * 1e3, rel=5e-3)
        D = 169e9 * 0.5e-3 ** 3 / (12 * (1 - 0.3 ** 2))
        assert d["w_max_um"] == pytest.approx(0.00406 * 0.03e6 * 5e-3 ** 4 / D * 1e6, rel=5e-3)
        assert res["Qx_max"] == pytest.approx(0.338, rel=5e-3)       # coefficients unchanged
    rc, out, _ = run(capsys, "--edges", "SSSS", "--total-load", "0.75")
    assert "N/mm" in out and "kPa" in out and "total 0.75 N" in out


def test_round_off_is_zero_and_singular_points_named(capsys):
    # a clamped-free plate has no corner force (no supported edge ends at a free corner twist):
    # its round-off of ~1e-16 must print as 0
    rc, out, _ = run(capsys, "--edges", "CCFF", "--mesh", "8", "--json")
    res = json.loads(out)
    assert res["corner_reaction"] == 0.0
    # Q is singular at the four clamped-free corners
    pts = sorted(map(tuple, res["singular_points"]["Qy_max"]))
    assert pts == [(0.0, 0.0), (0.0, 5.0), (5.0, 0.0), (5.0, 5.0)]
    rc, out, _ = run(capsys, "--edges", "CCFF", "--mesh", "8")
    assert "singular at (0, 0), (5, 0), (0, 5), (5, 5) mm" in out


@pytest.mark.parametrize("argv", [["--q", "0"], ["--total-load", "nan"],
                                  ["--q", "1", "--total-load", "1"]])
def test_bad_load_exit_2(capsys, argv):
    try:
        rc = main(["plate", *argv])
    except SystemExit as exc:
        rc = exc.code
    assert rc == 2 and "Traceback" not in capsys.readouterr().err
