"""Chapter 3 notebooks, executed by papermill: what they wrote and the ledger verdicts."""

import json

import pandas as pd
import pytest

from conftest import ROOT

NB01, NB02 = "01_workspace_wrench_matrix", "02_grasp_wrench_space"


def _ledger(results, stem):
    return pd.read_csv(results / "ledger" / f"{stem}.csv", keep_default_na=False).set_index("id")


def test_nb01_outputs_and_ledger(executed):
    res = executed(NB01)
    for t in ("ch3_workspace_contacts", "ch3_A2_matrix", "ch3_A2_intermediates",
              "ch3_A2_listing_centroid_matrix"):
        assert (res / "tables" / f"{t}.csv").exists(), t
    for ext in ("png", "pdf"):
        assert (res / "figures" / f"ch3_fig3_2_workspace.{ext}").exists()
    led = _ledger(res, NB01)
    a2 = led.filter(regex=r"^A2\.W\.r\dc\d$", axis=0)
    assert len(a2) == 48 and set(a2["status"]) == {"reproduced"}
    for k in ("A2.R", "A2.r_xy_over_R", "A2.r_z_over_R", "A2.fprime_norm"):
        assert led.loc[k, "status"] == "reproduced"
    contacts = pd.read_csv(res / "tables" / "ch3_workspace_contacts.csv")
    assert set(contacts["grasp"]) == {"surface", "three_point", "four_point"}
    assert "no-go" not in set(contacts["zone"])
    # the listing's centroid reference changes the torque rows, not the force rows
    d = pd.read_csv(res / "tables" / "ch3_A2_listing_centroid_matrix.csv")
    changed = set(d.loc[d["difference_N"].abs() > 1e-4, "axis"])
    assert changed and changed <= {"Tx/R", "Ty/R", "Tz/R"}


def test_nb02_outputs_and_ledger(executed):
    res = executed(NB02)
    for t in ("ch3_table3_2", "ch3_recovery_four_point", "ch3_recovery_surface",
              "ch3_surface_candidates", "ch3_three_point_layouts", "ch3_table4_1_explanations",
              "ch3_corrected_vs_listing", "ch3_ray_convergence", "ch3_listing_false_positive"):
        assert (res / "tables" / f"{t}.csv").exists(), t
    for n, (a, b) in {"surface": (6, 7), "three_point": (8, 9), "four_point": (10, 11)}.items():
        for f in (f"ch3_fig3_{a}_{n}_hulls", f"ch3_fig3_{b}_{n}_projections"):
            assert (res / "figures" / f"{f}.png").exists() and (res / "figures" / f"{f}.pdf").exists()
    assert (res / "figures" / "ch3_ray_convergence.png").exists()
    led = _ledger(res, NB02)
    for n in ("surface", "three_point", "four_point"):
        assert led.loc[f"T3.2.{n}", "status"] == "reproduced"
        assert "recovered" in led.loc[f"T3.2.{n}", "note"]
    assert led.loc["T4.1.four_point.epsilon", "status"] == "reproduced"
    conv = pd.read_csv(res / "tables" / "ch3_ray_convergence.csv")
    assert conv["n_rays"].min() == 4 and conv["n_rays"].max() == 64
    fp = pd.read_csv(res / "tables" / "ch3_listing_false_positive.csv")
    assert (fp["listing_N"] > 0).all() and (fp["signed_epsilon_N"] < 0).all()
    assert not fp["origin_in_hull_lp"].any()   # the LP agrees: the origin is outside


def test_nb02_has_mu_parameter():
    nb = json.loads((ROOT / "notebooks" / f"{NB02}.ipynb").read_text())
    params = [c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", [])]
    src = "".join(params[0]["source"])
    assert "\nmu = " in "\n" + src and "n_rays = " in src
