"""Chapter 4.1 in tables and sentences: pull-test ledger rows, Table 4.1 and its % differences,
and the grasp's resistance to the test's own load — the computations of notebook 04.

Every sentence these functions return is built from the numbers passed in, so that it says
what the run computed, whichever data or grasp files it ran on.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from .. import ledger
from ..facts import MM
from ..grasp import load_grasp
from ..grippers import order_grippers, resolve_grasp_path
from ..gws import resistance
from ..trials.provenance import TrialData
from ..trials.stats import implied_epsilon, implied_peak, percent_difference

#: Table 4.1's % difference is printed to two decimals; the thesis truncated (4.636 → 4.63).
PCT_TOLERANCE = 0.005
PCT_SHORTENING = ("truncate", 2)
BASES = ("experimental", "epsilon")
_BASE_NAME = {"experimental": "vs_experiment", "epsilon": "vs_epsilon"}


def grasp_configs(grippers, grasp_dir) -> dict:
    """{gripper: GraspConfig} for every gripper in ``grippers`` that has a grasp file in
    ``grasp_dir`` (display order); grippers without one are left out (no ε to compare)."""
    paths = {g: resolve_grasp_path(g, grasp_dir) for g in order_grippers(grippers)}
    return {g: load_grasp(p) for g, p in paths.items() if Path(p).is_file()}


def _has(refs, *ids) -> bool:
    return all(i in refs.index for i in ids)


def pull_ledger_rows(summary: pd.DataFrame, refs, lever_mm: float, data: TrialData) -> list[dict]:
    """Ledger rows S4.1.<g>.peak, T4.1.<g>.peak and S4.1.<g>.torque from a pull summary.

    Tolerances are half the thesis' last printed digit (0.005 N, 0.0005 N·mm); grippers the
    thesis did not pull-test have no rows.
    """
    s = summary.set_index("gripper")
    rows = []
    for g in [g for g in s.index if _has(refs, f"S4.1.{g}.peak")]:
        peak, torque = s.loc[g, "peak_force_mean_N"], s.loc[g, "torque_mean_N_mm"]
        rows.append(ledger.entry(refs, f"S4.1.{g}.peak", peak, 0.005, data.note, **data.ledger_kw))
        rows.append(ledger.entry(refs, f"T4.1.{g}.peak", peak, 0.005, data.note, **data.ledger_kw))
        rows.append(ledger.entry(refs, f"S4.1.{g}.torque", torque, 0.0005,
                                 f"mean peak × {lever_mm:g} mm lever; " + data.note,
                                 **data.ledger_kw))
    return rows


def _thesis_columns(refs, g: str) -> dict:
    """Table 4.1's printed numbers for ``g`` and what they imply under both formulas."""
    if not _has(refs, f"T4.1.{g}.epsilon", f"T4.1.{g}.peak", f"T4.1.{g}.pct_difference"):
        return {}
    ref = refs["thesis_value"]
    e, f, pct = ref[f"T4.1.{g}.epsilon"], ref[f"T4.1.{g}.peak"], ref[f"T4.1.{g}.pct_difference"]
    out = {"thesis_epsilon_N": e, "thesis_peak_N": f, "thesis_pct_pct": pct}
    for base in BASES:
        out[f"thesis_inputs_pct_{_BASE_NAME[base]}_pct"] = percent_difference(e, f, base)
    for base in BASES:
        out[f"implied_peak_{_BASE_NAME[base]}_N"] = implied_peak(e, pct, base)
    for base in BASES:
        out[f"implied_epsilon_{_BASE_NAME[base]}_N"] = implied_epsilon(f, pct, base)
    return out


def table_4_1(grasps: dict, peaks, refs) -> pd.DataFrame:
    """Table 4.1 recomputed: ε of each grasp against the data's mean peak, both % formulas, and
    (for the thesis' grippers) the table's own numbers and the peak or ε its printed % implies.

    Parameters
    ----------
    grasps : dict
        {gripper: GraspConfig}.
    peaks : mapping
        {gripper: mean peak force, N}.
    refs : pandas.DataFrame
        Thesis references (:func:`gam.ledger.load_references`).

    Returns
    -------
    pandas.DataFrame
        One row per gripper with a grasp and a peak: ``epsilon_N`` (the listing's printed
        'FzTxTy', rows Ty, Tz, Fz), ``epsilon_rows_FzTxTy_N`` (rows Fz, Tx, Ty), ``peak_mean_N``,
        ``pct_difference_vs_experiment_pct`` = 100(ε − F)/F, ``..._vs_epsilon_pct`` = 100(ε − F)/ε,
        and the ``thesis_*`` / ``implied_*`` columns (NaN for other grippers).
    """
    cols = ["gripper", "epsilon_N", "epsilon_rows_FzTxTy_N", "peak_mean_N",
            "pct_difference_vs_experiment_pct", "pct_difference_vs_epsilon_pct",
            "thesis_epsilon_N", "thesis_peak_N", "thesis_pct_pct",
            "thesis_inputs_pct_vs_experiment_pct", "thesis_inputs_pct_vs_epsilon_pct",
            "implied_peak_vs_experiment_N", "implied_peak_vs_epsilon_N",
            "implied_epsilon_vs_experiment_N", "implied_epsilon_vs_epsilon_N"]
    rows = []
    for g in [g for g in grasps if g in peaks]:
        e = resistance.listing_epsilons(grasps[g])
        row = {"gripper": g, "epsilon_N": e["listing_FzTxTy"],
               "epsilon_rows_FzTxTy_N": e["rows_FzTxTy"], "peak_mean_N": peaks[g]}
        for base in BASES:
            row[f"pct_difference_{_BASE_NAME[base]}_pct"] = percent_difference(
                e["listing_FzTxTy"], peaks[g], base)
        rows.append({**row, **_thesis_columns(refs, g)})
    return pd.DataFrame(rows, columns=cols)


def _grasp_note(g: str, cfg, r) -> str:
    return (f"Listing A.1 port on grasp file {Path(cfg.path).name if cfg.path else g} ({cfg.status}: tilt "
            f"{math.degrees(cfg.tilt):.4g} deg, not published, recovered from Table 3.2); "
            f"the listing's printed 'FzTxTy' (rows Ty,Tz,Fz) gives {r.epsilon_N:.4f} N, the rows "
            f"Fz,Tx,Ty that the label names give {r.epsilon_rows_FzTxTy_N:.4f} N")


def _pct_note(r) -> str:
    note = (f"computed = 100(eps-F)/F from Table 4.1's own printed eps {r.thesis_epsilon_N:g} N "
            f"and F {r.thesis_peak_N:g} N (the formula check); (eps-F)/eps would give "
            f"{r.thesis_inputs_pct_vs_epsilon_pct:.3f}%. With gam's eps {r.epsilon_N:.4f} N and "
            f"the data's mean peak {r.peak_mean_N:.4g} N: {r.pct_difference_vs_experiment_pct:.3f}% "
            f"/ {r.pct_difference_vs_epsilon_pct:.3f}%. The printed {r.thesis_pct_pct:g}% implies "
            f"F = {r.implied_peak_vs_experiment_N:.4f} N under (eps-F)/F or F = "
            f"{r.implied_peak_vs_epsilon_N:.4f} N under (eps-F)/eps (or, with F = "
            f"{r.thesis_peak_N:g} N, eps = {r.implied_epsilon_vs_experiment_N:.4f} / "
            f"{r.implied_epsilon_vs_epsilon_N:.4f} N)")
    if abs(r.thesis_inputs_pct_vs_experiment_pct - r.thesis_pct_pct) <= 2 * PCT_TOLERANCE:
        return note + (f"; the printed value is the (eps-F)/F result "
                       f"{r.thesis_inputs_pct_vs_experiment_pct:.3f}% truncated to "
                       f"{PCT_SHORTENING[1]} decimals, not rounded")
    return note + "; the printed value does not follow from the table's own numbers under either formula"


def table_4_1_ledger_rows(t41: pd.DataFrame, grasps: dict, refs, grasps_are_thesis: bool = True,
                          epsilon_grippers=("three_point",)) -> list[dict]:
    """Ledger rows of Table 4.1: ε (for ``epsilon_grippers``; the four-point entry is scored
    in notebook 02) and the % difference, which is computed from the table's own printed ε and
    F, so it is scored whatever data the notebook ran on. ``grasps_are_thesis`` False (grasp
    files other than the shipped ones) makes the ε rows ``other-inputs``."""
    rows = []
    for r in t41[t41["thesis_pct_pct"].notna()].itertuples(index=False):
        g = r.gripper
        if g in epsilon_grippers:
            rows.append(ledger.entry(refs, f"T4.1.{g}.epsilon", r.epsilon_N, 5e-5,
                                     _grasp_note(g, grasps[g], r), status="fitted",
                                     thesis_inputs=grasps_are_thesis))
        rows.append(ledger.entry(refs, f"T4.1.{g}.pct_difference",
                                 r.thesis_inputs_pct_vs_experiment_pct, PCT_TOLERANCE,
                                 _pct_note(r), rounding=PCT_SHORTENING))
    return rows


def table_4_1_findings(t41: pd.DataFrame) -> str:
    """Markdown: which formula reproduces each printed % difference, and what it implies."""
    lines = []
    for r in t41[t41["thesis_pct_pct"].notna()].itertuples(index=False):
        follows = abs(r.thesis_inputs_pct_vs_experiment_pct - r.thesis_pct_pct) <= 2 * PCT_TOLERANCE
        verdict = (f"follows from 100(ε − F)/F = {r.thesis_inputs_pct_vs_experiment_pct:.3f} %, "
                   "truncated" if follows else
                   f"does not follow: 100(ε − F)/F = {r.thesis_inputs_pct_vs_experiment_pct:.2f} %, "
                   f"100(ε − F)/ε = {r.thesis_inputs_pct_vs_epsilon_pct:.2f} %")
        lines.append(f"- **{r.gripper}**: the printed {r.thesis_pct_pct:g} % (ε = "
                     f"{r.thesis_epsilon_N:g} N, F = {r.thesis_peak_N:g} N) {verdict}. It implies "
                     f"F = {r.implied_peak_vs_experiment_N:.4f} N under (ε − F)/F or "
                     f"{r.implied_peak_vs_epsilon_N:.4f} N under (ε − F)/ε.")
    return "\n".join(lines) or "No gripper of the data has Table 4.1 values in the thesis."


_LP_COLUMNS = ["gripper", "bound", "max_pull_N", "torque_at_max_N_mm", "suction_N",
               "force_bound_N", "measured_peak_N", "listing_epsilon_N"]
_HULL_COLUMNS = ["gripper", "listing_epsilon_N", "hull_extent_along_test_N",
                 "pull_to_hull_boundary_N", "angle_test_vs_epsilon_facet_deg",
                 "test_direction_TyTzFz", "epsilon_facet_normal_TyTzFz", "measured_peak_N"]


def resistance_tables(grasps: dict, peaks, lever: float) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The test's own load against each grasp: the LP's largest balanced pull (L1 and L∞
    bounds) and the test direction in the listing's hull (:mod:`gam.gws.resistance`).

    Parameters
    ----------
    grasps : dict
        {gripper: GraspConfig}.
    peaks : mapping
        {gripper: measured mean peak, N}; grippers without a peak get NaN.
    lever : float
        The pull's lever about the centre of mass, m.
    """
    lp = pd.DataFrame(columns=_LP_COLUMNS, data=[{
        "gripper": g, "bound": b, "max_pull_N": r.force, "torque_at_max_N_mm": r.torque / MM,
        "suction_N": r.suction, "force_bound_N": grasps[g].force_bound,
        "measured_peak_N": peaks.get(g, math.nan),
        "listing_epsilon_N": resistance.listing_epsilons(grasps[g])["listing_FzTxTy"],
    } for g in grasps for b in ("L1", "Linf")
        for r in [resistance.max_pull_force(grasps[g], lever=lever, bound=b)]])
    direc = pd.DataFrame(columns=_HULL_COLUMNS, data=[{
        "gripper": g, "listing_epsilon_N": d["epsilon"], "hull_extent_along_test_N": d["extent"],
        "pull_to_hull_boundary_N": d["force"], "angle_test_vs_epsilon_facet_deg": d["angle_deg"],
        "test_direction_TyTzFz": " ".join(f"{v:.4f}" for v in d["direction"]),
        "epsilon_facet_normal_TyTzFz": " ".join(f"{v:.4f}" for v in d["failure_direction"]),
        "measured_peak_N": peaks.get(g, math.nan),
    } for g in grasps for d in [resistance.directional_resistance(grasps[g], lever=lever)]])
    return lp, direc


def _ranking(values: dict) -> list[str]:
    return sorted(values, key=lambda g: -values[g])


def resistance_findings(lp: pd.DataFrame) -> str:
    """Markdown: the grippers ranked by the LP's pull under each bound and by the measured peak,
    with every pair whose order the LP reverses."""
    if lp.empty:
        return "No gripper of the data has a grasp file: no resistance to compute."
    measured = lp.drop_duplicates("gripper").set_index("gripper")["measured_peak_N"].dropna()
    lines = []
    for bound, s in lp.groupby("bound", sort=False):
        pull = s.set_index("gripper")["max_pull_N"]
        order = " > ".join(f"{g} ({pull[g]:.3f} N)" for g in _ranking(pull.to_dict()))
        flips = [f"{a} more pull than {b}" for a in pull.index for b in pull.index
                 if a in measured and b in measured and pull[a] > pull[b]
                 and measured[a] < measured[b]]
        rev = (f" — a reversal of the measured order: the LP gives {'; '.join(flips)}"
               if flips else "")
        lines.append(f"- **{bound}** bound: {order}{rev}.")
    if len(measured):
        lines.append("- measured mean peak: " + " > ".join(
            f"{g} ({measured[g]:.3f} N)" for g in _ranking(measured.to_dict())) + ".")
    return "\n".join(lines)
