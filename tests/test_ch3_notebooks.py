"""Chapter 3 notebooks, executed by papermill: what they wrote and the ledger verdicts."""

import json
from pathlib import Path

import pandas as pd
import pytest
from conftest import ROOT, execute_notebook
from test_grasp_config import GOOD
from user_inputs import EPS_SYM45, write_synthetic

pytestmark = pytest.mark.notebooks

NB01, NB02 = "01_workspace_wrench_matrix", "02_grasp_wrench_space"


def _ledger(results, stem):
    return pd.read_csv(results / "ledger" / f"{stem}.csv", keep_default_na=False).set_index("id")


def _markdown_outputs(path) -> str:
    """All Markdown the executed notebook displayed."""
    nb = json.loads(Path(path).read_text())
    return "\n".join("".join(o.get("data", {}).get("text/markdown", ""))
                     for c in nb["cells"] if c["cell_type"] == "code" for o in c.get("outputs", []))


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
    for t in ("ch3_table3_2", "ch3_recovery_tilts", "ch3_tilt_choice",
              "ch3_surface_candidates", "ch3_three_point_layouts", "ch3_table4_1_explanations",
              "ch3_corrected_vs_listing", "ch3_ray_convergence", "ch3_listing_false_positive"):
        assert (res / "tables" / f"{t}.csv").exists(), t
    for n, (a, b) in {"surface": (6, 7), "three_point": (8, 9), "four_point": (10, 11)}.items():
        for f in (f"ch3_fig3_{a}_{n}_hulls", f"ch3_fig3_{b}_{n}_projections"):
            assert (res / "figures" / f"{f}.png").exists() and (res / "figures" / f"{f}.pdf").exists()
    assert (res / "figures" / "ch3_ray_convergence.png").exists()
    led = _ledger(res, NB02)
    # matched only with tilts and a layout the thesis does not publish: fitted, not reproduced;
    # the surface value is the printed listing's, only identified
    for n in ("surface", "three_point", "four_point"):
        assert led.loc[f"T3.2.{n}", "status"] == ("identified" if n == "surface" else "fitted")
        assert ("nothing fitted" if n == "surface" else "recovered") in led.loc[f"T3.2.{n}", "note"]
        assert abs(led.loc[f"T3.2.{n}", "computed_value"] - led.loc[f"T3.2.{n}", "thesis_value"]) <= 5e-5
    assert led.loc["T4.1.four_point.epsilon", "status"] == "fitted"
    # the shipped tilts reproduce Table 3.2, so the inversion keeps them
    choice = pd.read_csv(res / "tables" / "ch3_tilt_choice.csv")
    assert set(choice["choice"]) == {"file tilt reproduces"}
    assert (choice["tilt_deg"] == choice["file_tilt_deg"]).all()
    # the corrected 6-D epsilon reverses the thesis ranking of surface and three-point
    cvl = pd.read_csv(res / "tables" / "ch3_corrected_vs_listing.csv").set_index("grasp")
    assert cvl.loc["three_point", "com_all_N"] < cvl.loc["surface", "com_all_N"]
    assert cvl.loc["three_point", "listing_FzTxTy_N"] > cvl.loc["surface", "listing_FzTxTy_N"]
    text = _markdown_outputs(res / "notebooks" / f"{NB02}.ipynb")
    assert "three_point ranks below surface" in text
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


# ------------------------------------------------------------------------------------------
# Synthetic designs with known answers

@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """Notebook 02 on the closed-form designs alone, frictionless (μ = 0: Listing A.1 builds
    its cones from the run's μ whatever the contact model, so only at μ = 0 are its values the
    closed forms too)."""
    d = tmp_path_factory.mktemp("designs")
    files = write_synthetic(d)
    out = tmp_path_factory.mktemp("synthetic_results")
    execute_notebook(ROOT / "notebooks" / f"{NB02}.ipynb", out, grasp_files=files, mu=0.0,
                     n_rays=4, rays=[4, 8], tilt_step_deg=1.0)
    return out


def test_nb01_on_synthetic_designs(on_user_inputs):
    # notebook 01's run on the user's files (tests/user_inputs.py): the closed-form designs
    # beside the user's rim5 and quad; test_other_inputs reads what the same run prints
    res = on_user_inputs(NB01)
    c = pd.read_csv(res / "tables" / "ch3_workspace_contacts.csv")
    # sorted: not thesis designs
    assert list(dict.fromkeys(c["grasp"])) == ["Flat-1", "quad", "rim5", "sym45"]
    side = c[(c["grasp"] == "Flat-1") & (c["x_mm"] == 2.5)]
    assert len(side) == 1 and side["side_face"].iloc[0] and side["y_mm"].iloc[0] == 0
    assert set(c.loc[c["grasp"] == "sym45", "zone"]) == {"rim"}
    assert not c.loc[c["grasp"] == "sym45", "side_face"].any()       # 0.3 mm inside the edge
    assert sorted(c.loc[c["grasp"] == "sym45", "x_mm"]) == [-2.2, -2.2, 2.2, 2.2]
    led = _ledger(res, NB01)                # A.2 states its own contacts: still scored
    assert set(led.filter(regex=r"^A2\.W", axis=0)["status"]) == {"reproduced"}


def test_nb02_on_synthetic_designs(synthetic):
    cvl = pd.read_csv(synthetic / "tables" / "ch3_corrected_vs_listing.csv").set_index("grasp")
    assert list(cvl.index) == ["Flat-1", "sym45"]
    assert cvl.loc["sym45", "com_FxFyFz_N"] == pytest.approx(EPS_SYM45, rel=1e-5)
    assert cvl.loc["sym45", "listing_FxFyFz_N"] == pytest.approx(EPS_SYM45, rel=1e-5)
    assert cvl.loc["Flat-1", "com_FxFyFz_N"] == 0 and cvl.loc["Flat-1", "com_all_N"] == 0
    # the listing jitters the flat set (1e-12 randn) instead of reporting 0
    assert 0 <= cvl.loc["Flat-1", "listing_FxFyFz_N"] < 1e-9
    t32 = pd.read_csv(synthetic / "tables" / "ch3_table3_2.csv").set_index("grasp")
    assert t32.loc["sym45", "tilt_deg"] == -45 and t32.loc["Flat-1", "n_contacts"] == 4
    assert t32.loc["sym45", "listing_FxFyFz_N"] == pytest.approx(EPS_SYM45, rel=1e-5)
    choice = pd.read_csv(synthetic / "tables" / "ch3_tilt_choice.csv")
    assert set(choice["choice"]) == {"no target"}                  # no Table 3.2 value to invert
    assert len(pd.read_csv(synthetic / "tables" / "ch3_recovery_tilts.csv")) == 0
    conv = pd.read_csv(synthetic / "tables" / "ch3_ray_convergence.csv")
    # frictionless: the number of cone rays does not matter
    sym = conv[conv["grasp"] == "sym45"]
    assert sym["corrected_FxFyFz_N"].to_numpy() == pytest.approx([EPS_SYM45] * 2, rel=1e-5)
    for ext in ("png", "pdf"):
        assert (synthetic / "figures" / f"ch3_sym45_hulls.{ext}").exists()
        assert (synthetic / "figures" / f"ch3_Flat-1_projections.{ext}").exists()
    led = pd.read_csv(synthetic / "ledger" / f"{NB02}.csv", keep_default_na=False)
    assert len(led) == 0                                            # nothing to compare
    text = _markdown_outputs(synthetic / "notebooks" / f"{NB02}.ipynb")
    assert "Flat-1 < sym45" in text                                 # ranked from the run
    assert "Four-point" not in text and "−12" not in text           # no thesis-only prose


def test_nb02_at_another_mu(tmp_path):
    execute_notebook(ROOT / "notebooks" / f"{NB02}.ipynb", tmp_path, mu=0.5, rays=[8],
                     tilt_step_deg=1.0)
    led = _ledger(tmp_path, NB02)
    assert len(led) and set(led["status"]) == {"other-inputs"}      # kept, never scored
    assert led["note"].str.contains("mu 0.5").all()
    choice = pd.read_csv(tmp_path / "tables" / "ch3_tilt_choice.csv").set_index("grasp")
    t32 = pd.read_csv(tmp_path / "tables" / "ch3_table3_2.csv").set_index("grasp")
    assert (t32["mu"] == 0.5).all()
    # Table 3.2 is evaluated with the tilts the inversion found at this mu
    assert (t32["tilt_deg"] == choice.loc[t32.index, "tilt_deg"]).all()
    assert set(choice["choice"]) <= {"recovered", "no solution"}   # mu 0.3's tilts do not fit
    rec = choice[choice["choice"] == "recovered"]
    assert (t32.loc[rec.index, "tilt_deg"] != rec["file_tilt_deg"]).all()
    assert ((t32.loc[rec.index, "listing_FzTxTy_N"] - rec["target_N"]).abs() <= 5e-5).all()
    sols = pd.read_csv(tmp_path / "tables" / "ch3_recovery_tilts.csv")
    none = choice.index[choice["choice"] == "no solution"]
    third = sols[(sols["subspace"] == "FzTxTy") & sols["admissible"]]
    assert not set(none) & set(third["grasp"])                      # truly none to use
    text = _markdown_outputs(tmp_path / "notebooks" / f"{NB02}.ipynb")
    assert "μ = 0.5" in text
    assert all(f"**{g}**: no admissible tilt reproduces Table 3.2 at μ = 0.5" in text for g in none)
    for tilt in ("−12.00°", "−16.73°", "−62.52°", "−87.8°"):
        assert tilt not in text


@pytest.mark.parametrize("stem", [NB01, NB02])
def test_bad_grasp_file_ends_with_one_line(tmp_path, stem):
    import papermill as pm

    bad = tmp_path / "bad.toml"
    bad.write_text(GOOD.replace("[2.2, -2.2, 0.25]", "[2.8, 0.0, 0.0]"))
    with pytest.raises(pm.PapermillExecutionError) as exc:
        execute_notebook(ROOT / "notebooks" / f"{stem}.ipynb", tmp_path, grasp_files=[str(bad)])
    line = f"{bad}:{GOOD.splitlines().index('position_mm = [2.2, -2.2, 0.25]') + 1}: " \
           "field 'contacts[2].position_mm': contacts[2] at (2.8, 0.0) mm lies in the dicing gap"
    assert exc.value.ename == "InputError" and line in exc.value.evalue
    nb = json.loads((tmp_path / "notebooks" / f"{stem}.ipynb").read_text())
    errors = [o for c in nb["cells"] if c["cell_type"] == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert len(errors) == 1 and len(errors[0]["traceback"]) == 1      # one line, no traceback
