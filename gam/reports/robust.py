"""Robustness results for notebook 08: ε of the thesis' designs under an uncertainty model,
their sensitivities, the plate shear with the supports moved by the same sampled contacts, and
the sentences that state them (every number computed here, none typed in; §2.3.3 "Practical
implications", §2.3.4, §3.4).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..design.robust import RobustSpec
from ..design.space import DesignSpace, load_space
from ..facts import MM, THESIS_GRIPPERS
from ..gws import robust as rb
from ..gws.evaluate import SUBSPACES
from ..gws.quality import axes_key
from ..plate import robust as prb
from ..plate.analysis import MESH, finite_shear, study_meshes
from ..plate.fem import fem
from ..plate.grasps import plate_for_grasp
from ..uncertainty import Uncertainty
from . import design as rd

#: The subspace the sentences lead with: the full 6-D ε.
LEAD = "all"


def display_name(name: str) -> str:
    """A gripper name as prose writes it: the thesis' designs as the thesis does
    (``three_point`` → ``three-point``), any other exactly as given."""
    return name.replace("_", "-") if name in THESIS_GRIPPERS else name


def _quantity(unc: Uncertainty, cfg_clearance_mm: str) -> list[tuple[str, str]]:
    """(quantity, value) rows of what the model makes uncertain."""
    off = (f"uniform in a square of half-width = the grasp file's stopper clearance "
           f"({cfg_clearance_mm})" if unc.pocket_offset == "clearance"
           else f"uniform in a square of half-width {float(unc.pocket_offset) / MM:g} mm")
    mu = ("the grasp file's μ" if unc.mu_range is None else
          f"{unc.mu_distribution} on [{unc.mu_range[0]:g}, {unc.mu_range[1]:g}]"
          + (" (central 95 %)" if unc.mu_distribution == "lognormal" else ""))
    return [("contact position", f"{unc.position_distribution}, σ = {unc.position_sigma / MM:g} mm "
             "per in-plane axis, each contact independently"),
            ("contact tilt", f"Gaussian, σ = {math.degrees(unc.tilt_sigma):g}°, each contact"),
            ("friction μ", mu + ", one per sample"),
            ("chip offset in the pocket", off),
            ("chip rotation in the pocket", f"uniform in ±{math.degrees(unc.pocket_rotation):g}°")]


def assumptions_markdown(unc: Uncertainty, configs: dict) -> str:
    """The uncertainty model as a Markdown table, with the sources its file states."""
    clear = ", ".join(f"{display_name(n)} {c.stopper_clearance / MM:g} mm" for n, c in configs.items())
    rows = "\n".join(f"| {q} | {v} |" for q, v in _quantity(unc, clear))
    src = "\n".join(f"- **{t}**: {text}" for t, text in unc.sources)
    return (f"**Uncertainty model `{unc.name}`** ({unc.path}): {unc.source}\n\n"
            f"| uncertain quantity | model |\n|---|---|\n{rows}\n\nSources stated in the file:\n\n{src}")


def robust_table(configs: dict, unc: Uncertainty, n: int, seed: int = 0,
                 subspaces=SUBSPACES) -> pd.DataFrame:
    """One row per (grasp, subspace): nominal and robust ε (N), P(force closure), samples.

    Parameters
    ----------
    configs : {name: GraspConfig}
    unc : Uncertainty
    n, seed : samples per grasp and their seed (gam.gws.robust.robust_epsilon).
    subspaces : axes keys.

    Returns
    -------
    pandas.DataFrame
        Columns grasp, subspace, nominal_N, mean_N, median_N, p05_N, p05_ci_low_N,
        p05_ci_high_N, p_force_closure, samples, failed, rank_nominal, rank_p05 (1 = largest
        ε among the grasps in that subspace).
    """
    rows = []
    for name, cfg in configs.items():
        for s, r in rb.robust_epsilon(cfg, unc, n, seed, subspaces).items():
            rows.append(dict(grasp=name, subspace=s, nominal_N=r.nominal, mean_N=r.mean,
                             median_N=r.median, p05_N=r.p05, p05_ci_low_N=r.p05_ci[0],
                             p05_ci_high_N=r.p05_ci[1], p_force_closure=r.p_force_closure,
                             samples=r.samples, failed=r.failed))
    return rank_table(pd.DataFrame(rows, columns=_ROBUST_COLUMNS))


_ROBUST_COLUMNS = ["grasp", "subspace", "nominal_N", "mean_N", "median_N", "p05_N",
                   "p05_ci_low_N", "p05_ci_high_N", "p_force_closure", "samples", "failed"]
_SENSITIVITY_COLUMNS = ["grasp", "contact", "subspace", "x_mm", "y_mm", "d_eps_dx_N_per_mm",
                        "d_eps_dy_N_per_mm", "grad_N_per_mm"]


def rank_table(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` (rows of :func:`robust_table`, possibly of several calls) with rank_nominal and
    rank_p05 (1 = largest ε of its subspace) recomputed over all its grasps."""
    df = table.reset_index(drop=True).copy()
    by = df.groupby("subspace", sort=False)
    df["rank_nominal"] = by["nominal_N"].rank(ascending=False, method="min").astype(int)
    df["rank_p05"] = by["p05_N"].rank(ascending=False, method="min").astype(int)
    return df


def _order(df: pd.DataFrame, column: str) -> str:
    d = df.sort_values(column, ascending=False, kind="stable")
    return " > ".join(f"{display_name(g)} ({v:.4f} N)" for g, v in zip(d.grasp, d[column],
                                                                        strict=True))


def _resolved(d: pd.DataFrame, subspace: str) -> str:
    """Whether the robust order of a subspace's grasps is resolved: a clause naming the
    neighbours in it whose ε₀.₀₅ bootstrap intervals overlap (empty when none do)."""
    d = d.sort_values("p05_N", ascending=False, kind="stable")
    pairs = [f"{display_name(a)} and {display_name(b)}"
             for a, b, lo_a, hi_b in zip(d.grasp, d.grasp[1:], d.p05_ci_low_N, d.p05_ci_high_N[1:],
                                         strict=False) if lo_a <= hi_b]
    return (f" (in {subspace} the ε₀.₀₅ intervals of {', '.join(pairs)} overlap: that order is "
            "not resolved at this sample count)" if pairs else f" (in {subspace} the ε₀.₀₅ "
            "intervals do not overlap)")


def ranking_markdown(table: pd.DataFrame, lead: str = LEAD) -> str:
    """Whether the robust ranking (by ε₀.₀₅) differs from the nominal one, per subspace."""
    d = table[table.subspace == lead]
    same = [s for s, g in table.groupby("subspace", sort=False)
            if list(g.sort_values("nominal_N", ascending=False, kind="stable").grasp)
            == list(g.sort_values("p05_N", ascending=False, kind="stable").grasp)]
    differ = [s for s in table.subspace.unique() if s not in same]
    drop = ", ".join(f"{display_name(g)} {100 * (1 - p / n):.0f} %"
                     for g, n, p in zip(d.grasp, d.nominal_N, d.p05_N, strict=True))
    pfc = ", ".join(f"{display_name(g)} {p:.3f}" for g, p in zip(d.grasp, d.p_force_closure,
                                                                  strict=True))
    verdict = ("the robust ranking is the nominal one in every subspace" if not differ else
               f"the robust ranking differs from the nominal one in {', '.join(differ)}"
               + (f" and is the same in {', '.join(same)}" if same else "")
               + "".join(_resolved(table[table.subspace == s], s) for s in differ))
    failed = int(table.failed.sum())
    return (f"In 6-D ({lead}), nominal: {_order(d, 'nominal_N')}; robust ε₀.₀₅: "
            f"{_order(d, 'p05_N')}. Under this model ε₀.₀₅ lies below the nominal ε by {drop}; "
            f"P(force closure) is {pfc}. Over the subspaces, {verdict}. "
            f"{failed} of {int(table.samples.sum())} sampled hulls failed to certify.")


def sensitivity_table(configs: dict, subspaces=SUBSPACES) -> pd.DataFrame:
    """One row per (grasp, contact, subspace): the contact's position (mm) and ∂ε/∂x, ∂ε/∂y
    of the nominal ε (N/mm, gam.gws.robust.sensitivity), and the gradient's length."""
    rows = []
    for name, cfg in configs.items():
        for i, s in enumerate(rb.sensitivity(cfg, subspaces)):
            for k in subspaces:
                dx, dy = s.d_eps_dx[k] * MM, s.d_eps_dy[k] * MM
                rows.append(dict(grasp=name, contact=s.contact, subspace=k,
                                 x_mm=cfg.positions[i, 0] / MM, y_mm=cfg.positions[i, 1] / MM,
                                 d_eps_dx_N_per_mm=dx, d_eps_dy_N_per_mm=dy,
                                 grad_N_per_mm=math.hypot(dx, dy)))
    return pd.DataFrame(rows, columns=_SENSITIVITY_COLUMNS)


def sensitivity_markdown(sens: pd.DataFrame, unc: Uncertainty, lead: str = LEAD) -> str:
    """Which contact's position matters most per grasp, and what its σ costs to first order."""
    parts = []
    for g, d in sens[sens.subspace == lead].groupby("grasp", sort=False):
        top = d.loc[d.grad_N_per_mm.idxmax()]
        parts.append(f"{display_name(g)}: {top.contact} ({top.grad_N_per_mm:.4f} N/mm, "
                     f"{top.grad_N_per_mm * unc.position_sigma / MM:.2g} N per σ)")
    return (f"Largest |∇ε| of the nominal 6-D ε per grasp (central differences, "
            f"±{rb.FD_STEP / MM:g} mm; one σ = {unc.position_sigma / MM:g} mm of that contact "
            f"along the gradient, to first order): " + "; ".join(parts) + ".")


# --------------------------------------------------------------------------------------------
# the design search under uncertainty (gam design sweep --uncertainty)

#: How many of the best designs the top-list overlap compares.
TOP = 10


def design_search(space_file, unc: Uncertainty, n: int, samples: int, out, subspace: str,
                  seed: int = 0, sample_seed: int = 0,
                  workers: int = 0) -> tuple[DesignSpace, pd.DataFrame]:
    """A robust sweep of a design space scored on one subspace's ε (no plate shear: one
    objective, so each ranking has one best design).

    Parameters
    ----------
    space_file : path of the design space (data/design/README.md).
    unc : the uncertainty model. n : Sobol candidates. samples : sampled grippers per candidate
        (the same for every candidate, gam.design.robust). out : the Parquet file.
    subspace : axes of the ε (e.g. ``"FzTxTy"``). seed, sample_seed : of the candidates and of
        the samples. workers : 0 in this process, else a Dask LocalCluster.

    Returns
    -------
    (DesignSpace, DataFrame)
        The space as searched and its rows (``eps_KEY_N`` nominal, ``eps_KEY_p05_N`` robust,
        ``feasible`` with ε₀.₀₅, ``feasible_nominal`` with the nominal ε).
    """
    space = rd.variant(load_space(space_file), epsilon=(axes_key(subspace),), shear=False)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    rows = rd.run_sweep(space, n, out, seed=seed, workers=workers,
                        robust=RobustSpec(unc, samples, sample_seed))
    return space, rows


def _ranked(rows: pd.DataFrame, subspace: str) -> pd.DataFrame:
    """``rows`` with rank_nominal (among the nominally feasible, by ε) and rank_p05 (among the
    robustly feasible, by ε₀.₀₅), 1 = best, NaN where not feasible in that sense."""
    key = axes_key(subspace)
    nom, rob = f"eps_{key}_N", f"eps_{key}_p05_N"
    df = rows.copy()
    df["rank_nominal"] = df[nom].where(df["feasible_nominal"]).rank(ascending=False, method="min")
    df["rank_p05"] = df[rob].where(df["feasible"]).rank(ascending=False, method="min")
    return df


def best_designs(rows: pd.DataFrame, subspace: str) -> pd.DataFrame:
    """The best design by nominal ε and the best by ε₀.₀₅ (pick ``best nominal``, ``best
    robust``; one row ``best nominal and robust`` when they coincide), each with its ranks in
    both orders (:func:`_ranked`); empty picks are left out."""
    df = _ranked(rows, subspace)
    picks: dict[int, str] = {}
    for pick, col in (("best nominal", "rank_nominal"), ("best robust", "rank_p05")):
        if df[col].notna().any():
            # lowest index among ties: the sweep's own order decides, reproducibly
            i = int(df[df[col] == df[col].min()]["index"].min())
            picks[i] = f"{picks[i]} and robust" if i in picks else pick
    out = df[df["index"].isin(list(picks))].copy()
    out["pick"] = out["index"].map(picks)
    return out.sort_values("pick").reset_index(drop=True)


def _rank_text(r) -> str:
    return "infeasible" if not np.isfinite(r) else f"{int(r)}"


def _design_text(r, key: str) -> str:
    return (f"row {int(r['index'])}: {int(r['k'])} contacts, tilt {r['tilt_deg']:.1f}°, "
            f"clearance {r['clearance_mm']:.3f} mm; nominal ε_{key} = {r[f'eps_{key}_N']:.4f} N, "
            f"ε₀.₀₅ = {r[f'eps_{key}_p05_N']:.4f} N, P(force closure) = "
            f"{r[f'p_force_closure_{key}']:.3f}")


def search_ranking_markdown(rows: pd.DataFrame, subspace: str, best: pd.DataFrame,
                            samples: int, unc_name: str) -> str:
    """Whether scoring by ε₀.₀₅ changes which design a search picks and how it orders the
    rest: the two best designs, where each ranks in the other order, Spearman's ρ of the two
    orders over the designs feasible in both senses, and the overlap of their top lists."""
    key = axes_key(subspace)
    df = _ranked(rows, subspace)
    nf, rf = int(df["feasible_nominal"].sum()), int(df["feasible"].sum())
    head = (f"Of {len(df)} sampled designs, {nf} meet the space's constraints with the nominal "
            f"ε_{key} and {rf} with ε₀.₀₅ ({samples} sampled grippers each under `{unc_name}`, "
            f"the same samples for every design; {int(df['failed_samples'].sum())} sampled "
            "hulls failed to certify).")
    if not len(best):
        return head + " No design is feasible, so there is nothing to rank."
    lines = [head]
    for _, r in best.iterrows():
        lines.append(f"- **{r['pick']}** ({_design_text(r, key)}): rank "
                     f"{_rank_text(r['rank_nominal'])} by nominal ε, "
                     f"{_rank_text(r['rank_p05'])} by ε₀.₀₅.")
    both = df[df["feasible_nominal"] & df["feasible"]]
    if len(best) == 1:
        verdict = "The robust search picks the same design as the nominal one."
    else:
        verdict = "The robust search picks another design than the nominal one."
    if len(both) >= 3:
        rho = both[[f"eps_{key}_N", f"eps_{key}_p05_N"]].corr(method="spearman").iloc[0, 1]
        t = min(TOP, len(both))
        top_n = set(both.nsmallest(t, "rank_nominal", keep="first")["index"])
        top_r = set(both.nsmallest(t, "rank_p05", keep="first")["index"])
        verdict += (f" Over the {len(both)} designs feasible in both senses, Spearman's rank "
                    f"correlation of nominal ε and ε₀.₀₅ is {rho:.3f}, and {len(top_n & top_r)} "
                    f"of the {t} best by nominal ε are among the {t} best by ε₀.₀₅.")
    return "\n".join(lines) + "\n\n" + verdict


# ------------------------------------------------------------------ plate shear (§3.4)

def plate_samples(samples: int) -> int:
    """The plate step's sample count for a notebook run of ``samples`` ε samples: at most
    gam.plate.robust.DEFAULT_SAMPLES (a plate sample costs ~50 ms, an ε sample ~1 ms). Sobol's
    first n points do not depend on how many follow, so these are the first samples of the
    ε section's, the same contacts."""
    return min(int(samples), prb.DEFAULT_SAMPLES)


def _mesh_scatter(cfg) -> float:
    """|Q_far(mesh 2/3 MESH) / Q_far(MESH) − 1| of the nominal point-support plate, %: how much
    the reported shear itself moves between two meshes (a yardstick for a spread)."""
    plate = plate_for_grasp(cfg)
    coarse, fine = study_meshes(MESH)[1:]
    q = [finite_shear(fem(plate, m)) / plate.a for m in (coarse, fine)]
    return 100.0 * abs(q[0] / q[1] - 1.0)


def plate_robust_table(configs: dict, unc: Uncertainty, n: int, seed: int = 0) -> pd.DataFrame:
    """One row per grasp: Q_far / (q a) of its plate with the point supports moved by the
    sampled contacts (gam.plate.robust.robust_shear), high tail the bad one.

    Parameters
    ----------
    configs : {name: GraspConfig}
    unc : Uncertainty
    n, seed : samples and their seed (the contacts gam.gws.robust draws for that seed).

    Returns
    -------
    pandas.DataFrame
        Columns grasp, sampled, nominal_coef, mean_coef, median_coef, p05_coef, p95_coef,
        p95_ci_low_coef, p95_ci_high_coef, max_coef (all Q/(q a), dimensionless),
        spread_pct (100 (p95 − p05) / median), mesh_scatter_pct (the nominal's change between
        the meshes 2/3 MESH and MESH, NaN where nothing is sampled), samples, failed,
        near_singular, rank_nominal, rank_p95 (1 = least shear), note.
    """
    rows = []
    for name, cfg in configs.items():
        r = prb.robust_shear(cfg, unc, n, seed)
        rows.append(dict(grasp=name, sampled=r.sampled, nominal_coef=r.nominal,
                         mean_coef=r.mean, median_coef=r.median, p05_coef=r.p05,
                         p95_coef=r.p95, p95_ci_low_coef=r.p95_ci[0],
                         p95_ci_high_coef=r.p95_ci[1], max_coef=r.max,
                         spread_pct=100.0 * (r.p95 - r.p05) / r.median,
                         mesh_scatter_pct=_mesh_scatter(cfg) if r.sampled else math.nan,
                         samples=r.samples, failed=r.failed, near_singular=r.near_singular,
                         note=r.note))
    df = pd.DataFrame(rows)
    df["rank_nominal"] = df["nominal_coef"].rank(method="min").astype(int)
    df["rank_p95"] = df["p95_coef"].rank(method="min").astype(int)
    return df


def _shear_order(df: pd.DataFrame, column: str) -> str:
    d = df.sort_values(column, kind="stable")
    return " < ".join(f"{display_name(g)} ({v:.3f})" for g, v in zip(d.grasp, d[column],
                                                                      strict=True))


def _sampled_clause(r) -> str:
    clause = (f"{display_name(r.grasp)}: nominal {r.nominal_coef:.3f}, median "
              f"{r.median_coef:.3f}, Q₀.₉₅ {r.p95_coef:.3f} (95 % CI {r.p95_ci_low_coef:.3f}–"
              f"{r.p95_ci_high_coef:.3f}), max {r.max_coef:.3f}; the 5–95 % spread is "
              f"{r.spread_pct:.1f} % of the median, against a mesh scatter of "
              f"{r.mesh_scatter_pct:.1f} %")
    flags = []
    if not r.p05_coef <= r.nominal_coef <= r.p95_coef:
        side = "below the 5" if r.nominal_coef < r.p05_coef else "above the 95"
        flags.append(f"the nominal lies {side} % quantile: the moved layouts differ from it by "
                     "more than their own spread (the nominal's supports sit on refined mesh "
                     "nodes, the moved ones inside elements; compare the mesh scatter)")
    if r.failed:
        flags.append(f"{r.failed} of {r.samples} samples failed (supports on one line or a "
                     "contact off the chip) and are left out")
    if r.near_singular:
        flags.append(f"{r.near_singular} of {r.samples} were near-singular (a support carrying "
                     f"more than {prb.NEAR_SINGULAR_REACTION:g} times the load) and are kept")
    return clause + ("; " + "; ".join(flags) if flags else "")


def plate_robust_markdown(table: pd.DataFrame) -> str:
    """What moving the supports with the sampled contacts does to each grasp's plate shear,
    and whether the ranking by the bad tail (Q₀.₉₅, least is best) is the nominal one."""
    s = table[table.sampled]
    fixed = table[~table.sampled]
    n = int(s.samples.max()) if len(s) else 0
    parts = [f"Plate shear Q_far/(q a) with the point supports moved by the first {n} sampled "
             "contacts (high shear is the bad tail, so the robust value is the 95 % quantile "
             "Q₀.₉₅): " + "; ".join(_sampled_clause(r) for r in s.itertuples()) + "."
             if len(s) else "No grasp here stands on point supports at its contacts."]
    if len(fixed):
        parts.append(f"{', '.join(display_name(g) for g in fixed.grasp)}: the plate model's "
                     "supports are the chip's edges, which the contacts' errors do not move, so "
                     "its shear is the nominal one (no spread).")
    same = (list(table.sort_values("nominal_coef", kind="stable").grasp)
            == list(table.sort_values("p95_coef", kind="stable").grasp))
    parts.append(f"By Q₀.₉₅ the order is {_shear_order(table, 'p95_coef')}, "
                 + ("the nominal order." if same else
                    f"not the nominal {_shear_order(table, 'nominal_coef')}."))
    unresolved = s[s.spread_pct < s.mesh_scatter_pct]
    if len(unresolved):
        parts.append(f"For {', '.join(display_name(g) for g in unresolved.grasp)} the spread is "
                     "below the mesh scatter: at this mesh the tolerances' effect on the shear "
                     "is not resolved from the discretisation's.")
    return " ".join(parts)
