"""Chapter 4.2 in tables and sentences: the §4.2.1 Y-paragraph check, the failures every data set
with the reported summaries must have, the ledger rows, and the conclusion of the run — the
computations of notebook 05.

Sentences are built from the tables passed in: the conclusion describes the data the notebook
ran on, and the statements about the thesis' summaries are labelled as such.
"""

from __future__ import annotations

import pandas as pd

from .. import ledger
from ..facts import Requirement
from ..trials.provenance import TrialData
from ..trials.reconstruct import AXES, STATS, reconstruction_sensitivity, rms_bounds
from ..trials.stats import PLACEMENT_AXES, min_failures

#: Ledger tolerances: half the thesis' last printed digit (mm for x and y, deg for θ).
TOLERANCE = {"mm": {"n": 0, "min": 0.005, "max": 0.005, "median": 0.005, "rms": 0.0005},
             "deg": {"n": 0, "min": 0.05, "max": 0.05, "median": 0.05, "rms": 0.005}}


def thesis_rms(refs, grippers) -> dict:
    """{(gripper, axis): the thesis' RMS} for the thesis grippers among ``grippers``."""
    return {(g, a): refs.loc[i, "thesis_value"] for g in grippers for a, (sec, _) in AXES.items()
            for i in [f"{sec}.{a}_rms.{g}"] if i in refs.index}


def y_paragraphs(targets: pd.DataFrame, refs) -> pd.DataFrame:
    """Which RMS values of §4.2.1 can be Y values given Figure 4.5's Y range and median: the Y
    paragraph's own and those of the X paragraph it repeats under the Y heading (exact
    attainable interval, :func:`gam.trials.reconstruct.rms_bounds`)."""
    ref = refs["thesis_value"]
    yt = targets[targets["axis"] == "y"].set_index("gripper")
    return pd.DataFrame([{
        "gripper": g, "y_min_mm": yt.loc[g, "min"], "y_max_mm": yt.loc[g, "max"],
        "y_median_mm": yt.loc[g, "median"],
        "max_abs_y_mm": max(abs(yt.loc[g, "min"]), abs(yt.loc[g, "max"])),
        "rms_attainable_min_mm": b[0], "rms_attainable_max_mm": b[1],
        "y_paragraph_rms_mm": ref[f"S4.2.1.y_rms.{g}"],
        "y_paragraph_consistent": b[0] <= ref[f"S4.2.1.y_rms.{g}"] <= b[1],
        "repeated_paragraph_rms_mm": ref[f"S4.2.1.y_rms_repeat.{g}"],
        "repeated_paragraph_consistent": b[0] <= ref[f"S4.2.1.y_rms_repeat.{g}"] <= b[1],
    } for g in yt.index for b in [rms_bounds(yt.loc[g, "min"], yt.loc[g, "max"],
                                             yt.loc[g, "median"], int(yt.loc[g, "n"]))]])


def guaranteed_failures(targets: pd.DataFrame, req: Requirement) -> pd.DataFrame:
    """Per (gripper, axis) of the thesis' summaries: the fewest placements outside the
    requirement that any data with the reported range, median and RMS must have
    (:func:`gam.trials.stats.min_failures`)."""
    tol = {"mm": req.position_mm, "deg": req.rotation_deg}
    return pd.DataFrame([{
        "gripper": t.gripper, "axis": t.axis, "tolerance": tol[PLACEMENT_AXES[t.axis][1]],
        "n": t.n, "thesis_min": t.min, "thesis_max": t.max, "thesis_median": t.median,
        "thesis_rms": t.rms,
        "min_failures_any_consistent_data": min_failures(
            t.min, t.max, t.median, t.rms, t.n, tol[PLACEMENT_AXES[t.axis][1]]),
    } for t in targets.itertuples(index=False)])


def _repeat_note(y) -> str:
    word = {True: "consistent", False: "INCONSISTENT"}
    return (f"§4.2.1 repeats its X paragraph under the Y heading; {y.repeated_paragraph_rms_mm:g} mm "
            f"is the X RMS, and it is {word[bool(y.repeated_paragraph_consistent)]} with Figure "
            f"4.5's Y range [{y.y_min_mm:g}, {y.y_max_mm:g}] mm and median {y.y_median_mm:g} mm "
            f"(attainable Y RMS [{y.rms_attainable_min_mm:.3f}, {y.rms_attainable_max_mm:.3f}] mm); "
            f"the Y paragraph's {y.y_paragraph_rms_mm:g} mm is "
            f"{word[bool(y.y_paragraph_consistent)]}; computed = Y RMS of the data")


def placement_ledger_rows(check: pd.DataFrame, yrep: pd.DataFrame, refs,
                          data: TrialData) -> list[dict]:
    """Ledger rows of §4.2: N, range ends, median and RMS per gripper and axis from ``check``
    (:func:`gam.trials.reconstruct.placement_check`), and the repeated-paragraph rows."""
    chk = check.set_index(["gripper", "axis", "statistic"])["data"]
    rows = [ledger.entry(refs, f"S4.2.1.n.{g}", chk[(g, "x", "n")], 0, data.note, **data.ledger_kw)
            for g in check["gripper"].unique()]
    rows += [ledger.entry(refs, f"{AXES[a][0]}.{a}_{st}.{g}", chk[(g, a, st)],
                          TOLERANCE[PLACEMENT_AXES[a][1]][st], data.note, **data.ledger_kw)
             for g, a in check[["gripper", "axis"]].drop_duplicates().itertuples(index=False)
             for st in STATS]
    rows += [ledger.entry(refs, f"S4.2.1.y_rms_repeat.{y.gripper}", chk[(y.gripper, "y", "rms")],
                          0.0005, _repeat_note(y), thesis_inputs=data.reconstructed)
             for y in yrep.itertuples(index=False)]
    return rows


def _axis_sentence(tests: pd.DataFrame, axis: str, candidate: str) -> str:
    t = tests[tests["axis"] == axis]
    testable = t[t["note"] == ""]
    if testable.empty:
        why = t["note"].iloc[0] if len(t) else "not testable: no other gripper"
        return f"- **{axis}** ({PLACEMENT_AXES[axis][1]}): {why}."
    parts = [f"{r.other} RMS {r.rms_other:.3g} (p = {r.p_permutation:.2g}, Holm {r.p_holm:.2g}"
             f"{', significant' if r.significant else ''})" for r in t.itertuples(index=False)
             if not r.note]
    untested = [f"{r.other} ({r.note})" for r in t.itertuples(index=False) if r.note]
    smaller = bool(testable["significant"].all()) and not untested
    largest = bool((testable["rms_candidate"] > testable["rms_other"]).all())
    head = (f"{candidate}'s errors are significantly smaller than every other gripper's"
            if smaller else f"{candidate}'s errors are not shown smaller than every other's"
            + ("; its RMS is the largest" if largest else ""))
    tail = f"; not testable: {', '.join(untested)}" if untested else ""
    return (f"- **{axis}** ({PLACEMENT_AXES[axis][1]}): {head} — {candidate} RMS "
            f"{testable['rms_candidate'].iloc[0]:.3g} vs {'; '.join(parts)}{tail}.")


def conclusion_markdown(tests: pd.DataFrame, passes: pd.DataFrame, guaranteed: pd.DataFrame,
                        candidate: str, data: TrialData, req: Requirement) -> str:
    """The conclusion of notebook 05, from this run's tables.

    Parameters
    ----------
    tests : :func:`gam.trials.stats.compare_grippers` of the data.
    passes : :func:`gam.trials.stats.pass_summary` of the data.
    guaranteed : :func:`guaranteed_failures` of the thesis' summaries.
    candidate : the gripper tested as the most accurate.
    data : where the data come from (the conclusion says it).
    req : the requirement of the pass counts.
    """
    lines = [f"**Is {candidate} the most accurate?** On `{data.path.name}` ({data.label}), "
             "one-sided permutation tests on squared errors, Holm-corrected:"]
    lines += [_axis_sentence(tests, a, candidate) for a in PLACEMENT_AXES]
    lines.append(f"\n**Requirement** (±{req.position_mm:g} mm, ±{req.rotation_deg:g}°) on these "
                 "data: " + "; ".join(f"{r.gripper} {r.n_pass} of {r.n} placements pass"
                                      for r in passes.itertuples(index=False)) + ".")
    position = guaranteed[guaranteed["axis"] != "theta"].groupby("gripper", sort=False)[
        "min_failures_any_consistent_data"].max()
    theta = guaranteed[guaranteed["axis"] == "theta"].set_index("gripper")
    forced = {g: int(v) for g, v in position.items() if v > 0}
    pos_text = ("none has to miss ±" f"{req.position_mm:g} mm on x or y" if not forced else
                "on x or y at least " + ", ".join(f"{v} ({g})" for g, v in forced.items()))
    lines.append("\n**The thesis' summaries** (whatever the raw data were): any data with the "
                 "reported ranges, medians and RMS miss ±"
                 f"{req.rotation_deg:g}° in at least " + ", ".join(
                     f"{int(theta.loc[g, 'min_failures_any_consistent_data'])} of "
                     f"{int(theta.loc[g, 'n'])} ({g})" for g in theta.index)
                 + f" placements; {pos_text}.")
    return "\n".join(lines)


def sensitivity(targets: pd.DataFrame, data: TrialData, n_reconstructions: int,
                candidate: str) -> pd.DataFrame:
    """How the candidate's tests depend on the reconstruction (:func:`gam.trials.reconstruct.
    reconstruction_sensitivity` over seeds 0 … n − 1) — for reconstructed data only: a lab's
    own CSV is one data set, and the table is empty (with its columns)."""
    seeds = range(n_reconstructions) if data.reconstructed else range(0)
    return reconstruction_sensitivity(targets, seeds, candidate)
