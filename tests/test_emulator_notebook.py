"""Notebook 06 (machine emulator): what it reports on A.3, and that its emulated campaign is
read by notebook 05 unchanged."""

from __future__ import annotations

import pandas as pd
import pytest

from conftest import ROOT, execute_notebook

STEM = "06_machine_emulator"


@pytest.fixture(scope="module")
def out(executed):
    return executed(STEM)


def table(out, name):
    return pd.read_csv(out / "tables" / f"{name}.csv", keep_default_na=False)


def test_a3_findings_table(out):
    f = table(out, "emulator_a3_findings")
    errors = f[f["severity"] == "error"]
    assert errors.iloc[0][["line", "code"]].tolist() == [3, "offset-unset"]
    assert errors.loc[errors["code"] == "pick-no-chip", "line"].tolist() == [17, 26, 35, 44]
    assert errors.loc[errors["code"] == "place-empty", "line"].tolist() == [21, 30, 39, 48]


def test_a3_events(out):
    ev = table(out, "emulator_a3_events")
    assert ev[["kind", "chip", "line"]].values.tolist() == [["pick", "r0c0", 8],
                                                           ["place", "r0c0", 12]]


def test_variants(out):
    v = table(out, "emulator_a3_variants").set_index("program")
    assert v.loc["corrected", "n_errors"] == 0 and v.loc["corrected", "places"] == 5
    assert v.loc["picks at the wafer pitch", "error_codes"] == "place-overlap"
    assert v.loc["picks at the wafer pitch", "n_errors"] == 4


def test_z_rate_study_is_monotone(out):
    z = table(out, "emulator_a3_z_rate")
    assert z["low_travel_errors"].iloc[0] == 0 and z["low_travel_errors"].iloc[-1] > 0
    assert z["low_travel_errors"].is_monotonic_increasing
    assert z["cycle_time_s"].is_monotonic_decreasing


def test_emulated_campaign_in_placement_schema(out):
    from gam.trials.schemas import load_placement
    df = load_placement(out / "tables" / "emulated_placement.csv")
    assert df.groupby("gripper").size().to_dict() == {"four_point": 10, "surface": 10,
                                                     "three_point": 10}


def test_ledger_part(out):
    led = pd.read_csv(out / "ledger" / f"{STEM}.csv", keep_default_na=False).set_index("id")
    assert led.loc["A3.release_height", "status"] == "reproduced"
    assert led.loc["A3.dwell", "status"] == "reproduced"
    assert led.loc["A3.chips", "computed_value"] == 1
    assert led.loc["A3.pick_step", "computed_value"] == pytest.approx(0.5)
    assert led.loc["A3.place_step", "computed_value"] == pytest.approx(1.0)


def test_notebook_05_reads_the_emulated_campaign_unchanged(out, tmp_path):
    nb = ROOT / "notebooks" / "05_placement.ipynb"
    if not nb.exists():
        pytest.skip("notebook 05 not present")
    csv = out / "tables" / "emulated_placement.csv"
    done = execute_notebook(nb, tmp_path, data_path=str(csv), data_note="emulated campaign")
    assert done.exists() and (tmp_path / "ledger" / "05_placement.csv").exists()
