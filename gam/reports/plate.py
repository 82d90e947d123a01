"""Table 3.4 in tables and sentences: every design's plate model (point supports at its
contacts, :func:`gam.plate.grasps.supports_for_grasp`) and, for the thesis' designs, Table 3.3's
and §3.4's readings beside it; the ranking, the ledger rows and the findings — the computations
of notebook 03.

Sentences are built from the tables passed in. Statements about the thesis' own numbers
(which reading reproduces a value, the load it implies, the element size at which a singular
maximum equals it) are made only for designs that have a Table 3.4 value, and ledger rows are
scored only when the run's inputs are the thesis' (``thesis_inputs``).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import ledger
from ..plate.analysis import SUMMARY_KEYS, mesh_size_for, shear_table
from ..errors import InputError
from ..plate.grasps import READINGS, THESIS_READINGS, plate_for_grasp, readings_of
from ..plate.fem import fem
from ..plate.model import STRENGTH_SILICON, Plate
from ..plate.series import levy
from ..plate.singular import refinement_study
from .designs import is_thesis_run, load_designs, thesis_files

#: The thesis' chip (§3.1.1, §3.4) and the load of its printed computations (App. A.2 and
#: Listing A.1 bound the contact forces by 0.75 N; §3.4–3.5 state no load): a run with other
#: values is not on these inputs.
THESIS_CHIP = {"a_mm": 5.0, "b_mm": 5.0, "t_mm": 0.5, "nu": 0.3, "total_force_N": 0.75}
#: Ledger tolerance, N/mm: the thesis gives three significant figures.
TOLERANCE = 1e-4


#: Relative difference below which two shear values are a tie (the same model, or mirror
#: images of one layout, differ by round-off only).
TIE = 1e-6


def _check_chip(cfg, plate_kw) -> None:
    """The notebook's chip must be the grasp file's: the contacts are placed on it."""
    mine = (cfg.chip.size_x, cfg.chip.size_y, cfg.chip.thickness)
    given = tuple(plate_kw.get(k, v) for k, v in zip("abt", mine, strict=True))
    if not np.allclose(mine, given, rtol=1e-9, atol=0):
        raise InputError(f"grasp {cfg.name!r} is on a {' × '.join(f'{v * 1e3:g}' for v in mine)} "
                         f"mm chip, the run's chip is {' × '.join(f'{v * 1e3:g}' for v in given)} "
                         "mm: set a_mm, b_mm, t_mm to the grasp file's [chip]",
                         field="chip", file=cfg.path)


def grasp_plates(grasp_files, data_dir, reading: str, **plate_kw) -> dict:
    """{design name: Plate} of the designs for which ``reading`` exists
    (:func:`gam.plate.grasps.readings_of`), in display order; ``points`` covers every design,
    and a design whose supports cannot be derived is an InputError naming the reason."""
    out = {}
    for n, cfg in load_designs(grasp_files, data_dir).items():
        _check_chip(cfg, plate_kw)
        if reading in readings_of(cfg):
            out[n] = plate_for_grasp(cfg, reading, **plate_kw)
    return out


def _is_thesis_chip(chip: dict) -> bool:
    """Whether ``chip`` (a_mm, b_mm, t_mm, nu, total_force_N) is :data:`THESIS_CHIP`."""
    return all(float(chip[k]) == v for k, v in THESIS_CHIP.items())


def is_thesis_plate_run(grasp_files, data_dir, **chip) -> bool:
    """True when the grasp files are the thesis' three and ``chip`` (a_mm, b_mm, t_mm, nu,
    total_force_N) is :data:`THESIS_CHIP`."""
    return is_thesis_run(grasp_files, data_dir) and _is_thesis_chip(chip)


def shear_tables(grasp_files, data_dir, meshes, **plate_kw):
    """Table 3.4 under every reading that exists for each design: (one DataFrame,
    {reading: {design: RefinementStudy}})."""
    out = {r: shear_table(grasp_plates(grasp_files, data_dir, r, **plate_kw), r, meshes)
           for r in READINGS}
    return pd.concat([out[r][0] for r in READINGS], ignore_index=True), {r: out[r][1] for r in out}


def series_vs_fem(plate: Plate, mesh: int = 16) -> pd.DataFrame:
    """The solver checked on a plate both methods solve (§3.4; notebook 03): the Lévy series'
    and the finite elements' dimensionless maxima of ``plate`` (a Lévy plate, e.g. SSSS).

    Each solution is computed once for all its maxima.

    Parameters
    ----------
    plate : Plate
        The problem (SI); :func:`gam.plate.series.levy` must apply to it.
    mesh : int
        Finite-element mesh density.

    Returns
    -------
    pandas.DataFrame
        One row per :data:`gam.plate.analysis.SUMMARY_KEYS`: quantity, series_coef, fem_coef
        (coefficients w D/(q a⁴), M/(q a²), Q/(q a), R/(q a²), dimensionless) and
        relative_difference (fem / series − 1).
    """
    series, fe = levy(plate).summary(), fem(plate, mesh=mesh).summary()
    check = pd.DataFrame({"quantity": list(SUMMARY_KEYS),
                          "series_coef": [series[k] for k in SUMMARY_KEYS],
                          "fem_coef": [fe[k] for k in SUMMARY_KEYS]})
    check["relative_difference"] = check["fem_coef"] / check["series_coef"] - 1
    return check


def refinement_studies(plates: dict, meshes) -> dict:
    """{design: RefinementStudy} on the refinement sequence ``meshes``."""
    return {n: refinement_study(p, meshes=meshes) for n, p in plates.items()}


def figure_studies(tables: dict, reading: str, thesis: dict, thesis_reading: str) -> dict:
    """The refinement studies to draw: every design under ``reading`` (labelled
    "design (reading)"), and the designs with a thesis value under ``thesis_reading``
    (labelled by name, so thesis values and crossings attach to them)."""
    out = {f"{n} ({reading})": st for n, st in tables[reading].items()}
    out.update({n: st for n, st in tables.get(thesis_reading, {}).items() if n in thesis})
    return out


def refinement_long_table(studies: dict) -> pd.DataFrame:
    """The refinement studies as one long table (design, edges, mesh, h_min_mm, quantity, ...)."""
    return pd.concat([st.table().assign(grasp=g, edges=st.plate.edges)
                      for g, st in studies.items()], ignore_index=True)


def thesis_values(refs, names, grasp_files, data_dir, **chip) -> dict:
    """{design: Table 3.4 value, N/mm} for the designs of ``names`` that the run can be held
    to it: the thesis' own grasp file (``data_dir/grasps/<name>.toml``) on the thesis' chip,
    ν and load (:data:`THESIS_CHIP`; ``chip`` as for :func:`is_thesis_plate_run`). Empty on
    any other chip, ν or load: the printed values are shear forces of those inputs only."""
    if not _is_thesis_chip(chip):
        return {}
    own = thesis_files(grasp_files, data_dir)
    return {n: v for n, v in _table_values(refs, names).items() if n in own}


def _table_values(refs, names) -> dict:
    """{design: Table 3.4 value, N/mm} for the designs of ``names`` that have one (the ledger's
    labelled references, scored only on the thesis' inputs)."""
    return {n: float(refs.loc[f"T3.4.{n}", "thesis_value"]) for n in names
            if f"T3.4.{n}" in refs.index}


def compare_with_thesis(t34: pd.DataFrame, thesis: dict, qa_N_per_mm: float) -> pd.DataFrame:
    """Table 3.4's coefficients beside the thesis values divided by q·a."""
    cmp = t34[["grasp", "reading", "edges", "singular", "Q_max_coef", "Q_edge_mid_coef",
               "Q_far_coef"]].copy()
    cmp["thesis_N_per_mm"] = cmp["grasp"].map(thesis)
    cmp["thesis_coef_at_qa"] = cmp["thesis_N_per_mm"] / qa_N_per_mm
    return cmp


def ranking(t34: pd.DataFrame, reading: str) -> pd.DataFrame:
    """The designs ranked by their largest finite shear force (lowest first): Q_max where it is
    finite, else the maximum at distance ≥ t from the singular points."""
    r = t34[t34["reading"] == reading].copy()
    r["ranking_shear_N_per_mm"] = r["Q_max_N_per_mm"].fillna(r["Q_far_N_per_mm"])
    if r.empty:
        return r.assign(rank=[])
    r["ranked_by"] = np.where(r["singular"], "max at >= t from corners and supports", "Q_max")
    r = r.sort_values("ranking_shear_N_per_mm", kind="stable").reset_index(drop=True)
    v = r["ranking_shear_N_per_mm"].to_numpy(float)
    # designs whose values differ by round-off share a rank
    r["rank"] = [1 + int(np.sum(v < x * (1 - TIE))) for x in v]
    return r[["rank", "grasp", "reading", "edges", "point_supports", "supports", "singular",
              "ranking_shear_N_per_mm", "ranked_by", "Q_edge_mid_N_per_mm", "tau_far_kPa"]]


def mesh_size_reaching(study, target_coef: float) -> float:
    """Element size (m) at which the growing max|Qx| of ``study`` reaches ``target_coef`` (Q/(q a)),
    NaN when the target is below the coarsest mesh's maximum (no refinement reaches it)."""
    first = study.global_max["Qx"][0] / study.plate.scale("Qx")
    return mesh_size_for(study, target_coef, "Qx") if target_coef >= first else float("nan")


def _edge_match(row, thesis_value: float) -> str:
    rel = abs(row.Q_edge_mid_N_per_mm / thesis_value - 1)
    return (f"; the thesis value matches the edge-midpoint shear to {rel * 100:.1f} %"
            if rel < 0.01 else "")


def growth_text(study) -> str:
    """How the maxima of Qx and Qy grow: fitted rates with their spread, or "not converged"."""
    parts = []
    for c in ("Qx", "Qy"):
        if c not in study.singular:
            parts.append(f"{c} converges")
        elif study.rate_converged[c]:
            parts.append(f"{c} grows as h^-{study.rates[c]:.2f} ± {study.rate_spread[c]:.2f}")
        else:
            parts.append(f"{c} grows, rate not converged")
    return ", ".join(parts)


def _value_and_note(row, study, thesis_value: float, qa_N_per_mm: float) -> tuple[float, str]:
    """The computed value entered for a design and the note saying what it is."""
    if not row.singular:
        return row.Q_max_N_per_mm, (
            f"edges {row.edges}: Q_max = {row.Q_max_coef:.4f} q a at q·a = {qa_N_per_mm:.3g} N/mm "
            "(finite; no singular point)")
    h = mesh_size_reaching(study, thesis_value / qa_N_per_mm)
    where = (f"; the thesis value is the mesh-dependent max|Qx| at an element size of about "
             f"{h * 1e3:.2f} mm" if np.isfinite(h) else _edge_match(row, thesis_value))
    return row.Q_edge_mid_N_per_mm, (
        f"edges {row.edges}, {row.point_supports} point support(s): max|Q| is singular "
        f"({growth_text(study)}){where}. "
        f"Computed value = edge-midpoint shear {row.Q_edge_mid_coef:.4f} q a; max at >= "
        f"{study.radius * 1e3:g} mm from the corners and supports = {row.Q_far_N_per_mm:.4f} N/mm")


def _other_reading(t34: pd.DataFrame, grasp: str, reading: str) -> str:
    """What the other reading of Table 3.3 gives ``grasp``: its maximum, or its edge-midpoint
    shear when that maximum is singular."""
    other = t34[t34["reading"].isin(THESIS_READINGS) & (t34["reading"] != reading)
                & (t34["grasp"] == grasp)]
    if other.empty:
        return ""
    o = other.iloc[0]
    what = (f"a singular maximum (edge-midpoint shear {o['Q_edge_mid_N_per_mm']:.4f} N/mm)"
            if o["singular"] else f"Q_max = {o['Q_max_N_per_mm']:.4f} N/mm")
    return f" the {o['reading']} reading of Table 3.3 (edges {o['edges']}) gives {what}"


def _load_note(row, thesis_value: float, total_force_N: float, refs) -> str:
    """Why a finite Table 3.4 value is ``fitted``: §3.4–3.5 state no load, so the run's load is
    the one the value checks, and what the load the thesis does state (§3.3's bound) gives."""
    per_newton = row.Q_max_N_per_mm / total_force_N
    note = (f"; fitted: §3.4-3.5 state no load, and the total force {total_force_N:g} N (App. "
            f"A.2's bound, Listing A.1's F_norm) was taken because this value checks it (it "
            f"implies {thesis_value / per_newton:.4f} N); rejected readings:")
    if "S3.3.force_bound" in refs.index:
        bound = float(refs.loc["S3.3.force_bound", "thesis_value"])
        note += f" §3.3's {bound:g} N bound gives {bound * per_newton:.4f} N/mm;"
    return note


def ledger_rows(t34: pd.DataFrame, studies: dict, refs, reading: str, qa_N_per_mm: float,
                thesis_inputs: bool, total_force_N: float) -> list[dict]:
    """Ledger rows T3.4.<design> under ``reading`` (designs with a thesis value only).

    A finite maximum that matches is ``fitted``: the thesis states no load for Table 3.4, and
    the run's load (``total_force_N``) is the one the value checks. Its note names the load the
    value implies, §3.3's stated bound and what the other reading of Table 3.3 gives.
    """
    thesis = _table_values(refs, studies)
    rows = t34[(t34["reading"] == reading) & t34["grasp"].isin(list(thesis))]
    out = []
    for r in rows.itertuples(index=False):
        value, note = _value_and_note(r, studies[r.grasp], thesis[r.grasp], qa_N_per_mm)
        fitted = not r.singular and abs(value - thesis[r.grasp]) <= TOLERANCE
        if fitted:
            note += (_load_note(r, thesis[r.grasp], total_force_N, refs)
                     + _other_reading(t34, r.grasp, reading))
        out.append(ledger.entry(refs, f"T3.4.{r.grasp}", value, TOLERANCE,
                                note=f"{reading} reading: {note}",
                                status="fitted" if fitted else None,
                                thesis_inputs=thesis_inputs))
    return out


#: "In the range of kPa" (§3.4), read as: from 1 kPa to below 1 MPa.
KPA_RANGE = (1.0, 1000.0)


def stress_row(t34: pd.DataFrame, refs, reading: str, total_force_N: float,
               thesis_inputs: bool) -> list[dict]:
    """The ledger row ``S3.4.stress_kPa`` (only on a run with every design of Table 3.4): 1 when
    every finite shear stress τ = 3Q/(2t) of those designs lies in :data:`KPA_RANGE`, under the
    load §3.3 states (its bound on the contact forces, τ scaling with the load) and under the
    run's load.

    The singular maxima have no finite stress, which the note says; silicon's strength
    (:data:`gam.plate.STRENGTH_SILICON`) is compared with the largest finite τ.
    """
    rid = "S3.4.stress_kPa"
    table = [i.removeprefix("T3.4.") for i in refs.index if i.startswith("T3.4.")]
    r = t34[(t34["reading"] == reading) & t34["grasp"].isin(table)]
    if rid not in refs.index or set(r["grasp"]) != set(table):   # the claim is about all three
        return []
    tau = np.concatenate([r["tau_edge_mid_kPa"].to_numpy(), r["tau_far_kPa"].to_numpy()])
    stated = (float(refs.loc["S3.3.force_bound", "thesis_value"])
              if "S3.3.force_bound" in refs.index else total_force_N)
    loads = dict.fromkeys([stated, total_force_N])
    lo, hi = KPA_RANGE
    spans = {f: (tau.min() * f / total_force_N, tau.max() * f / total_force_N) for f in loads}
    holds = float(all(lo <= a and b < hi for a, b in spans.values()))
    singular = ", ".join(r.loc[r["singular"], "grasp"])
    note = ("finite tau = 3Q/(2t) (edge-midpoint shear, max at >= t from singular points): "
            + "; ".join(f"{a:.0f}-{b:.0f} kPa at {f:g} N" for f, (a, b) in spans.items())
            + f" (the {stated:g} N of §3.3's bound, the run's {total_force_N:g} N); silicon's "
            f"strength {STRENGTH_SILICON * 1e-9:g} GPa is "
            f"{STRENGTH_SILICON * 1e-3 / max(b for _, b in spans.values()):.3g} times the largest"
            + (f"; the maxima of {singular} are singular (unbounded in Kirchhoff theory), so "
               "'even with concentration factors considered' has no finite value in this model"
               if singular else ""))
    return [ledger.entry(refs, rid, holds, 0, note=note, thesis_inputs=thesis_inputs)]


def ranking_sentence(t34: pd.DataFrame, reading: str) -> str:
    """The ranking as one sentence: ``<`` between different values, ``=`` between ties."""
    rank = ranking(t34, reading)
    if rank.empty:
        return f"**Ranking ({reading} reading):** no design has this reading."
    text = ""
    for i, r in enumerate(rank.itertuples(index=False)):
        if i:
            text += " = " if r.rank == rank["rank"].iloc[i - 1] else " < "
        text += (f"{r.grasp} {r.ranking_shear_N_per_mm:.4f} N/mm"
                 + (" (singular; max at ≥ t)" if r.singular else ""))
    return f"**Ranking ({reading} reading), lowest largest finite shear first:** {text}."


def findings_markdown(t34: pd.DataFrame, studies: dict, thesis: dict, reading: str,
                      qa_N_per_mm: float, a_mm: float, thesis_reading: str = "text") -> str:
    """Markdown findings of the run: the ranking under ``reading``, each thesis value against
    what reproduces it under ``thesis_reading`` (and the load it implies), the finite
    substitutes of singular maxima, and the stresses."""
    lines = [ranking_sentence(t34, reading)]
    by = t34.set_index(["reading", "grasp"])
    for g, v in thesis.items():
        row = by.loc[(thesis_reading, g)]
        if not row["singular"]:
            implied = v / row["Q_max_coef"]
            lines.append(f"- **{g}** ({thesis_reading} reading, {row['edges']}): Q_max = "
                         f"{row['Q_max_coef']:.4f} q a = {row['Q_max_N_per_mm']:.4f} N/mm against "
                         f"the thesis' {v:g}; the thesis value implies q·a = {implied:.4f} N/mm, "
                         f"a total force of {implied * a_mm:.3f} N on the {a_mm:g} mm side.")
            continue
        h = mesh_size_reaching(studies[g], v / qa_N_per_mm)
        rel = abs(row["Q_edge_mid_N_per_mm"] / v - 1) * 100
        what = (f"{v:g} N/mm is a property of a mesh (max|Qx| reaches it on elements of h ≈ "
                f"{h * 1e3:.2f} mm)" if np.isfinite(h) else
                f"no mesh maximum equals {v:g} N/mm (every one is larger); the edge-midpoint "
                f"shear differs from it by {rel:.1f} %")
        lines.append(f"- **{g}** ({thesis_reading} reading, {row['edges']}): Q is singular "
                     f"({growth_text(studies[g])}), so {what}; finite values: "
                     f"{row['Q_edge_mid_N_per_mm']:.4f} N/mm at the edge midpoints, "
                     f"{row['Q_far_N_per_mm']:.4f} N/mm at ≥ {row['far_radius_mm']:g} mm from the "
                     "corners and supports.")
    stress = t34[t34["reading"] == reading]
    lines.append(f"- **Stresses ({reading} reading):** finite τ = 3Q/(2t) between "
                 f"{stress['tau_edge_mid_kPa'].min():.0f} and {stress['tau_far_kPa'].max():.0f} kPa.")
    return "\n".join(lines)


def thesis_crossings(studies: dict, thesis: dict, qa_N_per_mm: float) -> dict:
    """Mesh size h_min (m) at which each growing (singular) maximum reaches its thesis value.

    Parameters
    ----------
    studies : dict of str to RefinementStudy
    thesis : dict of str to float
        Table 3.4 values, N/mm, by design name.
    qa_N_per_mm : float
        The load scale q a, N/mm, that turns a thesis value into a coefficient.

    Returns
    -------
    dict of (str, str) to float
        ``{(design, "Qx" | "Qy"): h}``, for the maxima that grow under refinement (rate ≥ 0.1).
    """
    out = {}
    for name, st in studies.items():
        if name not in thesis:
            continue
        for comp in ("Qx", "Qy"):
            if comp in st.singular:          # a converged maximum reaches no value by meshing
                out[(name, comp)] = mesh_size_for(st, thesis[name] / qa_N_per_mm, comp)
    return out
