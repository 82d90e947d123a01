"""What notebooks 01 and 02 say, computed from the run: the designs they were given, whether the
inputs are the thesis', ledger rows and the sentences that state numbers or findings.

Every sentence here is built from the tables the notebook computed, so it follows the
parameters (``grasp_files``, ``mu``, ``n_rays``); text that only holds for the thesis' inputs
goes through :func:`thesis_only`.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from .. import ledger
from ..grasp import GraspConfig
from ..gws import recover
from ..gws.evaluate import LISTING_KEYS, listing_wrench_set
from ..gws.quality import hull_quality
from ..gws.recover import TABLE32_KEY, single_parameter_changes
from ..plotting import gws as gplt
from ..plotting import save_figure

#: Figure numbers (hulls, projections) of the thesis designs, Figs. 3.6–3.11.
THESIS_FIGURES = {"surface": (6, 7), "three_point": (8, 9), "four_point": (10, 11)}
#: 2-D projections of each thesis design's figures (the thesis' captions); others get DEFAULT_PANELS.
THESIS_PANELS = {"surface": (("FxFyFz", ("Fx", "Fz")), ("FzTyTz", ("Tz", "Fz")))}
#: Subspaces of the 3-D hull figures (Figs. 3.6/3.8/3.10).
HULL_SUBSPACES = ("FxFyFz", "FzTyTz")
DEFAULT_PANELS = (("FxFyFz", ("Fy", "Fz")), ("FzTyTz", ("Ty", "Fz")))


#: What the thesis' inputs give, in words: shown only on a run with those inputs
#: (:func:`thesis_only`), because every number in it is specific to them.
THESIS_TEXT = {
    'four_point': (
        "**Four-point:** in the listing's third subspace two admissible tilts reproduce the "
        'value, α ≈ −12.00° and α ≈ −16.73°; the value also appears in FxFyFz (α ≈ −77.9°) '
        'and TxTyTz (α ≈ −2.2°). The inversion is not unique. We keep α = −12° — the round '
        'number among the solutions, in the subspace Table 4.1 names — as the default in '
        '`data/grasps/four_point.toml`.'
    ),
    'surface': (
        '**Surface:** a surface grasp makes contact over a portion of a face (§3.2). Modelled '
        'as the L1 union of point contacts over a patch with normals perpendicular to the '
        'face (α = −90°), the listing *as printed* gives the Table 3.2 value: the printed '
        'listing is the surface grasp. Any square patch sampled at its four corners gives the '
        'same value, because torques are divided by R; sampling the patch more finely (grid '
        'or ring) lowers R relative to the lever arms and changes the value — a dependence on '
        'discretisation that a physical metric should not have. Tilts from −90° to about '
        '−87.8° reproduce the value too.'
    ),
    'three_point': (
        '**Three-point:** the layout is not published either. On the eight rim sites at the '
        "listing's 2.2 mm inset (corners and edge midpoints), every non-collinear layout — "
        'one per mirror-symmetry class — is scanned over the admissible tilts. Several '
        "(layout, tilt) pairs reproduce the value in the listing's third subspace (table "
        'above; other subspaces in `ch3_three_point_layouts.csv`), so the answer is not '
        'unique. We keep the layout with contacts on the two opposite edges x = ±2.2 mm — two '
        'at the corners of one edge, one mid opposite edge — because Table 3.3 models the '
        'three-point grasp as a plate clamped along x = ±a; its tilt root is α ≈ −62.52°, '
        'stored as −62.5°. Rotating that layout by 90° changes the answer (no solution), '
        "because the listing's third subspace contains Ty but not Tx."
    ),
    'table41': (
        '**Finding.** With *no* parameter change, the recovered four-point grasp gives Table '
        "4.1's value in the subspace whose rows really are Fz, Tx, Ty (the listing's own "
        'wrench set: centroid torques, α = −12°, 8 rays) — that value does not even depend on '
        "the number of rays. Table 3.2's value is the listing's third value, rows [Ty, Tz, "
        'Fz] under the label "FzTxTy". So the two tables most likely differ in which rows '
        'were taken for "FzTxTy", i.e. in the subspace index, not in the grasp. Other single '
        "changes that also give Table 4.1's value (less economical, see the table): ≥ 64 rays "
        "in the listing's third subspace (its circular-cone limit coincides with the Fz, Tx, "
        'Ty value), one of two other tilts at 8 rays, a slightly higher μ, or a scaled force '
        'bound. Neither the other two listing values, nor L∞, nor the centre-of-mass '
        "reference gives it. For the three-point grasp Table 4.1 repeats Table 3.2's number; "
        'with the recovered layout the rows Fz, Tx, Ty give a different value (see '
        '`ch3_corrected_vs_listing`, column `centroid_FzTxTy_N`), and none of the 2.2 mm-grid '
        "layouts gives Table 3.2's three-point value in both at once — Table 4.1's "
        'three-point value was presumably copied from Table 3.2.'
    ),
}


def targets(refs: pd.DataFrame, names, prefix: str = "T3.2") -> dict[str, float]:
    """Thesis values ``<prefix>.<name>`` (N) for the designs that have one."""
    return {n: float(refs.loc[f"{prefix}.{n}", "thesis_value"]) for n in names
            if f"{prefix}.{n}" in refs.index}


def _fmt_tilts(df: pd.DataFrame) -> str:
    return ", ".join(f"{t:.2f}°" for t in df["tilt_deg"])


def solutions_text(solutions: pd.DataFrame, mu: float) -> str:
    """One sentence per design on where the inversion found its Table 3.2 value."""
    if not len(solutions):
        return "No design of this run has a Table 3.2 value, so there is nothing to invert."
    out = []
    for name, g in solutions.groupby("grasp", sort=False):
        adm = g[g["admissible"].astype(bool)]
        third = adm[adm["subspace"] == TABLE32_KEY]
        other = adm[adm["subspace"] != TABLE32_KEY]
        s = (f"**{name}** (μ = {mu:g}): {len(third)} admissible tilt(s) reproduce "
             f"{g['target_N'].iloc[0]:g} N in the listing's third value"
             + (f" (α ≈ {_fmt_tilts(third)})" if len(third) else ""))
        s += "".join(f"; {len(o)} in {k} (α ≈ {_fmt_tilts(o)})"
                     for k, o in other.groupby("subspace", sort=True))
        out.append(s + ".")
    return "\n\n".join(out)


def tilt_choice_text(choice: pd.DataFrame, mu: float) -> str:
    """What tilt each design is evaluated with, and why (from gam.gws.recover.choose_tilts)."""
    say = {
        "no target": "has no Table 3.2 value; evaluated with its file's tilt {file:g}°",
        "file tilt reproduces": "its file's tilt {file:g}° reproduces Table 3.2 ({eps:.4f} N)",
        "recovered": "its file's tilt {file:g}° does not reproduce Table 3.2 at μ = {mu:g}; "
                     "evaluated with the recovered tilt {tilt:.2f}° ({eps:.4f} N)",
        "no solution": "no admissible tilt reproduces Table 3.2 at μ = {mu:g}; evaluated with its "
                       "file's tilt {file:g}° ({eps:.4f} N)",
    }
    return "\n".join(f"* **{r.grasp}**: " + say[r.choice].format(
        file=r.file_tilt_deg, tilt=r.tilt_deg, eps=r.epsilon_N, mu=mu)
        for r in choice.itertuples())


#: Ledger notes of the Table 3.2 rows: how each value was matched.
TABLE32_NOTES = {
    "surface": "Listing A.1 exactly as printed (four corner contacts, angle -90 deg: normals "
               "perpendicular to the face) gives it, nothing fitted; identified, not published: "
               "that the printed listing is the surface grasp and that Table 3.2 reports its "
               "third value",
    "three_point": "recovered layout (pair on edge x=+2.2 mm, one contact mid opposite edge) and "
                   "recovered tilt; neither is published and the inversion is not unique",
    "four_point": "the listing's corner contacts with the recovered tilt (not published; the "
                  "inversion also finds other tilts)",
}


#: Designs whose Table 3.2 value the printed listing gives as it stands: only identified.
IDENTIFIED = ("surface",)


def fitted_entry(refs: pd.DataFrame, ref_id: str, value: float, tolerance: float, note: str,
                 thesis: bool, matched: str = "fitted") -> dict:
    """A ledger row for a value matched by fitting unpublished parameters: ``matched``
    (``fitted``, or ``identified`` when nothing was fitted) within the tolerance,
    ``differs-explained`` outside it, ``other-inputs`` when ``thesis`` is False."""
    within = abs(value - float(refs.loc[ref_id, "thesis_value"])) <= tolerance
    return ledger.entry(refs, ref_id, value, tolerance, note=note,
                        status=matched if within else None, thesis_inputs=thesis)


def table32_rows(refs: pd.DataFrame, table32: pd.DataFrame, tolerance: float,
                 thesis: bool) -> list[dict]:
    """Ledger rows ``T3.2.<grasp>`` for the designs of ``table32`` that have one (see
    :func:`fitted_entry`: Table 3.2 is matched only with tilts and a layout recovered by
    inversion, except for the designs of :data:`IDENTIFIED`, which the listing as printed
    gives)."""
    col = f"listing_{TABLE32_KEY}_N"
    return [fitted_entry(refs, f"T3.2.{r.grasp}", getattr(r, col), tolerance,
                         f"{TABLE32_NOTES.get(r.grasp, 'recovered tilt')}; value in the "
                         f"listing's 'FzTxTy' (rows Ty,Tz,Fz) at tilt {r.tilt_deg:g} deg, "
                         f"mu {r.mu:g}, {r.n_rays} rays", thesis,
                         matched="identified" if r.grasp in IDENTIFIED else "fitted")
            for r in table32.itertuples() if f"T3.2.{r.grasp}" in refs.index]


#: §3.3.2's order of the designs, lowest ε first.
THESIS_ORDER = ("surface", "three_point", "four_point")


def _listing_values(table32: pd.DataFrame) -> pd.Series:
    return table32.set_index("grasp")[f"listing_{TABLE32_KEY}_N"]


def _settings(table32: pd.DataFrame) -> str:
    """The listing's settings of the run, for a note: "mu 0.3, 8 rays"."""
    mu = sorted(set(table32["mu"])) if "mu" in table32 else []
    rays = sorted(set(table32["n_rays"])) if "n_rays" in table32 else []
    return ", ".join([*(f"mu {m:g}" for m in mu), *(f"{int(n)} rays" for n in rays)])


def ranking_row(refs: pd.DataFrame, table32: pd.DataFrame, corrected: pd.DataFrame,
                thesis: bool, other: str = "com_all_N") -> list[dict]:
    """The ledger row ``S3.3.2.ranking`` (§3.3.2: surface < three-point < four-point): 1 when
    the listing's Table 3.2 values keep that order, with the corrected 6-D ε's order and its
    reversals in the note; none unless the run has all three designs."""
    a = _listing_values(table32)
    if not set(THESIS_ORDER) <= set(a.index):
        return []
    a = a[list(THESIS_ORDER)]
    b = corrected.set_index("grasp")[other][list(THESIS_ORDER)]
    holds = float(bool((a.diff().dropna() > 0).all()))
    rev = reversals(a, b)
    note = (f"the listing's values {' < '.join(f'{g} {a[g]:.4f} N' for g in ranking(a))} "
            "(matched to Table 3.2 only with recovered tilts and layout, so the order is theirs); "
            f"the corrected 6-D eps ranks {' < '.join(ranking(b))}"
            + ("".join(f"; it puts {y} below {x} ({b[y]:.4f} N < {b[x]:.4f} N)" for x, y in rev)
               if rev else ", the listing's order") + f" ({_settings(table32)})")
    within = holds == float(refs.loc["S3.3.2.ranking", "thesis_value"])
    return [ledger.entry(refs, "S3.3.2.ranking", holds, 0, note=note,
                         status="fitted" if within else None, thesis_inputs=thesis)]


def force_bound_row(refs: pd.DataFrame, cfgs: dict, table32: pd.DataFrame,
                    thesis: bool) -> list[dict]:
    """The ledger row ``S3.3.force_bound``: §3.3 bounds the sum of the contact forces by 1 N,
    the listing (and every computation that reproduces the thesis) by its ``F_norm``. The note
    gives Table 3.2 under the stated bound (ε scales linearly with the bound)."""
    bounds = sorted({c.force_bound for c in cfgs.values()})
    if len(bounds) != 1 or not any(f"T3.2.{n}" in refs.index for n in cfgs):
        return []
    used, stated = bounds[0], float(refs.loc["S3.3.force_bound", "thesis_value"])
    a = _listing_values(table32)
    note = (f"Listing A.1 (F_norm = {-used:g}) scales every ray force and the suction to "
            f"{used:g} N, so its L1 union bounds their sum by {used:g} N, not {stated:g} N; "
            f"every computation the thesis prints uses {used:g} N (Listing A.1, App. A.2). With "
            f"{stated:g} N every eps scales by {stated / used:.4g}, Table 3.2 at the recovered "
            "tilts becoming "
            + ", ".join(f"{g} {a[g] * stated / used:.4f} N" for g in a.index)
            + f" ({_settings(table32)}); Table 3.4 under each load: the T3.4.surface note")
    return [ledger.entry(refs, "S3.3.force_bound", used, 0.005, note=note, thesis_inputs=thesis)]


def conclusion_epsilon_row(refs: pd.DataFrame, table32: pd.DataFrame, tolerance: float,
                           thesis: bool, name: str = "four_point") -> list[dict]:
    """The ledger row ``S5.<name>.epsilon``: Chapter 5 quotes the four-point grasp's 'highest
    ε' of the GWS analysis; computed is that grasp's value in Chapter 3's ranking (Table 3.2's
    quantity), and the note says which table the quoted number is from."""
    a = _listing_values(table32)
    rid = f"S5.{name}.epsilon"
    if name not in a.index or rid not in refs.index:
        return []
    quoted = float(refs.loc[rid, "thesis_value"])
    where = {f"T3.2.{name}": "Table 3.2's", f"T4.1.{name}.epsilon": "Table 4.1's (the pull-test "
             f"comparison; in the recovered grasp the rows Fz,Tx,Ty, ledger T4.1.{name}.epsilon)"}
    sources = [w for i, w in where.items()
               if i in refs.index and abs(float(refs.loc[i, "thesis_value"]) - quoted) <= tolerance]
    note = (f"Chapter 3 ranks the designs by Table 3.2, where {name} has {a[name]:.4f} N (the "
            f"listing's 'FzTxTy', rows Ty,Tz,Fz); the quoted {quoted:g} N is "
            + (" and ".join(sources) + " value" if sources else "in neither table")
            + ("" if f"T3.2.{name}" in refs.index and where[f"T3.2.{name}"] in sources else
               ": the conclusion puts another table's number into Chapter 3's ranking")
            + (f"; {name} is the highest of Table 3.2 too" if a.idxmax() == name else "")
            + f" ({_settings(table32)})")
    return [ledger.entry(refs, rid, a[name], tolerance, note=note, thesis_inputs=thesis)]


def table41_note(changes: pd.DataFrame, cfg: GraspConfig) -> str:
    """Ledger note of ``T4.1.four_point.epsilon`` from gam.gws.recover.single_parameter_changes."""
    fine = changes[(changes["change"] == "rays") & changes["reproduces"]]
    tilt = changes[(changes["change"] == "tilt") & changes["reproduces"]]
    mu = changes[changes["change"] == "friction"]
    return (f"same four-point grasp (tilt {math.degrees(cfg.tilt):g} deg, {cfg.n_rays} rays, "
            f"mu {cfg.mu:g}, centroid torques) in the subspace that really holds rows Fz,Tx,Ty - "
            "Table 4.1's label taken at its word; Table 3.2's value is the listing's third value, "
            "rows Ty,Tz,Fz, printed 'FzTxTy'. Other single changes that also give it: "
            + (", ".join(f"{int(r.setting)} rays" for r in fine.itertuples()) or "no ray count")
            + "; tilt " + (" / ".join(f"{r.setting:.2f} deg" for r in tilt.itertuples()) or "none")
            + (f"; mu {mu['setting'].iloc[0]:.4f}" if len(mu) else ""))


#: Columns of :func:`table41_changes` (gam.gws.recover.single_parameter_changes).
CHANGE_COLUMNS = ["change", "parameter", "setting", "epsilon_N", "reproduces"]


def table41_changes(cfgs: dict, refs: pd.DataFrame, tol: float,
                    name: str = "four_point") -> pd.DataFrame:
    """gam.gws.recover.single_parameter_changes towards Table 4.1's value of ``name``; an empty
    table when the run has no such design."""
    if name not in cfgs:
        return pd.DataFrame(columns=CHANGE_COLUMNS)
    target = float(refs.loc[f"T4.1.{name}.epsilon", "thesis_value"])
    return single_parameter_changes(cfgs[name], target, tol=tol)


def table41_rows(refs: pd.DataFrame, changes: pd.DataFrame, cfgs: dict, tolerance: float,
                 thesis: bool, name: str = "four_point") -> list[dict]:
    """The ledger row ``T4.1.<name>.epsilon`` (none when the run has no such design): the
    listing's wrench set of the recovered grasp in the rows Fz, Tx, Ty (:func:`fitted_entry`)."""
    label = changes[changes["change"] == "subspace label"]
    return [fitted_entry(refs, f"T4.1.{name}.epsilon", float(v), tolerance,
                         table41_note(changes, cfgs[name]), thesis) for v in label["epsilon_N"]]


def ranking(values: pd.Series) -> list[str]:
    """Names ordered from the lowest to the highest value (ties keep their order)."""
    return list(values.sort_values(kind="stable").index)


def reversals(a: pd.Series, b: pd.Series) -> list[tuple[str, str]]:
    """Pairs (x, y) with a[x] < a[y] but b[x] > b[y]: the order of ``a`` that ``b`` reverses."""
    names = list(a.index)
    return [(x, y) for x in names for y in names if a[x] < a[y] and b[x] > b[y]]


def ranking_text(table: pd.DataFrame, reference: str = f"listing_{TABLE32_KEY}_N",
                 other: str = "com_all_N") -> str:
    """The designs ranked by the listing's Table 3.2 value and by the corrected 6-D ε, and every
    pair whose order the corrected ε reverses (from gam.gws.recover.corrected_vs_listing)."""
    t = table.set_index("grasp")
    a, b = t[reference], t[other]
    s = (f"Ranked by the listing's 'FzTxTy' value (Table 3.2's quantity), lowest first: "
         f"{' < '.join(ranking(a))}. Ranked by the corrected 6-D ε: {' < '.join(ranking(b))}.")
    rev = reversals(a, b)
    if not rev:
        return s + " The corrected 6-D ε keeps the listing's order."
    return s + " The corrected 6-D ε reverses the listing's order: " + "; ".join(
        f"{y} ranks below {x} ({b[y]:.4f} N < {b[x]:.4f} N, while the listing gives "
        f"{a[y]:.4f} N > {a[x]:.4f} N)" for x, y in rev) + "."


def save_hull_figures(cfgs: dict, results_dir) -> list[str]:
    """Figs. 3.6–3.11 for every design: the listing's hulls (3-D) and projections (2-D).

    Thesis designs keep their figure numbers (``ch3_fig3_<n>_<name>_hulls``); others are
    ``ch3_<name>_hulls`` and ``ch3_<name>_projections``. Returns the figure names.
    """
    names = []
    for name, cfg in cfgs.items():
        W = listing_wrench_set(cfg)
        panels = THESIS_PANELS.get(name, DEFAULT_PANELS)
        hulls = {s: hull_quality(W, s) for s in dict.fromkeys([*HULL_SUBSPACES, *(s for s, _ in panels)])}
        a, b = (f"ch3_fig3_{n}_{name}" for n in THESIS_FIGURES[name]) \
            if name in THESIS_FIGURES else (f"ch3_{name}", f"ch3_{name}")
        save_figure(gplt.grasp_hulls_figure({s: hulls[s] for s in HULL_SUBSPACES}, name),
                    results_dir, f"{a}_hulls")
        save_figure(gplt.grasp_projections_figure(hulls, name, panels), results_dir,
                    f"{b}_projections")
        names += [f"{a}_hulls", f"{b}_projections"]
    return names


def _space_doc(q, subspace: str, view: tuple[str, str] | None = None) -> dict:
    """One subspace of a hull JSON document (:func:`save_hull_data`); ``view``: the two axes
    of a 2-D projection the viewer starts looking along (the other axis points at it)."""
    doc = {
        "subspace": subspace, "axes": [subspace[i:i + 2] for i in range(0, len(subspace), 2)],
        "epsilon_N": float(q.epsilon), "dim": int(q.dim),
        "failure_direction": [round(float(v), 9) for v in q.failure_direction],
        "points": [[round(float(v), 9) for v in p] for p in q.points],
        "simplices": [[int(i) for i in t] for t in q.simplices],
    }
    if view is not None:
        doc["view"] = list(view)
    return doc


def _write_json(doc: dict, results_dir, stem: str) -> str:
    import json

    from ..io import atomic_path

    path = Path(results_dir) / "figures" / f"{stem}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return stem


def save_hull_data(cfgs: dict, results_dir) -> list[str]:
    """The 3-D hulls of Figs. 3.6–3.11 as data for an interactive view: one JSON file per
    design and figure, ``results_dir/figures/<figure name>.json``, beside the figure it
    redraws (the hulls of Figs. 3.6/3.8/3.10, and the projections of Figs. 3.7/3.9/3.11 as
    the same hulls seen along the axis each panel projects out, rotatable from there).

    Each holds, per subspace of the figure, the wrench points, qhull's triangulated facets (the
    very hull ε was computed on), the signed ε and the failure direction, in the subspace's
    axes (N; torques divided by the torque scale); a projection's subspaces also hold
    ``view``, the panel's two axes. Returns the names written.
    """
    from ..plotting import gripper_label

    names = []
    for name, cfg in cfgs.items():
        W = listing_wrench_set(cfg)
        panels = THESIS_PANELS.get(name, DEFAULT_PANELS)
        a, b = (f"ch3_fig3_{n}_{name}" for n in THESIS_FIGURES[name]) \
            if name in THESIS_FIGURES else (f"ch3_{name}", f"ch3_{name}")
        hulls = {s: hull_quality(W, s) for s in dict.fromkeys([*HULL_SUBSPACES, *(s for s, _ in panels)])}
        for stem, spaces in (
                (f"{a}_hulls", [_space_doc(hulls[s], s) for s in HULL_SUBSPACES]),
                (f"{b}_projections", [_space_doc(hulls[s], s, pair) for s, pair in panels])):
            doc = {"figure": stem, "grasp": name, "label": gripper_label(name),
                   "subspaces": spaces}
            names.append(_write_json(doc, results_dir, stem))
    return names


def contacts_markdown(contacts: pd.DataFrame) -> str:
    """One line per design of the run: its contacts and the zones they sit in (from
    :func:`gam.gws.contacts_table`)."""
    if contacts.empty:
        return "No contacts in this run."
    lines = []
    for name, g in contacts.groupby("grasp", sort=False):
        zones = g["zone"].value_counts(sort=False)
        side = int(g["side_face"].sum())
        lines.append(f"* **{name}** ({g['status'].iloc[0]}): {len(g)} contacts — "
                     + ", ".join(f"{k} {z}" for z, k in zones.items())
                     + (f"; {side} on a side face" if side else ""))
    return "**Designs of this run**\n\n" + "\n".join(lines)


#: Columns of :func:`gam.gws.recover.surface_candidates`.
SURFACE_CANDIDATE_COLUMNS = ["layout", "n_contacts", "R_mm",
                             *[f"{k}_N" for k in LISTING_KEYS]]


def surface_candidates(designs, **listing_kw) -> pd.DataFrame:
    """The face-contact candidates of the surface grasp's inversion
    (:func:`gam.gws.recover.surface_candidates`) when the run has a ``surface`` design; an
    empty table with the same columns otherwise."""
    if "surface" not in designs:
        return pd.DataFrame(columns=SURFACE_CANDIDATE_COLUMNS)
    return recover.surface_candidates(**listing_kw)


def inversion_text(name: str, designs, thesis: bool) -> str:
    """The paragraph beside the inversion table of the thesis design ``name``: the thesis'
    reading on the thesis' inputs, nothing for a run that has such a design on other inputs,
    and that the inversion is not run when the run has no such design."""
    if name not in designs:
        return f"No `{name}` design in this run: its Table 3.2 inversion is not run."
    return THESIS_TEXT[name] if thesis else ""


def status_table(rows: list[dict]) -> pd.DataFrame:
    """The ledger rows of a run as a short table (id, thesis, computed, status)."""
    return pd.DataFrame(rows, columns=["id", "thesis_value", "computed_value", "status"])
