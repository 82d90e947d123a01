"""What 03_plate_shear computes: every design's point-support model, Table 3.4 under both
readings for the thesis' designs, the ledger rows, the figures; and the same on a user's own
designs, whose values are those of ``gam plate --grasp``."""

from __future__ import annotations

import pandas as pd
import pytest

pytestmark = pytest.mark.notebooks

STEM = "03_plate_shear"


@pytest.fixture(scope="module")
def out(executed):
    return executed(STEM)


def test_table_3_4_recomputed(out):
    df = pd.read_csv(out / "tables" / "table_3_4_recomputed.csv")
    assert set(df["reading"]) == {"points", "table", "text"} and len(df) == 9
    points = df[df["reading"] == "points"].set_index("grasp")
    # the face grasp keeps the text reading; point contacts are point supports on a free plate
    assert points.loc["surface", "edges"] == "SSSS"
    assert points.loc["surface", "Q_max_coef"] == pytest.approx(0.338, rel=5e-3)
    assert list(points.loc[["three_point", "four_point"], "point_supports"]) == [3, 4]
    assert (points.loc[["three_point", "four_point"], "edges"] == "FFFF").all()
    text = df[df["reading"] == "text"].set_index("grasp")
    # simply supported plate: Timoshenko & Woinowsky-Krieger Table 8, Q max = 0.338 q a
    assert text.loc["surface", "Q_max_coef"] == pytest.approx(0.338, rel=5e-3)
    assert not text.loc["surface", "singular"]
    # clamped-free and corner-supported plates: shear singular, reported empty
    for g in ("three_point", "four_point"):
        assert text.loc[g, "singular"] and pd.isna(text.loc[g, "Q_max_coef"])
        assert text.loc[g, "Q_far_coef"] > 0 and text.loc[g, "Q_edge_mid_coef"] > 0
    # the clamped-free strip carries at least half the span's load at its clamped edges
    assert text.loc["three_point", "Q_edge_mid_coef"] > 0.45


def test_ledger_rows(out):
    led = pd.read_csv(out / "ledger" / f"{STEM}.csv", keep_default_na=False).set_index("id")
    assert set(led.index) == {"T3.4.surface", "T3.4.three_point", "T3.4.four_point",
                              "S3.4.stress_kPa"}
    # the thesis states no load: the 0.75 N is fitted to the surface value
    assert led.loc["T3.4.surface", "status"] == "fitted"
    assert "state no load" in led.loc["T3.4.surface", "note"]
    assert led.loc["S3.4.stress_kPa", "status"] == "reproduced"
    for i in ("T3.4.three_point", "T3.4.four_point"):
        assert led.loc[i, "status"] == "differs-explained" and "singular" in led.loc[i, "note"]


def test_refinement_table_shows_growth(out):
    df = pd.read_csv(out / "tables" / "plate_refinement.csv")
    qx = df[(df["quantity"] == "Qx")]
    for g, grows in (("surface", False), ("three_point", True), ("four_point", True)):
        m = qx[qx["grasp"] == g].sort_values("h_min_mm", ascending=False)["max_coefficient"].to_numpy()
        assert (m[-1] / m[0] > 1.2) == grows, g


def test_figures_written(out):
    for name in ("plate_supports", "plate_shear_maps", "plate_refinement"):
        assert (out / "figures" / f"{name}.png").exists()


@pytest.fixture(scope="module")
def own_designs(on_user_inputs):
    """Notebook 03 on a user's designs (tests/user_inputs.py, the run test_other_inputs reads
    for thesis numbers too): a face grasp of one's own (the simply supported plate), five rim
    contacts, two side-face contacts in the gap plus two on the rim, beside the thesis'
    four-point file; ν = 0.25, 1.6 N, meshes 12 and gam plate's default 24.

    Two meshes, not three: every value checked here is the finest mesh's (compared with gam
    plate at 24) or the textbook coefficient, and the singular verdicts come from the growth
    rate between the two; a third mesh adds only the rate's spread, which no test here reads
    (measured: shear tables 2.3 s less CPU than with [8, 16, 24], the same Q_far, Q_max and
    singular columns)."""
    return on_user_inputs(STEM)


def test_own_design_gets_the_textbook_answer(own_designs):
    df = pd.read_csv(own_designs / "tables" / "table_3_4_recomputed.csv")
    assert set(df["grasp"]) == {"flat", "rim5", "gap_rim", "four_point"}
    # the face grasp and the thesis design under all three readings, the others as points only
    assert df.groupby("grasp").size().to_dict() == {"flat": 3, "four_point": 3, "gap_rim": 1,
                                                    "rim5": 1}
    flat = df[(df["grasp"] == "flat") & (df["reading"] == "text")].iloc[0]
    # simply supported square: Q max = 0.338 q a (T&WK Table 8; independent of ν), q a = 0.32 N/mm
    assert flat["edges"] == "SSSS" and not flat["singular"]
    assert flat["Q_max_coef"] == pytest.approx(0.338, rel=5e-3)
    assert flat["qa_N_per_mm"] == pytest.approx(1.6 / 5)
    assert flat["Q_max_N_per_mm"] == pytest.approx(0.338 * 0.32, rel=5e-3)
    assert flat["tau_far_kPa"] == pytest.approx(1.5 * 0.338 * 0.32 / 0.5 * 1e3, rel=5e-3)  # 3Q/(2t)
    table = df[(df["grasp"] == "flat") & (df["reading"] == "table")].iloc[0]
    assert table["edges"] == "CCFF" and table["singular"]
    rank = pd.read_csv(own_designs / "tables" / "table_3_4_ranking.csv")
    assert set(rank["reading"]) == {"points"} and len(rank) == 4
    assert rank["ranking_shear_N_per_mm"].is_monotonic_increasing
    assert rank.set_index("grasp").loc["flat", "ranked_by"] == "Q_max"


def test_own_designs_match_gam_plate(own_designs, capsys):
    """The notebook's finite shear of each point-support design is gam plate --grasp's."""
    import json

    from conftest import ROOT

    from gam.cli import main

    df = pd.read_csv(own_designs / "tables" / "table_3_4_recomputed.csv")
    rows = df[df["reading"] == "points"].set_index("grasp")
    for name in ("rim5", "gap_rim"):
        path = ROOT / "tests" / "data" / "grasps" / f"{name}.toml"
        assert main(["plate", "--grasp", str(path), "--nu", "0.25", "--json"]) == 0
        res = json.loads(capsys.readouterr().out)
        assert rows.loc[name, "edges"] == "FFFF" and rows.loc[name, "singular"]
        assert rows.loc[name, "Q_far_coef"] == pytest.approx(res["Q_far"], rel=1e-6), name  # CSV: 6 digits


def test_own_designs_are_not_scored(own_designs):
    led = pd.read_csv(own_designs / "ledger" / f"{STEM}.csv", keep_default_na=False)
    assert list(led["id"]) == ["T3.4.four_point"] and (led["status"] == "other-inputs").all()
