"""Inversion of Table 3.2 (gam.gws.recover): the scan/root machinery on closed forms, and the
recovered parameters checked through an independent path (the corrected machinery configured
to the listing's conventions) against the thesis values (labelled references)."""

import math
from pathlib import Path

import numpy as np
import pytest

from gam.grasp import load_grasp
from gam.gws import (
    config_wrench_set,
    listing,
    listing_values,
    listing_wrench_set,
    recover,
)
from gam.gws.quality import epsilon
from gam.ledger import load_references

ROOT = Path(__file__).resolve().parents[1]
REFS = load_references(ROOT / "data")["thesis_value"]   # thesis values, labelled by id
TABLE_3_2 = {n: float(REFS[f"T3.2.{n}"]) for n in ("surface", "three_point", "four_point")}
TABLE_4_1_FOUR_POINT = float(REFS["T4.1.four_point.epsilon"])
TOL = 5e-5


def cfg(name):
    return load_grasp(ROOT / "data" / "grasps" / f"{name}.toml")


# --- the scan machinery on closed forms ------------------------------------------------------

def test_scan_finds_both_roots_of_sine_with_rounding_intervals():
    grid = np.linspace(0, math.pi, 37)
    sol = recover.scan_solutions(lambda x: {"s": math.sin(x)}, grid, 0.5, tol=1e-3)
    roots = sorted(r["x"] for r in sol if r["kind"] == "root")
    assert roots == pytest.approx([math.pi / 6, 5 * math.pi / 6], abs=1e-9)
    first = min(sol, key=lambda r: r["x"])
    assert first["x_lo"] == pytest.approx(math.asin(0.499), abs=1e-8)
    assert first["x_hi"] == pytest.approx(math.asin(0.501), abs=1e-8)


def test_scan_ignores_jumps_and_reports_touches():
    step = recover.scan_solutions(lambda x: {"h": float(x > 0.3)}, np.linspace(0, 1, 11), 0.5)
    assert step == []                                    # a discontinuity is not a root
    # x² comes within 1e-4 of −1e-5 near 0 without crossing it: a touch, |x| ≤ √(9e-5)
    touch = recover.scan_solutions(lambda x: {"q": x * x}, np.linspace(-1, 1, 201), -1e-5, tol=1e-4)
    assert [r["kind"] for r in touch] == ["touch"] and touch[0]["x"] == pytest.approx(0.0, abs=1e-12)
    assert touch[0]["x_hi"] == pytest.approx(math.sqrt(9e-5), rel=1e-6)
    assert touch[0]["x_lo"] == pytest.approx(-math.sqrt(9e-5), rel=1e-6)


# --- recovered parameters reproduce Table 3.2, by an independent path -------------------------

@pytest.mark.parametrize("name", ["surface", "three_point", "four_point"])
def test_recovered_config_reproduces_table_3_2(name):
    c = cfg(name)
    assert c.status == "recovered"
    port = listing.listing_a1(c.positions, c.tilt, c.mu, c.F_norm, c.n_rays)["FzTxTy"]
    # independent path: gam.gws.contacts/wrenches/quality with the listing's reference (centroid);
    # the listing's "FzTxTy" holds rows Ty, Tz, Fz, i.e. our FzTyTz
    ours = epsilon(config_wrench_set(c, reference="centroid"), "FzTyTz")
    assert ours == pytest.approx(port, abs=1e-12)
    assert abs(ours - TABLE_3_2[name]) <= TOL


def test_four_point_tilt_is_not_unique():
    sol = recover.tilt_solutions(listing.LISTING_T_PTS, TABLE_3_2["four_point"], step_deg=0.5)
    third = sol[(sol.subspace == "FzTxTy") & sol.admissible & (sol.kind == "root")]
    assert len(third) == 2
    assert third.tilt_deg.min() == pytest.approx(-16.73, abs=0.01)
    lo, hi = third.iloc[-1][["tilt_lo_deg", "tilt_hi_deg"]]
    assert lo <= math.degrees(cfg("four_point").tilt) <= hi       # the stored −12° is inside
    assert set(sol.subspace) == {"FxFyFz", "TxTyTz", "FzTxTy"}     # appears in every subspace


def test_surface_is_the_listing_as_printed():
    assert abs(listing.listing_a1()["FzTxTy"] - TABLE_3_2["surface"]) <= TOL
    cand = recover.surface_candidates().set_index("layout")
    # any square of corner contacts gives the same value (torques are divided by R) ...
    corners = cand.filter(like="corners", axis=0)["FzTxTy_N"]
    assert np.ptp(corners.to_numpy()) < 1e-12
    # ... a finer sampling of the same patch does not
    assert abs(cand.loc["grid 3x3", "FzTxTy_N"] - corners.iloc[0]) > 1e-2


def test_three_point_layout_classes_are_mirror_invariant():
    lay = recover.three_point_layouts()
    assert len(lay) == 15                      # C(8,3) = 56, minus 4 collinear, / mirror classes
    for pos in list(lay.values())[:5]:
        a = listing.listing_a1(pos, math.radians(-30))
        m = pos * np.array([-1.0, 1.0, 1.0])
        b = listing.listing_a1(m, math.radians(-30))
        assert [a[k] for k in a] == pytest.approx([b[k] for k in b], abs=1e-12)


def test_three_point_recovered_layout_is_one_of_several():
    lay = recover.three_point_layouts()
    sol = recover.three_point_solutions(TABLE_3_2["three_point"], layouts={
        k: lay[k] for k in ("C++|C+-|E-x", "C++|C-+|E-y")}, step_deg=1.0)
    third = sol[(sol.subspace == "FzTxTy") & (sol.kind == "root")]
    # the stored layout has a root near −62.5°; the same layout turned by 90° has none
    assert set(third.layout) == {"C++|C+-|E-x"}
    assert third.tilt_deg.iloc[0] == pytest.approx(math.degrees(cfg("three_point").tilt), abs=0.2)


def test_table_4_1_is_the_label_taken_at_its_word():
    """Table 4.1's four-point value: same recovered grasp, rows Fz, Tx, Ty of the listing's set."""
    c = cfg("four_point")
    W = listing_wrench_set(c)
    assert abs(epsilon(W, "FzTxTy") - TABLE_4_1_FOUR_POINT) <= TOL
    assert abs(listing_values(c)["FzTxTy"] - TABLE_4_1_FOUR_POINT) > TOL
    chg = recover.single_parameter_changes(c, TABLE_4_1_FOUR_POINT, rays=(8, 64))
    ok = set(chg.loc[chg.reproduces, "change"])
    assert {"subspace label", "rays", "tilt", "friction", "force bound"} <= ok
    assert not {"wrench model", "torque reference", "subspace"} & ok


def test_force_bound_scales_epsilon_linearly():
    c = cfg("four_point")
    from gam.grasp import replace
    assert listing_values(replace(c, force_bound=1.5))["FzTxTy"] == pytest.approx(
        2 * listing_values(c)["FzTxTy"], rel=1e-12)


def test_scan_reports_undefined_runs_and_still_finds_roots():
    """NaN values (degenerate hulls) are reported as 'undefined', not a crash or a silent miss."""
    import math

    import numpy as np

    from gam.gws.recover import scan_solutions

    def values(x):
        return {"v": math.nan if 0.4 < x < 0.6 else x}

    sols = scan_solutions(values, np.linspace(0.0, 1.0, 21), target=0.25, tol=1e-6)
    kinds = {s["kind"] for s in sols}
    assert kinds == {"root", "undefined"}
    root = next(s for s in sols if s["kind"] == "root")
    assert root["x"] == pytest.approx(0.25, abs=1e-9)
    und = next(s for s in sols if s["kind"] == "undefined")
    assert und["x_lo"] <= 0.45 and und["x_hi"] >= 0.55
