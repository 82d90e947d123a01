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
from ..facts import MM, PULL_LEVER
from ..grasp import load_grasp
from ..grippers import order_grippers, resolve_grasp_path
from ..gws import resistance
from ..trials.provenance import TrialData
from ..trials.stats import implied_epsilon, implied_peak, percent_difference
from .gws import status_table as status_table  # notebook 04's ledger table

#: Table 4.1's % difference is printed to two decimals; truncation (4.636 → 4.63) is one way
#: the printed 4.63 follows from the printed ε and F.
PCT_TOLERANCE = 0.005
PCT_SHORTENING = ("truncate", 2)
#: §4.1's "approximately 4% and 10%": read as whole percent, shortened by truncation if at all.
DEVIATION_TOLERANCE = 0.5
DEVIATION_SHORTENING = ("truncate", 0)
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
    """Ledger rows S4.1.<g>.peak, T4.1.<g>.peak (from the data) and S4.1.<g>.torque (the
    thesis' own arithmetic: its printed peak × the lever, a ``check``) from a pull summary.

    Tolerances are half the thesis' last printed digit (0.005 N, 0.0005 N·mm); grippers the
    thesis did not pull-test have no rows. The torque rows are scored whatever the data, but
    only at §4.1's lever (:data:`gam.facts.PULL_LEVER`).
    """
    s = summary.set_index("gripper")
    rows = []
    for g in [g for g in s.index if _has(refs, f"S4.1.{g}.peak")]:
        peak = s.loc[g, "peak_force_mean_N"]
        rows.append(ledger.entry(refs, f"S4.1.{g}.peak", peak, 0.005, data.note, **data.ledger_kw))
        rows.append(ledger.entry(refs, f"T4.1.{g}.peak", peak, 0.005, data.note, **data.ledger_kw))
        printed = float(refs.loc[f"S4.1.{g}.peak", "thesis_value"])
        rows.append(ledger.check(
            refs, f"S4.1.{g}.torque", printed * lever_mm, 0.0005,
            f"the thesis' own arithmetic: its peak {printed:g} N × the {lever_mm:g} mm lever "
            "(§4.1) - a check of the thesis, not of data (the data's mean torque is in "
            "ch4_pull_summary)", thesis_inputs=lever_mm * MM == PULL_LEVER))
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
        'FzTxTy', rows Ty, Tz, Fz), ``epsilon_rows_FzTxTy_N`` (rows Fz, Tx, Ty),
        ``data_peak_mean_N`` (the data's mean peak: on the shipped data a reconstruction),
        ``pct_difference_vs_experiment_pct`` = 100(ε − F)/F, ``..._vs_epsilon_pct`` = 100(ε − F)/ε,
        and the ``thesis_*`` / ``implied_*`` columns (NaN for other grippers).
    """
    cols = ["gripper", "epsilon_N", "epsilon_rows_FzTxTy_N", "data_peak_mean_N",
            "pct_difference_vs_experiment_pct", "pct_difference_vs_epsilon_pct",
            "thesis_epsilon_N", "thesis_peak_N", "thesis_pct_pct",
            "thesis_inputs_pct_vs_experiment_pct", "thesis_inputs_pct_vs_epsilon_pct",
            "implied_peak_vs_experiment_N", "implied_peak_vs_epsilon_N",
            "implied_epsilon_vs_experiment_N", "implied_epsilon_vs_epsilon_N"]
    rows = []
    for g in [g for g in grasps if g in peaks]:
        e = resistance.listing_epsilons(grasps[g])
        row = {"gripper": g, "epsilon_N": e["listing_FzTxTy"],
               "epsilon_rows_FzTxTy_N": e["rows_FzTxTy"], "data_peak_mean_N": peaks[g]}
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


def _follows(r) -> bool:
    """True when 100(ε − F)/F of Table 4.1's printed ε and F gives its printed % (to 2 decimals,
    rounded or truncated)."""
    return abs(r.thesis_inputs_pct_vs_experiment_pct - r.thesis_pct_pct) <= 2 * PCT_TOLERANCE


def rounding_peaks(epsilon: float, pct: float, decimals: int) -> tuple[float, float]:
    """The peaks F (an open-closed interval) for which 100(ε − F)/F rounds to ``pct`` at
    ``decimals`` decimals: an unprinted F that gives the printed % without truncation.

    A hand case: ε = 0.105 N and 5.00 % at two decimals need 100(ε − F)/F in [4.995, 5.005),
    F = ε / (1 + p/100):

    >>> lo, hi = rounding_peaks(0.105, 5.0, 2)
    >>> round(lo, 7), round(hi, 7)
    (0.0999952, 0.1000048)
    """
    half = 0.5 * 10.0 ** -decimals
    return (implied_peak(epsilon, pct + half, "experimental"),
            implied_peak(epsilon, pct - half, "experimental"))


def _data_peak(label: str) -> str:
    return f"the mean peak of the data ({label})" if label else "the data's mean peak"


def _pct_note(r, label: str = "", unexplained: tuple = ()) -> str:
    note = (f"computed = 100(eps-F)/F from Table 4.1's own printed eps {r.thesis_epsilon_N:g} N "
            f"and F {r.thesis_peak_N:g} N (the formula check); (eps-F)/eps would give "
            f"{r.thesis_inputs_pct_vs_epsilon_pct:.3f}%. With gam's eps {r.epsilon_N:.4f} N and "
            f"{_data_peak(label)} {r.data_peak_mean_N:.4g} N: {r.pct_difference_vs_experiment_pct:.3f}% "
            f"/ {r.pct_difference_vs_epsilon_pct:.3f}%. The printed {r.thesis_pct_pct:g}% implies "
            f"F = {r.implied_peak_vs_experiment_N:.4f} N under (eps-F)/F or F = "
            f"{r.implied_peak_vs_epsilon_N:.4f} N under (eps-F)/eps (or, with F = "
            f"{r.thesis_peak_N:g} N, eps = {r.implied_epsilon_vs_experiment_N:.4f} / "
            f"{r.implied_epsilon_vs_epsilon_N:.4f} N)")
    if not _follows(r):
        return note + "; the printed value does not follow from the table's own numbers under either formula"
    lo, hi = rounding_peaks(r.thesis_epsilon_N, r.thesis_pct_pct, PCT_SHORTENING[1])
    others = [g for g in unexplained if g != r.gripper]
    return note + (f"; one explanation: the (eps-F)/F result "
                   f"{r.thesis_inputs_pct_vs_experiment_pct:.3f}% truncated to "
                   f"{PCT_SHORTENING[1]} decimals (rounded it is "
                   f"{round(r.thesis_inputs_pct_vs_experiment_pct, PCT_SHORTENING[1]):g}%). Not "
                   f"established: rounding gives {r.thesis_pct_pct:g}% for an unprinted F in "
                   f"({lo:.7f}, {hi:.7f}] N"
                   + (f", and the % of {', '.join(others)} follows from no formula on the printed "
                      "numbers, so the author used unprinted values" if others else ""))


def _deviation_note(r) -> str:
    return (f"§4.1's 'approximately' deviation; computed = 100(eps-F)/F from Table 4.1's printed "
            f"eps {r.thesis_epsilon_N:g} N and F {r.thesis_peak_N:g} N = "
            f"{r.thesis_inputs_pct_vs_experiment_pct:.3f}%; Table 4.1 prints "
            f"{r.thesis_pct_pct:g}%, whose whole part the text gives"
            + ("" if _follows(r) else "; the printed % itself does not follow from eps and F"))


def table_4_1_ledger_rows(t41: pd.DataFrame, grasps: dict, refs, grasps_are_thesis: bool = True,
                          epsilon_grippers=("three_point",), data_label: str = "") -> list[dict]:
    """Ledger rows of Table 4.1: ε (for ``epsilon_grippers``; the four-point entry is scored
    in notebook 02), the % difference and §4.1's "approximately" deviation. The last two are
    computed from the table's own printed ε and F, so they are scored whatever data the
    notebook ran on; ``data_label`` names the data in the notes. ``grasps_are_thesis`` False
    (grasp files other than the shipped ones) makes the ε rows ``other-inputs``."""
    rows = []
    printed = t41[t41["thesis_pct_pct"].notna()]
    unexplained = tuple(r.gripper for r in printed.itertuples(index=False) if not _follows(r))
    for r in printed.itertuples(index=False):
        g = r.gripper
        if g in epsilon_grippers:
            rows.append(ledger.entry(refs, f"T4.1.{g}.epsilon", r.epsilon_N, 5e-5,
                                     _grasp_note(g, grasps[g], r), status="fitted",
                                     thesis_inputs=grasps_are_thesis))
        rows.append(ledger.entry(refs, f"T4.1.{g}.pct_difference",
                                 r.thesis_inputs_pct_vs_experiment_pct, PCT_TOLERANCE,
                                 _pct_note(r, data_label, unexplained), rounding=PCT_SHORTENING))
        if _has(refs, f"S4.1.{g}.deviation"):
            rows.append(ledger.check(refs, f"S4.1.{g}.deviation",
                                     r.thesis_inputs_pct_vs_experiment_pct, DEVIATION_TOLERANCE,
                                     _deviation_note(r), rounding=DEVIATION_SHORTENING))
    return rows


def table_4_1_findings(t41: pd.DataFrame) -> str:
    """Markdown: which formula reproduces each printed % difference, and what it implies."""
    lines = []
    for r in t41[t41["thesis_pct_pct"].notna()].itertuples(index=False):
        lo, hi = rounding_peaks(r.thesis_epsilon_N, r.thesis_pct_pct, PCT_SHORTENING[1])
        verdict = (f"is 100(ε − F)/F = {r.thesis_inputs_pct_vs_experiment_pct:.3f} % truncated — "
                   f"one explanation: rounded, it follows from an unprinted F in ({lo:.7f}, "
                   f"{hi:.7f}] N" if _follows(r) else
                   f"does not follow: 100(ε − F)/F = {r.thesis_inputs_pct_vs_experiment_pct:.2f} %, "
                   f"100(ε − F)/ε = {r.thesis_inputs_pct_vs_epsilon_pct:.2f} %")
        lines.append(f"- **{r.gripper}**: the printed {r.thesis_pct_pct:g} % (ε = "
                     f"{r.thesis_epsilon_N:g} N, F = {r.thesis_peak_N:g} N) {verdict}. It implies "
                     f"F = {r.implied_peak_vs_experiment_N:.4f} N under (ε − F)/F or "
                     f"{r.implied_peak_vs_epsilon_N:.4f} N under (ε − F)/ε.")
    return "\n".join(lines) or "No gripper of the data has Table 4.1 values in the thesis."


_LP_COLUMNS = ["gripper", "bound", "max_pull_N", "torque_at_max_N_mm", "suction_N",
               "force_bound_N", "data_peak_mean_N", "listing_epsilon_N"]
_HULL_COLUMNS = ["gripper", "listing_epsilon_N", "hull_extent_along_test_N",
                 "pull_to_hull_boundary_N", "angle_test_vs_epsilon_facet_deg",
                 "test_direction_TyTzFz", "epsilon_facet_normal_TyTzFz", "data_peak_mean_N"]


def resistance_tables(grasps: dict, peaks, lever: float) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The test's own load against each grasp: the LP's largest balanced pull (L1 and L∞
    bounds) and the test direction in the listing's hull (:mod:`gam.gws.resistance`).

    Parameters
    ----------
    grasps : dict
        {gripper: GraspConfig}.
    peaks : mapping
        {gripper: mean peak of the trial data, N} (``data_peak_mean_N``: on the shipped data a
        reconstruction, not a measurement); grippers without a peak get NaN.
    lever : float
        The pull's lever about the centre of mass, m.
    """
    lp = pd.DataFrame(columns=_LP_COLUMNS, data=[{
        "gripper": g, "bound": b, "max_pull_N": r.force, "torque_at_max_N_mm": r.torque / MM,
        "suction_N": r.suction, "force_bound_N": grasps[g].force_bound,
        "data_peak_mean_N": peaks.get(g, math.nan),
        "listing_epsilon_N": resistance.listing_epsilons(grasps[g])["listing_FzTxTy"],
    } for g in grasps for b in ("L1", "Linf")
        for r in [resistance.max_pull_force(grasps[g], lever=lever, bound=b)]])
    direc = pd.DataFrame(columns=_HULL_COLUMNS, data=[{
        "gripper": g, "listing_epsilon_N": d["epsilon"], "hull_extent_along_test_N": d["extent"],
        "pull_to_hull_boundary_N": d["force"], "angle_test_vs_epsilon_facet_deg": d["angle_deg"],
        "test_direction_TyTzFz": " ".join(f"{v:.4f}" for v in d["direction"]),
        "epsilon_facet_normal_TyTzFz": " ".join(f"{v:.4f}" for v in d["failure_direction"]),
        "data_peak_mean_N": peaks.get(g, math.nan),
    } for g in grasps for d in [resistance.directional_resistance(grasps[g], lever=lever)]])
    return lp, direc


def _ranking(values: dict) -> list[str]:
    return sorted(values, key=lambda g: -values[g])


def resistance_findings(lp: pd.DataFrame, data_label: str = "") -> str:
    """Markdown: the grippers ranked by the LP's pull under each bound and by the data's mean
    peak (``data_label`` says what the data are), with every pair whose order the LP reverses."""
    if lp.empty:
        return "No gripper of the data has a grasp file: no resistance to compute."
    peak = lp.drop_duplicates("gripper").set_index("gripper")["data_peak_mean_N"].dropna()
    lines = []
    for bound, s in lp.groupby("bound", sort=False):
        pull = s.set_index("gripper")["max_pull_N"]
        order = " > ".join(f"{g} ({pull[g]:.3f} N)" for g in _ranking(pull.to_dict()))
        flips = [f"{a} more pull than {b}" for a in pull.index for b in pull.index
                 if a in peak and b in peak and pull[a] > pull[b] and peak[a] < peak[b]]
        rev = (f" — a reversal of the data's order: the LP gives {'; '.join(flips)}"
               if flips else "")
        lines.append(f"- **{bound}** bound: {order}{rev}.")
    if len(peak):
        lines.append(f"- {_data_peak(data_label)}: " + " > ".join(
            f"{g} ({peak[g]:.3f} N)" for g in _ranking(peak.to_dict())) + ".")
    return "\n".join(lines)
