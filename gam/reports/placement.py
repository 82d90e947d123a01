"""Chapter 4.2 in tables and sentences: the §4.2.1 Y-paragraph check and its repeated X
paragraph, the failures every data set with the reported summaries must have, the ledger rows,
and the conclusion of the run — the computations of notebook 05.

Sentences are built from the tables passed in: the conclusion describes the data the notebook
ran on, and the statements about the thesis' summaries are labelled as such.
"""

from __future__ import annotations

import math

import pandas as pd

from .. import ledger
from ..facts import PLACEMENT_REQUIREMENT, Requirement
from ..trials.provenance import TrialData
from ..trials.reconstruct import AXES, STATS, reconstruction_sensitivity, rms_bounds
from ..trials.stats import MAX_SPLITS, N_RESAMPLES, PLACEMENT_AXES, min_failures

#: Ledger tolerances: half the thesis' last printed digit (mm for x and y, deg for θ).
TOLERANCE = {"mm": {"n": 0, "min": 0.005, "max": 0.005, "median": 0.005, "rms": 0.0005},
             "deg": {"n": 0, "min": 0.05, "max": 0.05, "median": 0.05, "rms": 0.005}}


def thesis_rms(refs, grippers) -> dict:
    """{(gripper, axis): the thesis' RMS} for the thesis grippers among ``grippers``."""
    return {(g, a): refs.loc[i, "thesis_value"] for g in grippers for a, (sec, _) in AXES.items()
            for i in [f"{sec}.{a}_rms.{g}"] if i in refs.index}


def y_paragraphs(targets: pd.DataFrame, refs) -> pd.DataFrame:
    """Whether the Y paragraph's RMS values of §4.2.1 can be Y values given Figure 4.5's Y range
    and median (exact attainable interval, :func:`gam.trials.reconstruct.rms_bounds`)."""
    ref = refs["thesis_value"]
    yt = targets[targets["axis"] == "y"].set_index("gripper")
    return pd.DataFrame([{
        "gripper": g, "y_min_mm": yt.loc[g, "min"], "y_max_mm": yt.loc[g, "max"],
        "y_median_mm": yt.loc[g, "median"],
        "max_abs_y_mm": max(abs(yt.loc[g, "min"]), abs(yt.loc[g, "max"])),
        "rms_attainable_min_mm": b[0], "rms_attainable_max_mm": b[1],
        "y_paragraph_rms_mm": ref[f"S4.2.1.y_rms.{g}"],
        "y_paragraph_consistent": b[0] <= ref[f"S4.2.1.y_rms.{g}"] <= b[1],
    } for g in yt.index for b in [rms_bounds(yt.loc[g, "min"], yt.loc[g, "max"],
                                             yt.loc[g, "median"], int(yt.loc[g, "n"]))]])


def x_paragraph_repeat(refs) -> pd.DataFrame:
    """§4.2.1's last paragraph beside its X paragraph: the RMS values each prints per gripper
    (references ``S4.2.1.x_rms_repeat.<g>`` and ``S4.2.1.x_rms.<g>``) and whether they agree."""
    ref = refs["thesis_value"]
    grippers = [i.rsplit(".", 1)[1] for i in refs.index if i.startswith("S4.2.1.x_rms_repeat.")]
    return pd.DataFrame([{
        "gripper": g, "x_paragraph_rms_mm": ref[f"S4.2.1.x_rms.{g}"],
        "repeated_paragraph_rms_mm": ref[f"S4.2.1.x_rms_repeat.{g}"],
        "same": bool(ref[f"S4.2.1.x_rms.{g}"] == ref[f"S4.2.1.x_rms_repeat.{g}"]),
    } for g in grippers], columns=["gripper", "x_paragraph_rms_mm", "repeated_paragraph_rms_mm",
                                   "same"])


def x_paragraph_repeat_markdown(repeat: pd.DataFrame, thesis: bool = True) -> str:
    """The finding on §4.2.1's last paragraph, from :func:`x_paragraph_repeat`; with
    ``thesis`` False (a run on other data) the thesis' values are named by their table only."""
    if repeat.empty:
        return "No repeated paragraph among the references."
    values = (", ".join(f"{r.gripper} {r.repeated_paragraph_rms_mm:g} mm"
                        for r in repeat.itertuples(index=False))
              if thesis else "table `ch4_x_paragraph_repeat`")
    if not repeat["same"].all():
        return (f"§4.2.1's last paragraph prints {values}, which differ from its X paragraph's: "
                "it is not a copy.")
    return (f"**Finding: §4.2.1 prints its X paragraph twice.** Its last paragraph, after the Y "
            f"paragraph, repeats the X RMS values ({values}) and still speaks of the "
            "X-direction: it is a duplicated X paragraph, not a claim about Y, and the ledger "
            "scores no Y value for it.")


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


def placement_ledger_rows(check: pd.DataFrame, refs, data: TrialData) -> list[dict]:
    """Ledger rows of §4.2: N, range ends, median and RMS per gripper and axis from ``check``
    (:func:`gam.trials.reconstruct.placement_check`)."""
    chk = check.set_index(["gripper", "axis", "statistic"])["data"]
    rows = [ledger.entry(refs, f"S4.2.1.n.{g}", chk[(g, "x", "n")], 0, data.note, **data.ledger_kw)
            for g in check["gripper"].unique()]
    rows += [ledger.entry(refs, f"{AXES[a][0]}.{a}_{st}.{g}", chk[(g, a, st)],
                          TOLERANCE[PLACEMENT_AXES[a][1]][st], data.note, **data.ledger_kw)
             for g, a in check[["gripper", "axis"]].drop_duplicates().itertuples(index=False)
             for st in STATS]
    return rows


def requirement_row(guaranteed: pd.DataFrame, refs, req: Requirement,
                    gripper: str = "four_point") -> list[dict]:
    """The ledger row ``S4.4.<gripper>.placements_outside``: §4.4's "consistently achieved
    stable and precise positioning", read as no placement outside §3.1.2's requirement, against
    the fewest placements outside it that any data with the reported summaries must have (the
    largest count over the axes, :func:`guaranteed_failures`). Scored whatever the trial data;
    ``other-inputs`` when ``req`` is not §3.1.2's."""
    rid = f"S4.4.{gripper}.placements_outside"
    g = guaranteed[guaranteed["gripper"] == gripper]
    if g.empty or rid not in refs.index:
        return []
    per_axis = g.set_index("axis")
    worst = int(per_axis["min_failures_any_consistent_data"].max())
    unit = {ax: PLACEMENT_AXES[ax][1] for ax in per_axis.index}
    note = ("at least this many of the " + f"{int(per_axis['n'].iloc[0])} placements lie outside "
            f"±{req.position_mm:g} mm / ±{req.rotation_deg:g} deg in any data with the reported "
            "range, median and RMS: " + "; ".join(
                f"{ax} {int(r.min_failures_any_consistent_data)} (range {r.thesis_min:g} to "
                f"{r.thesis_max:g} {unit[ax]})" for ax, r in per_axis.iterrows())
            + "; 'consistently ... precise' is read as none outside §3.1.2's requirement")
    return [ledger.entry(refs, rid, worst, 0, note=note,
                         thesis_inputs=req == PLACEMENT_REQUIREMENT)]


def tests_table_name(candidate: str) -> str:
    """The name of the candidate's comparison table: ``ch4_<candidate>_tests`` (the thesis'
    candidate gives ``ch4_four_point_tests``)."""
    return f"ch4_{candidate}_tests"


def _sizes(place: pd.DataFrame) -> pd.Series:
    return place.groupby("gripper", sort=False).size()


def _count_range(n: pd.Series) -> str:
    lo, hi = int(n.min()), int(n.max())
    return f"{lo}" if lo == hi else f"{lo}–{hi}"


def interval_markdown(place: pd.DataFrame) -> str:
    """How far the bootstrap intervals of this run can be trusted, from its placements per
    gripper."""
    n = _sizes(place)
    if n.empty:
        return "No placements: no intervals."
    few = " — few values: these intervals are wide and somewhat optimistic" if n.max() < 30 else ""
    return (f"Bootstrap intervals from {_count_range(n)} placements per gripper"
            f" ({', '.join(f'{g} {k}' for g, k in n.items())}){few}.")


def tests_markdown(tests: pd.DataFrame, candidate: str) -> str:
    """What this run's comparisons are: the candidate, the trials per gripper, the statistic,
    how many splits each permutation test enumerates (C(n1 + n2, n1)) and how many tests the
    Holm correction covers — from :func:`gam.trials.stats.compare_grippers`."""
    if tests.empty:
        return f"`{candidate}` has no other gripper to be compared with: no test."
    n = {candidate: int(tests["n_candidate"].iloc[0])}
    n.update({r.other: int(r.n_other) for r in tests.itertuples(index=False)})
    testable = tests[tests["note"] == ""]
    pairs = testable[["n_candidate", "n_other"]].drop_duplicates()
    splits = []
    for a, b in pairs.itertuples(index=False):
        k = math.comb(int(a) + int(b), int(a))
        how = ("all enumerated (exact)" if k <= MAX_SPLITS
               else f"more than {MAX_SPLITS:,}: {N_RESAMPLES:,} seeded random splits")
        splits.append(f"C({int(a) + int(b)}, {int(a)}) = {k:,} splits, {how}")
    head = (f"**Is `{candidate}` more accurate?** Trials per gripper: "
            + ", ".join(f"{g} {k}" for g, k in n.items()) + ".")
    body = (f"Statistic RMS²_other − RMS²_{candidate}, `{candidate}` against each other gripper "
            "on each axis; " + ("; ".join(splits) if splits else "no comparison is testable")
            + f". Holm's correction covers the {len(testable)} testable test"
            + ("s" if len(testable) != 1 else "") + " together")
    untested = len(tests) - len(testable)
    tail = f"; {untested} not testable (see `note`)." if untested else "."
    return head + "\n\n" + body + tail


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
