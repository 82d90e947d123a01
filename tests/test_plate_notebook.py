"""What 03_plate_shear computes: Table 3.4 under both readings, the ledger rows, the figures."""

from __future__ import annotations

import pandas as pd
import pytest

STEM = "03_plate_shear"


@pytest.fixture(scope="module")
def out(executed):
    return executed(STEM)


def test_table_3_4_recomputed(out):
    df = pd.read_csv(out / "tables" / "table_3_4_recomputed.csv")
    assert set(df["reading"]) == {"table", "text"} and len(df) == 6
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
    assert set(led.index) == {"T3.4.surface", "T3.4.three_point", "T3.4.four_point"}
    assert led.loc["T3.4.surface", "status"] == "reproduced"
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
