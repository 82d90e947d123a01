"""The Chapter 4 report functions behind notebooks 04 and 05 (gam.reports.pull,
gam.reports.placement, gam.trials.provenance) on hand-made inputs with answers computed by hand."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from gam.facts import PLACEMENT_REQUIREMENT, Requirement
from gam.ledger import load_references
from gam.reports import placement as pr
from gam.reports import pull as pu
from gam.trials import reconstruct, stats
from gam.trials.provenance import RECONSTRUCTION_LABEL, data_label, trial_data


@pytest.fixture(scope="module")
def refs(root):
    return load_references(root / "data")


def test_data_label_and_provenance(root, tmp_path):
    d = root / "data"
    assert data_label(d / "trials" / "placement.csv", d) == RECONSTRUCTION_LABEL
    assert data_label(tmp_path / "lab.csv", d) == "your data: lab.csv"
    shipped = trial_data(None, d, "pull")
    assert shipped.reconstructed and shipped.ledger_kw == {"status": "not-reproducible",
                                                           "thesis_inputs": True}
    assert "reconstruction" in shipped.note and "reconstruction" in shipped.markdown()
    mine = trial_data(tmp_path / "lab.csv", d, "pull")
    assert not mine.reconstructed and mine.ledger_kw == {"thesis_inputs": False}
    assert mine.note == f"computed from {tmp_path / 'lab.csv'}"


def test_table_4_1_by_hand(root, refs):
    grasps = pu.grasp_configs(["four_point", "three_point", "no_such_design"], root / "data" / "grasps")
    assert list(grasps) == ["three_point", "four_point"]          # display order, missing left out
    t = pu.table_4_1(grasps, {"three_point": 0.2, "four_point": 0.1}, refs).set_index("gripper")
    r = t.loc["three_point"]
    assert r.pct_difference_vs_experiment_pct == pytest.approx(100 * (r.epsilon_N - 0.2) / 0.2)
    assert r.pct_difference_vs_epsilon_pct == pytest.approx(100 * (r.epsilon_N - 0.2) / r.epsilon_N)
    # the table's own numbers: 100 (0.1151 − 0.11)/0.11 = 4.636 %, and what 4.63 % implies
    assert r.thesis_inputs_pct_vs_experiment_pct == pytest.approx(100 * 0.0051 / 0.11)
    assert r.implied_peak_vs_experiment_N == pytest.approx(0.1151 / 1.0463)
    assert r.implied_epsilon_vs_epsilon_N == pytest.approx(0.11 / (1 - 0.0463))
    rows = {x["id"]: x for x in pu.table_4_1_ledger_rows(t.reset_index(), grasps, refs)}
    assert rows["T4.1.three_point.pct_difference"]["status"] == "rounding"   # 4.636 truncated
    note = rows["T4.1.three_point.pct_difference"]["note"]
    # truncation is one explanation: 100 (0.1151 − F)/F rounds to 4.63 for F in (0.1151/1.04635,
    # 0.1151/1.04625], and the four-point % follows from nothing printed
    assert "one explanation" in note and "Not established" in note
    assert f"({0.1151 / 1.04635:.7f}, {0.1151 / 1.04625:.7f}] N" in note and "four_point" in note
    assert rows["T4.1.four_point.pct_difference"]["status"] == "differs-explained"
    assert rows["T4.1.three_point.epsilon"]["status"] == "fitted"
    # §4.1's "approximately 4% and 10%": 4.636 truncated to 4; 11.8 is not 10
    assert rows["S4.1.three_point.deviation"]["status"] == "rounding"
    assert rows["S4.1.four_point.deviation"]["status"] == "differs-explained"
    assert rows["S4.1.four_point.deviation"]["computed_value"] == pytest.approx(100 * 0.0177 / 0.15)
    md = pu.table_4_1_findings(t.reset_index())
    assert "4.636 % truncated — one explanation" in md and "does not follow" in md


def test_pull_ledger_rows_follow_the_data(refs, root, tmp_path):
    summary = pd.DataFrame({"gripper": ["three_point", "mine"], "peak_force_mean_N": [0.11, 0.3],
                            "torque_mean_N_mm": [0.275, 0.75]})
    shipped = {r["id"]: r for r in pu.pull_ledger_rows(summary, refs, 2.5,
                                                       trial_data(None, root / "data", "pull"))}
    assert set(shipped) == {"S4.1.three_point.peak", "T4.1.three_point.peak",
                            "S4.1.three_point.torque"}                   # no row for 'mine'
    assert shipped["S4.1.three_point.peak"]["status"] == "not-reproducible"
    # 0.11 N × 2.5 mm = 0.275 N·mm: the thesis' own arithmetic, whatever the data
    assert shipped["S4.1.three_point.torque"]["status"] == "check"
    assert shipped["S4.1.three_point.torque"]["computed_value"] == pytest.approx(0.11 * 2.5)
    lab = {r["id"]: r for r in pu.pull_ledger_rows(
        summary.assign(peak_force_mean_N=[0.5, 0.3]), refs, 2.5,
        trial_data(tmp_path / "p.csv", root / "data", "pull"))}
    assert lab["S4.1.three_point.peak"]["status"] == "other-inputs"
    assert lab["S4.1.three_point.torque"]["status"] == "check"
    moved = pu.pull_ledger_rows(summary, refs, 3.0, trial_data(None, root / "data", "pull"))
    assert {r["status"] for r in moved if r["id"].endswith("torque")} == {"other-inputs"}


def test_resistance_findings_state_reversals():
    lp = pd.DataFrame({"gripper": ["a", "a", "b", "b"], "bound": ["L1", "Linf", "L1", "Linf"],
                       "max_pull_N": [0.2, 0.3, 0.1, 0.4], "data_peak_mean_N": [0.1, 0.1, 0.2, 0.2]})
    md = pu.resistance_findings(lp, "reconstruction, not measured")
    assert "mean peak of the data (reconstruction, not measured)" in md and "measured order" not in md
    l1, linf = md.splitlines()[:2]
    assert "reversal" in l1 and "a more pull than b" in l1
    assert "reversal" not in linf
    assert "b (0.200 N) > a (0.100 N)" in md


def _target(**kw):
    base = dict(gripper="g", axis="theta", n=10, min=-3.0, max=3.0, median=0.0, rms=2.0)
    return pd.DataFrame([{**base, **kw}])


def test_guaranteed_failures_by_hand():
    # both range ends fail (2); n rms² = 40 ≤ k·9 + (10 − k)·1 needs k ≥ 30/8 → 4
    g = pr.guaranteed_failures(_target(), PLACEMENT_REQUIREMENT)
    assert g.loc[0, "min_failures_any_consistent_data"] == 4 and g.loc[0, "tolerance"] == 1.0
    g = pr.guaranteed_failures(_target(axis="x", min=-0.1, max=0.1, rms=0.05),
                               Requirement(position=0.2e-3))
    assert g.loc[0, "min_failures_any_consistent_data"] == 0 and g.loc[0, "tolerance"] == 0.2


def test_y_paragraph_fits_and_the_x_paragraph_is_printed_twice(refs):
    y = pr.y_paragraphs(reconstruct.placement_targets(refs), refs).set_index("gripper")
    assert y["y_paragraph_consistent"].all()
    assert y.loc["three_point", "max_abs_y_mm"] == pytest.approx(0.19)
    assert not [c for c in y.columns if "repeat" in c]                 # no Y reading of the repeat
    x = pr.x_paragraph_repeat(refs).set_index("gripper")
    assert set(x.index) == {"surface", "three_point", "four_point"} and x["same"].all()
    assert "prints its X paragraph twice" in pr.x_paragraph_repeat_markdown(x.reset_index())
    other = x.reset_index().assign(repeated_paragraph_rms_mm=0.5, same=False)
    assert "not a copy" in pr.x_paragraph_repeat_markdown(other)


def test_requirement_row_counts_failures_any_data_must_have(refs):
    targets = reconstruct.placement_targets(refs)
    guaranteed = pr.guaranteed_failures(targets, PLACEMENT_REQUIREMENT)
    row, = pr.requirement_row(guaranteed, refs, PLACEMENT_REQUIREMENT)
    # the four-point θ range −1.1..+1.2 deg puts both ends outside ±1 deg
    assert row["computed_value"] == 2 and row["status"] == "differs-explained"
    loose, = pr.requirement_row(pr.guaranteed_failures(targets, Requirement(rotation_deg=2.0)),
                                refs, Requirement(rotation_deg=2.0))
    assert loose["status"] == "other-inputs" and loose["computed_value"] == 0


COLS = ["gripper", "trial", "x_error_mm", "y_error_mm", "theta_error_deg"]


def test_conclusion_on_one_gripper_data_is_not_a_finding(refs, root, tmp_path):
    df = pd.DataFrame([("lab", i + 1, 0.01 * i, 0.0, 0.2) for i in range(10)], columns=COLS)
    tests = stats.compare_grippers(df, "four_point", others=["lab"])
    ps = stats.pass_summary(stats.pass_fail(df))
    guaranteed = pr.guaranteed_failures(reconstruct.placement_targets(refs), PLACEMENT_REQUIREMENT)
    data = trial_data(tmp_path / "lab.csv", root / "data", "placement")
    md = pr.conclusion_markdown(tests, ps, guaranteed, "four_point", data, PLACEMENT_REQUIREMENT)
    assert md.count("not testable") == 3 and "significantly" not in md
    assert "lab 10 of 10 placements pass" in md and "your data: lab.csv" in md
    # the thesis-summary sentence is about the thesis, whatever the data
    assert "5 of 10 (surface), 6 of 10 (three_point), 2 of 10 (four_point)" in md


def test_conclusion_names_the_significant_axes(refs, root):
    rows = [(g, t + 1, s * (0.1 if t % 2 else -0.1), 0.05, s * (1 if t % 2 else -1))
            for g, s in (("four_point", 0.5), ("surface", 2.0)) for t in range(10)]
    df = pd.DataFrame(rows, columns=COLS)
    tests = stats.compare_grippers(df, "four_point")
    md = pr.conclusion_markdown(tests, stats.pass_summary(stats.pass_fail(df)),
                                pr.guaranteed_failures(reconstruct.placement_targets(refs),
                                                       PLACEMENT_REQUIREMENT),
                                "four_point", trial_data(None, root / "data", "placement"),
                                PLACEMENT_REQUIREMENT)
    x, y, th = (l for l in md.splitlines() if l.startswith("- **"))
    assert "significantly smaller" in x and "significantly smaller" in th
    assert "not shown smaller" in y                                     # same y errors: p = 1


def test_placement_ledger_rows_other_data_never_scored(refs, root, tmp_path):
    targets = reconstruct.placement_targets(refs)
    df = pd.DataFrame([(g, i + 1, 0.1, 0.1, 0.1) for g in ("surface", "three_point", "four_point")
                       for i in range(10)], columns=COLS)
    check = reconstruct.placement_check(df, targets)
    rows = pr.placement_ledger_rows(check, refs,
                                    trial_data(tmp_path / "x.csv", root / "data", "placement"))
    assert len(rows) == 3 + 36 and {r["status"] for r in rows} == {"other-inputs"}


def test_no_grasp_file_gives_empty_tables_not_an_error(refs, root):
    grasps = pu.grasp_configs(["lab_gripper"], root / "data" / "grasps")
    assert grasps == {}
    t = pu.table_4_1(grasps, {"lab_gripper": 0.2}, refs)
    assert t.empty and pu.table_4_1_ledger_rows(t, grasps, refs) == []
    lp, direc = pu.resistance_tables(grasps, {"lab_gripper": 0.2}, 2.5e-3)
    assert lp.empty and "max_pull_N" in lp.columns and direc.empty
    assert "no resistance" in pu.resistance_findings(lp)


def _place(counts: dict) -> pd.DataFrame:
    rows = [(g, t + 1, 0.01 * t * (i + 1), -0.02 * t, 0.1 * (t % 3) * (i + 1))
            for i, (g, n) in enumerate(counts.items()) for t in range(n)]
    return pd.DataFrame(rows, columns=["gripper", "trial", "x_error_mm", "y_error_mm",
                                       "theta_error_deg"])


@pytest.mark.slow
def test_tests_markdown_states_the_run():
    tests = stats.compare_grippers(_place({"rim5": 10, "tri": 12, "flat": 10}), "rim5")
    md = pr.tests_markdown(tests, "rim5")
    assert "Trials per gripper: rim5 10, flat 10, tri 12." in md
    assert "RMS²_other − RMS²_rim5" in md
    assert f"C(22, 10) = {math.comb(22, 10):,} splits" in md and "C(20, 10) = 184,756" in md
    assert "covers the 6 testable tests together." in md
    one = stats.compare_grippers(_place({"a": 10, "b": 1}), "a")
    assert "covers the 0 testable tests" in pr.tests_markdown(one, "a")
    assert "3 not testable" in pr.tests_markdown(one, "a")
    big = stats.compare_grippers(_place({"a": 40, "b": 40}), "a")
    assert f"{stats.N_RESAMPLES:,} seeded random splits" in pr.tests_markdown(big, "a")
    empty = stats.compare_grippers(_place({"a": 10}), "a")
    assert pr.tests_markdown(empty, "a") == "`a` has no other gripper to be compared with: no test."


def test_tests_table_name_keeps_the_thesis_name():
    assert pr.tests_table_name("four_point") == "ch4_four_point_tests"
    assert pr.tests_table_name("rim5") == "ch4_rim5_tests"


def test_interval_markdown_follows_the_counts():
    assert pr.interval_markdown(_place({"a": 8, "b": 10})) == (
        "Bootstrap intervals from 8–10 placements per gripper (a 8, b 10) — few values: these "
        "intervals are wide and somewhat optimistic.")
    assert "few values" not in pr.interval_markdown(_place({"a": 40}))


def test_x_paragraph_repeat_without_thesis_values():
    refs = load_references("data")
    rep = pr.x_paragraph_repeat(refs)
    on_thesis = pr.x_paragraph_repeat_markdown(rep)
    other = pr.x_paragraph_repeat_markdown(rep, thesis=False)
    value = f"{rep['repeated_paragraph_rms_mm'].iloc[0]:g} mm"
    assert value in on_thesis and value not in other and "ch4_x_paragraph_repeat" in other
