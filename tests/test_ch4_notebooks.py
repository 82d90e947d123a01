"""Chapter 4 notebooks, executed on the shipped (reconstructed) data and on a synthetic data set
whose statistics are known by hand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT, execute_notebook

pytestmark = pytest.mark.notebooks

TABLE = 1e-5   # results tables are written with 6 significant digits (gam.io)


def _ledger(results, stem):
    return pd.read_csv(results / "ledger" / f"{stem}.csv", keep_default_na=False).set_index("id")


def test_04_on_shipped_data(executed):
    res = executed("04_pull_tests")
    led = _ledger(res, "04_pull_tests")
    for g in ("three_point", "four_point"):
        # the torque is the thesis' printed peak times its lever: arithmetic, not data
        assert led.loc[f"S4.1.{g}.torque", "status"] == "check"
        assert led.loc[f"S4.1.{g}.torque", "computed_value"] == pytest.approx(
            led.loc[f"S4.1.{g}.peak", "thesis_value"] * 2.5)
        for i in (f"S4.1.{g}.peak", f"T4.1.{g}.peak"):
            # the thesis has no raw data: matching a reconstruction proves nothing
            assert led.loc[i, "status"] == "not-reproducible"
            assert "reconstruction" in led.loc[i, "note"]           # honest about the data
            assert not math.isnan(led.loc[i, "computed_value"])     # value kept for reference
    # 4.63 % follows from (eps-F)/F with the printed numbers, truncated; 10.18 % does not
    assert led.loc["T4.1.three_point.pct_difference", "status"] == "rounding"
    assert led.loc["T4.1.four_point.pct_difference", "status"] == "differs-explained"
    assert "implies F" in led.loc["T4.1.four_point.pct_difference", "note"]
    t41 = pd.read_csv(res / "tables" / "ch4_table4_1.csv").set_index("gripper")
    r = t41.loc["four_point"]
    assert r.thesis_inputs_pct_vs_experiment_pct == pytest.approx(
        100 * (r.thesis_epsilon_N - r.thesis_peak_N) / r.thesis_peak_N, rel=TABLE)
    assert 100 * (r.thesis_epsilon_N - r.implied_peak_vs_experiment_N) / \
        r.implied_peak_vs_experiment_N == pytest.approx(r.thesis_pct_pct, abs=1e-3)
    lp = pd.read_csv(res / "tables" / "ch4_pull_resistance_lp.csv")
    assert (lp["max_pull_N"] > 0).all() and (lp["max_pull_N"] <= lp["force_bound_N"]).all()
    # the shipped data are labelled as what they are
    assert (pd.read_csv(res / "tables" / "ch4_pull_summary.csv")["data"]
            == "reconstruction, not measured").all()
    for ext in ("png", "pdf"):
        assert (res / "figures" / f"ch4_fig4_3_pull_curves.{ext}").exists()


def test_05_on_shipped_data(executed):
    res = executed("05_placement")
    led = _ledger(res, "05_placement")
    rms_ids = [i for i in led.index if "_rms." in i and "repeat" not in i]
    assert len(rms_ids) == 9 and (led.loc[rms_ids, "status"] == "not-reproducible").all()
    # ...while the reconstruction does match every printed RMS to half its last digit
    assert ((led.loc[rms_ids, "computed_value"] - led.loc[rms_ids, "thesis_value"]).abs()
            <= led.loc[rms_ids, "tolerance"]).all()
    # the repeated X paragraph is a finding, not three Y claims: no row scores it
    assert not [i for i in led.index if "repeat" in i]
    yr = pd.read_csv(res / "tables" / "ch4_y_rms_paragraphs.csv").set_index("gripper")
    assert yr["y_paragraph_consistent"].all()
    xr = pd.read_csv(res / "tables" / "ch4_x_paragraph_repeat.csv").set_index("gripper")
    assert xr["same"].all() and (xr["repeated_paragraph_rms_mm"] == xr["x_paragraph_rms_mm"]).all()
    assert led.loc["S4.4.four_point.placements_outside", "status"] == "differs-explained"
    assert led.loc["S4.4.four_point.placements_outside", "computed_value"] >= 2
    g = pd.read_csv(res / "tables" / "ch4_guaranteed_failures.csv")
    assert (g.loc[g["axis"] == "theta", "min_failures_any_consistent_data"] >= 2).all()
    tests = pd.read_csv(res / "tables" / "ch4_four_point_tests.csv")
    assert len(tests) == 6 and tests["p_permutation"].between(0, 1).all()
    assert (tests["data"] == "reconstruction, not measured").all()
    for name in ("ch4_fig4_4_x_rms", "ch4_fig4_5_xy_boxes", "ch4_fig4_6_y_rms",
                 "ch4_fig4_7a_theta_rms", "ch4_fig4_7b_theta_boxes"):
        assert (res / "figures" / f"{name}.png").exists()


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """Known statistics: placements x = ±0.1 mm (RMS 0.1), y = 0.05 mm (RMS 0.05, bias only),
    θ = ±0.5° or ±2° (four-point vs others); pull peaks 0.2 / 0.3 N with 2 triangular trials."""
    d = tmp_path_factory.mktemp("synthetic")
    rows = []
    for g, th in (("surface", 2.0), ("three_point", 2.0), ("four_point", 0.5)):
        for t in range(10):
            s = 1 if t % 2 else -1
            rows.append((g, t + 1, 0.1 * s, 0.05, th * s))
    pd.DataFrame(rows, columns=["gripper", "trial", "x_error_mm", "y_error_mm",
                                "theta_error_deg"]).to_csv(d / "placement.csv", index=False)
    rows = []
    for g, peaks in (("three_point", (0.18, 0.22)), ("four_point", (0.3, 0.3))):
        for t, pk in enumerate(peaks, start=1):
            f = np.r_[np.linspace(0, pk, 11), 0.01, 0.01]
            rows += [(g, t, i, 0.05 * i, v) for i, v in enumerate(f)]
    pd.DataFrame(rows, columns=["gripper", "trial", "sample", "displacement_mm",
                                "force_N"]).to_csv(d / "pull.csv", index=False)
    out = d / "results"
    execute_notebook(ROOT / "notebooks" / "04_pull_tests.ipynb", out, data_path=str(d / "pull.csv"),
                     lever_mm=2.0, data_note="synthetic test data")
    execute_notebook(ROOT / "notebooks" / "05_placement.ipynb", out,
                     data_path=str(d / "placement.csv"), n_bootstrap=200, n_reconstructions=2,
                     data_note="synthetic test data")
    return out


def test_04_on_synthetic_data(synthetic):
    s = pd.read_csv(synthetic / "tables" / "ch4_pull_summary.csv").set_index("gripper")
    assert s.loc["three_point", "peak_force_mean_N"] == pytest.approx(0.2)
    assert s.loc["three_point", "peak_force_sd_N"] == pytest.approx(math.sqrt(2) * 0.02, rel=TABLE)
    assert s.loc["four_point", "torque_mean_N_mm"] == pytest.approx(0.6)      # 0.3 N × 2 mm
    assert s.loc["four_point", "displacement_at_peak_mean_mm"] == pytest.approx(0.5)
    assert (s["data"] == "your data: pull.csv").all()
    led = _ledger(synthetic, "04_pull_tests")
    assert led.loc["S4.1.three_point.peak", "computed_value"] == pytest.approx(0.2)
    # other inputs are kept, never scored: no row computed from these data is 'reproduced'
    assert led.loc["S4.1.three_point.peak", "status"] == "other-inputs"
    assert led.loc["S4.1.three_point.peak", "note"] == "synthetic test data"
    # the torque row checks the thesis' arithmetic at this run's lever (2 mm, not §4.1's 2.5 mm)
    assert led.loc["S4.1.four_point.torque", "computed_value"] == pytest.approx(0.15 * 2)
    assert led.loc["S4.1.four_point.torque", "status"] == "other-inputs"
    # Table 4.1 against the data's peaks: 100 (ε − F)/F with F = 0.2 N and 0.3 N
    t41 = pd.read_csv(synthetic / "tables" / "ch4_table4_1.csv").set_index("gripper")
    for g, f in (("three_point", 0.2), ("four_point", 0.3)):
        assert t41.loc[g, "data_peak_mean_N"] == pytest.approx(f)
        assert t41.loc[g, "pct_difference_vs_experiment_pct"] == pytest.approx(
            100 * (t41.loc[g, "epsilon_N"] - f) / f, rel=TABLE)
    lp = pd.read_csv(synthetic / "tables" / "ch4_pull_resistance_lp.csv")
    assert set(lp["data_peak_mean_N"].round(6)) == {0.2, 0.3}


def test_05_on_synthetic_data(synthetic):
    s = pd.read_csv(synthetic / "tables" / "ch4_placement_summary.csv").set_index(["gripper", "axis"])
    for g in ("surface", "three_point", "four_point"):
        assert s.loc[(g, "x"), "rms"] == pytest.approx(0.1)
        assert s.loc[(g, "x"), "median"] == pytest.approx(0.0)
        assert s.loc[(g, "y"), "rms"] == pytest.approx(0.05)
        assert s.loc[(g, "y"), "q1"] == pytest.approx(0.05)
    assert s.loc[("four_point", "theta"), "rms"] == pytest.approx(0.5)
    assert s.loc[("surface", "theta"), "rms"] == pytest.approx(2.0)
    ps = pd.read_csv(synthetic / "tables" / "ch4_placement_pass_summary.csv").set_index("gripper")
    assert ps.loc["four_point", "n_pass"] == 10 and ps.loc["surface", "n_pass"] == 0
    led = _ledger(synthetic, "05_placement")
    # rows computed from the data are never scored; §4.4 against §3.1.2 comes from the thesis'
    # own summaries, so it is scored whatever the data
    own = led.index == "S4.4.four_point.placements_outside"
    assert (led.loc[~own, "status"] == "other-inputs").all()
    assert (led.loc[own, "status"] == "differs-explained").all()
    assert led.loc["S4.2.2.theta_rms.four_point", "computed_value"] == pytest.approx(0.5)
    t = pd.read_csv(synthetic / "tables" / "ch4_four_point_tests.csv").set_index(["axis", "other"])
    # θ: all ten four-point squares (0.25) below all ten others (4): the single most extreme split
    assert t.loc[("theta", "surface"), "p_permutation"] == pytest.approx(1 / math.comb(20, 10), rel=TABLE)
    # x identical in distribution: every split gives the same statistic → p = 1
    assert t.loc[("x", "surface"), "p_permutation"] == pytest.approx(1.0)
    ci = pd.read_csv(synthetic / "tables" / "ch4_placement_rms_ci.csv").set_index(["gripper", "axis"])
    assert ci.loc[("surface", "x"), "ci_low"] == pytest.approx(0.1)          # |x| constant
    assert ci.loc[("surface", "x"), "ci_high"] == pytest.approx(0.1)


def _markdown(nb_path) -> str:
    import nbformat

    nb = nbformat.read(nb_path, as_version=4)
    return "\n".join(o["data"]["text/markdown"] for c in nb.cells for o in c.get("outputs", [])
                     if "text/markdown" in o.get("data", {}))


def test_05_conclusion_follows_the_data(synthetic):
    md = _markdown(synthetic / "notebooks" / "05_placement.ipynb")
    theta = next(l for l in md.splitlines() if l.startswith("- **theta**"))
    x = next(l for l in md.splitlines() if l.startswith("- **x**"))
    assert "significantly smaller than every other" in theta      # 0.5° against 2°
    assert "not shown smaller" in x                                # identical x errors
    assert "four_point 10 of 10 placements pass" in md and "surface 0 of 10" in md
    assert "your data: placement.csv" in md


def test_05_one_gripper_is_not_testable(emulated_campaign):
    """A lab file with one gripper that is not the thesis' (notebook 06's campaign of rim5 alone
    on the user's inputs, conftest.emulated_campaign): nothing can be compared."""
    one_gripper, csv = emulated_campaign
    t = pd.read_csv(one_gripper / "tables" / "ch4_rim5_tests.csv")
    assert t.empty                                   # no other gripper in the file
    theta = pd.read_csv(csv)["theta_error_deg"].to_numpy()
    assert len(theta) == 6 and theta.std() > 0       # a real spread, not a constant
    s = pd.read_csv(one_gripper / "tables" / "ch4_placement_summary.csv").set_index("axis")
    assert s.loc["theta", "rms"] == pytest.approx(math.sqrt(np.mean(theta ** 2)), rel=TABLE)
    md = _markdown(one_gripper / "notebooks" / "05_placement.ipynb")
    assert md.count("not testable: no other gripper") == 3
    assert (_ledger(one_gripper, "05_placement")["status"] == "other-inputs").all()
    import nbformat

    nb = nbformat.read(one_gripper / "notebooks" / "05_placement.ipynb", as_version=4)
    stderr = [o["text"] for c in nb.cells for o in c.get("outputs", [])
              if o.get("name") == "stderr"]
    assert not any("RuntimeWarning" in e for e in stderr), stderr


def test_bad_input_ends_the_cell_with_one_line(tmp_path):
    import nbformat
    import papermill

    bad = ROOT / "tests" / "data" / "malformed" / "placement_text_in_numeric.csv"
    with pytest.raises(papermill.PapermillExecutionError):
        execute_notebook(ROOT / "notebooks" / "05_placement.ipynb", tmp_path, data_path=str(bad))
    nb = nbformat.read(tmp_path / "notebooks" / "05_placement.ipynb", as_version=4)
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o["output_type"] == "error"]
    assert len(errors) == 1
    assert errors[0]["traceback"] == [f"InputError: {bad}:4: field 'x_error_mm': placement CSV: "
                                      "'abc': not a number"] or \
        (len(errors[0]["traceback"]) == 1 and f"{bad}:4: field 'x_error_mm'" in errors[0]["traceback"][0])
