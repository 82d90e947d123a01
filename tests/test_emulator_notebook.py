"""Notebook 06 (machine emulator): what it reports on A.3 (the thesis' inputs), what it reports
on a synthetic program whose events and times are computed here by hand (trapezoids; the run on
the user's inputs of tests/user_inputs.py), and that its emulated campaign is read by notebook
05 unchanged."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

pytestmark = pytest.mark.notebooks

STEM = "06_machine_emulator"


@pytest.fixture(scope="module")
def out(executed):
    return executed(STEM)


def table(out, name):
    return pd.read_csv(out / "tables" / f"{name}.csv", keep_default_na=False, na_values=[""])


def markdown_outputs(out, stem: str = STEM) -> str:
    nb = json.loads((out / "notebooks" / f"{stem}.ipynb").read_text())
    return "\n".join("".join(o.get("data", {}).get("text/markdown", ""))
                     for c in nb["cells"] if c["cell_type"] == "code" for o in c.get("outputs", []))


# ----------------------------------------------------------------------------- A.3 (defaults)
def test_a3_findings_table(out):
    f = table(out, "emulator_findings")
    errors = f[f["severity"] == "error"]
    assert errors.iloc[0][["line", "code"]].tolist() == [3, "offset-unset"]
    assert errors.loc[errors["code"] == "pick-no-chip", "line"].tolist() == [17, 26, 35, 44]
    assert errors.loc[errors["code"] == "place-empty", "line"].tolist() == [21, 30, 39, 48]
    md = markdown_outputs(out)
    assert "**offset-unset** (error, line 3)" in md
    assert "**pick-no-chip** (error, lines 17, 26, 35, 44)" in md


def test_a3_events(out):
    ev = table(out, "emulator_events")
    assert ev[["kind", "chip", "line"]].values.tolist() == [["pick", "r0c0", 8],
                                                           ["place", "r0c0", 12]]


def test_a3_site_checks_are_checks_not_ledger_rows(out):
    c = table(out, "emulator_site_checks").set_index("check")
    assert c.loc["pick step", "program_mm"] == pytest.approx(0.5)
    assert c.loc["pick step", "required_mm"] == pytest.approx(5.5)       # 5 mm chip + 0.5 mm gap
    assert c.loc["place step", "program_mm"] == pytest.approx(1.0)
    assert c.loc["place step", "required_mm"] == pytest.approx(5.0)
    assert not c["ok"].any()
    led = pd.read_csv(out / "ledger" / f"{STEM}.csv", keep_default_na=False)
    assert set(led["id"]) == {"A3.release_height", "A3.dwell", "A3.chips"}


def test_timing_and_generated_correction(out):
    v = table(out, "emulator_timing").set_index("program")
    gen = v.loc["generated, same travel height and dwell"]
    assert gen["n_errors"] == 0 and gen["n_warnings"] == 0 and gen["places"] == 5
    assert v.loc["generated, safe travel height", "n_errors"] == 0
    assert v.loc["picks on consecutive chips, own places", "error_codes"] == "place-overlap"
    assert v.loc["picks on consecutive chips, own places", "n_errors"] == 4
    # the dwell share is the same 10 dwells of 500 ms in every five-chip program
    assert v.loc[v["places"] == 5, "dwell_time_s"].tolist() == pytest.approx([5.0] * 3)
    assert v["cycle_time_s"].tolist() == pytest.approx(
        (v["motion_time_s"] + v["dwell_time_s"]).tolist(), abs=CSV_TOL)
    assert v.loc["generated, safe travel height", "cycle_time_s"] < gen["cycle_time_s"]


def test_z_rate_study_is_monotone(out):
    z = table(out, "emulator_z_rate")
    assert z["low_travel_errors"].iloc[0] == 0 and z["low_travel_errors"].iloc[-1] > 0
    assert z["low_travel_errors"].is_monotonic_increasing
    assert z["cycle_time_s"].is_monotonic_decreasing
    first = z.loc[z["low_travel_errors"] > 0, "z_feed_mm_s"].min()
    assert f"From a Z limit of {first:g} mm/s" in markdown_outputs(out)


def test_emulated_campaign_in_placement_schema(out):
    from gam.trials.schemas import load_placement
    df = load_placement(out / "tables" / "emulated_placement.csv")
    assert df.groupby("gripper").size().to_dict() == {"four_point": 10, "surface": 10,
                                                     "three_point": 10}


def test_reconstruction_is_labelled(out):
    c = table(out, "emulator_campaign_vs_trials")
    assert set(c["data"]) == {"reconstruction, not measured"}
    assert "measured" not in " ".join(c.columns)


def test_ledger_part(out):
    led = pd.read_csv(out / "ledger" / f"{STEM}.csv", keep_default_na=False).set_index("id")
    # both are read from the program: checks of the thesis' program, not reproductions
    assert led.loc["A3.release_height", "status"] == "check"
    assert led.loc["A3.dwell", "status"] == "check" and "read from the program" in led.loc["A3.dwell", "note"]
    assert led.loc["A3.chips", "status"] == "differs-explained"
    assert led.loc["A3.chips", "computed_value"] == 1
    assert "pick-no-chip at lines 17, 26, 35, 44" in led.loc["A3.chips", "note"]


def test_notebook_05_reads_the_emulated_campaign_unchanged(emulated_campaign):
    # notebook 06's campaign on the user's inputs (rim5 alone, six placements), read by 05 as
    # written (test_ch4_notebooks checks its one-gripper statements on the same run)
    res, csv = emulated_campaign
    from gam.trials.schemas import load_placement
    assert load_placement(csv).groupby("gripper").size().to_dict() == {"rim5": 6}
    assert (res / "ledger" / "05_placement.csv").exists()
    s = pd.read_csv(res / "tables" / "ch4_placement_summary.csv")
    assert set(s["gripper"]) == {"rim5"} and set(s["axis"]) == {"x", "y", "theta"}
    assert "Placements per gripper: rim5 6." in markdown_outputs(res, "05_placement")


# ----------------------------------------------------------------------------- synthetic program
# user_inputs.PROGRAM on profile data/machines/hyrel.toml: X, Y 150 mm/s and 1500 mm/s²;
# Z 15 mm/s and 200 mm/s²; first G28 charged 0 s; G0 moves each axis on its own rest-to-rest trapezoid.

def trap(d, v, a):
    """Rest-to-rest time (s) of d mm at v mm/s, a mm/s²: triangle if d·a < v², else trapezoid."""
    return 2 * math.sqrt(d / a) if d * a < v * v else d / v + v / a


XY, Z = (150.0, 1500.0), (15.0, 200.0)
CSV_TOL = 1e-5          # tables carry six significant digits
T_PICK = trap(2, *Z) + trap(250, *XY) + trap(1.5, *Z) + 0.4                  # end of line 7
T_PLACE = T_PICK + trap(1.5, *Z) + trap(50, *XY) + trap(0.5, *XY) + trap(1.5, *Z) + 0.4
T_END = T_PLACE + trap(1.5, *Z)
# the generated correction: same travel height (2 mm) and dwell (400 ms), ends with G28
T_GEN = (trap(2, *Z) + trap(250, *XY) + 2 * trap(1.5, *Z) + 0.4 + trap(50, *XY)
         + 2 * trap(1.5, *Z) + 0.4 + trap(200.5, *XY) + trap(2, *Z))


@pytest.fixture(scope="module")
def synthetic(on_user_inputs):
    """Notebook 06 on the user's inputs (tests/user_inputs.py): :data:`user_inputs.PROGRAM`
    with the five-rim-contact gripper, the user's placement CSV, two Z feeds and two plays
    (test_other_inputs reads what the same run prints)."""
    return on_user_inputs(STEM)


def test_synthetic_events_and_times_by_hand(synthetic):
    assert trap(0.5, *XY) == pytest.approx(2 * math.sqrt(0.5 / 1500))      # triangle branch
    ev = table(synthetic, "emulator_events")
    assert ev[["kind", "chip", "line"]].values.tolist() == [["pick", "r0c0", 7],
                                                           ["place", "r0c0", 12]]
    assert ev["t_s"].tolist() == pytest.approx([T_PICK, T_PLACE], abs=CSV_TOL)
    assert ev.loc[1, "x_mm"] == pytest.approx(200.5)
    timing = table(synthetic, "emulator_timing").set_index("program")
    given = timing.loc["synthetic.gcode as given"]
    assert given["cycle_time_s"] == pytest.approx(T_END, abs=CSV_TOL)
    assert given["dwell_time_s"] == pytest.approx(0.8) and given["n_errors"] == 0
    gen = timing.loc["generated, same travel height and dwell"]
    assert gen["cycle_time_s"] == pytest.approx(T_GEN, abs=CSV_TOL) and gen["n_errors"] == 0


def test_synthetic_findings_sites_and_z_study(synthetic):
    assert table(synthetic, "emulator_findings").empty
    c = table(synthetic, "emulator_site_checks").set_index("check")
    assert c["ok"].all() and math.isnan(c.loc["pick step", "program_mm"])
    assert table(synthetic, "emulator_z_rate")["low_travel_errors"].tolist() == [0, 0]


def test_synthetic_run_says_nothing_about_a3(synthetic):
    md = markdown_outputs(synthetic)
    assert "No findings." in md and "No Z limit from 5 to 150 mm/s" in md
    for a3 in ("A.3", "appendix_a3", "line 3", "five chips", "nan"):
        assert a3 not in md
    led = pd.read_csv(synthetic / "ledger" / f"{STEM}.csv", keep_default_na=False)
    assert set(led["status"]) == {"other-inputs"}
    assert led.set_index("id").loc["A3.dwell", "computed_value"] == 400
