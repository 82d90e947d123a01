"""Design-space results for notebook 07: the thesis designs on the front, fronts of variants,
and the sentences that state them (every number computed here, none typed in)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..design.candidates import Candidates
from ..design.objectives import evaluate_batch, objectives_matrix, placement_base
from ..design.pareto import pareto_mask
from ..design.search import dask_client, sweep
from ..design.space import DesignSpace
from ..facts import MM, THESIS_GRIPPERS
from ..grasp import load_grasp
from ..plate import plate_maxima
from ..plate.grasps import is_face_grasp, plate_for_grasp


def variant(space: DesignSpace, **changes) -> DesignSpace:
    """A copy of ``space`` with fields changed (e.g. ``mu=(0.5, 0.5)``, ``count=(4, 4)``)."""
    return dataclasses.replace(space, **changes)


def run_sweep(space: DesignSpace, n: int, out, seed: int = 0, workers: int = 0,
              scheduler: str | None = None, robust=None) -> pd.DataFrame:
    """Sweep ``n`` candidates (in this process for ``workers = 0`` and no scheduler, else on
    Dask) into Parquet ``out``; returns the rows. ``robust``: a
    :class:`gam.design.robust.RobustSpec` (ε₀.₀₅ objectives)."""
    if workers or scheduler:
        with dask_client(workers or None, scheduler) as client:
            sweep(space, n, out, seed=seed, client=client, robust=robust)
    else:
        sweep(space, n, out, seed=seed, client=None, robust=robust)
    return pd.read_parquet(out)


#: How a variant's front is labelled, by the design-space field it varies.
VARIANT_LABELS = {"mu": "μ = {:g}", "count": "{} contacts"}


def variant_fronts(space: DesignSpace, field: str, values, n: int, out_dir, eps: str, *,
                   seed: int = 0, workers: int = 0, scheduler: str | None = None) -> dict:
    """The (max ε, min shear) front of ``space`` with ``field`` fixed at each of ``values``.

    Parameters
    ----------
    space : DesignSpace
    field : str
        ``"mu"`` (friction coefficient) or ``"count"`` (number of contacts).
    values : iterable
        The fixed values; each becomes the range ``(v, v)`` of ``field``.
    n : int
        Candidates per sweep.
    out_dir : str or Path
        Where each sweep's Parquet file goes (``<field>_<value>.parquet``).
    eps : str
        The ε column of the front.
    seed, workers, scheduler
        As :func:`run_sweep`.

    Returns
    -------
    dict of str to DataFrame
        {label: front}, labelled by :data:`VARIANT_LABELS`.
    """
    fronts = {}
    for v in values:
        rows = run_sweep(variant(space, **{field: (v, v)}), n, Path(out_dir) / f"{field}_{v:g}.parquet",
                         seed=seed, workers=workers, scheduler=scheduler or None)
        fronts[VARIANT_LABELS[field].format(v)] = front_2d(rows, eps)
    return fronts


def front(space: DesignSpace, rows: pd.DataFrame) -> pd.DataFrame:
    """The feasible non-dominated rows (all objectives of the space), sorted by shear."""
    feas = rows[rows["feasible"]]
    cols = {c: feas[c].to_numpy() for c in feas.columns}
    keep = pareto_mask(objectives_matrix(space, cols)) if len(feas) else np.zeros(0, bool)
    out = feas[keep]
    return out.sort_values("shear_coef" if space.shear else out.columns[0]).reset_index(drop=True)


def front_2d(rows: pd.DataFrame, eps: str, shear: str = "shear_coef") -> pd.DataFrame:
    """Feasible rows not dominated in (max ε, min shear) only, sorted by shear."""
    feas = rows[rows["feasible"]]
    keep = pareto_mask(np.c_[-feas[eps].to_numpy(), feas[shear].to_numpy()])
    return feas[keep].sort_values(shear).reset_index(drop=True)


def nearest_sites(space: DesignSpace, positions) -> tuple[np.ndarray, float]:
    """Site indices nearest to contact positions (k, 3) m, and the largest distance (m)."""
    s = space.sites()
    d = np.hypot(s[None, :, 0] - positions[:, None, 0], s[None, :, 1] - positions[:, None, 1])
    idx = d.argmin(axis=1)
    return idx, float(d.min(axis=1).max())


def face_grasp_shear(cfg) -> float:
    """Q/(q a) of a face grasp (contact normals along −z: the thesis' surface grasp) under its
    plate model, :func:`gam.plate.supports_for_grasp` — the value ``gam plate --grasp`` and
    notebook 03 give it, not that of point supports at the few contacts that model its face."""
    return float(plate_maxima(plate_for_grasp(cfg, "points", q=1.0))["Q_far"])


def thesis_designs(space: DesignSpace, grasp_dir, surrogate=None) -> pd.DataFrame:
    """The thesis grippers (data/grasps) evaluated with the space's objectives: their own
    contacts (on the nearest sites), tilt, μ and stopper clearance; a face grasp's shear from
    its own plate model (:func:`face_grasp_shear`)."""
    rows = []
    for name in THESIS_GRIPPERS:
        cfg = load_grasp(Path(grasp_dir) / f"{name}.toml")
        idx, off = nearest_sites(space, cfg.positions)
        order = np.argsort(idx)
        k = len(idx)
        sites = np.full((1, max(space.k_max, k)), -1, dtype=np.int64)
        sites[0, :k] = idx[order]
        pos = np.full((1, sites.shape[1], 3), np.nan)
        pos[0, :k, :2] = space.sites()[idx[order]]
        pos[0, :k, 2] = space.height
        cand = Candidates(k=np.array([k]), sites=sites, positions=pos, tilt=np.array([cfg.tilt]),
                          mu=np.array([cfg.mu]), clearance=np.array([cfg.stopper_clearance]),
                          index=np.array([-1]))
        sp = variant(space, count=(space.count[0], max(space.k_max, k)))
        cols = evaluate_batch(sp, cand, surrogate if space.shear else None, placement_base(space))
        row = {c: v[0] for c, v in cols.items() if not c.startswith("site")}
        row.update(design=name, status=cfg.status, site_offset_mm=off / MM)
        if space.shear and is_face_grasp(cfg):
            row["shear_coef"] = face_grasp_shear(cfg)
        rows.append(row)
    return pd.DataFrame(rows)


def _dominating(front: pd.DataFrame, row, eps: str) -> pd.DataFrame:
    better = (front[eps] >= row[eps]) & (front["shear_coef"] <= row["shear_coef"])
    strict = (front[eps] > row[eps]) | (front["shear_coef"] < row["shear_coef"])
    return front[better & strict]


def standing(front: pd.DataFrame, thesis: pd.DataFrame, eps: str) -> pd.DataFrame:
    """Per thesis design: how many front designs dominate it in (ε, shear), the largest ε on
    the front at no more shear, and the least shear on the front at no less ε."""
    out = []
    for _, r in thesis.iterrows():
        dom = _dominating(front, r, eps)
        at_shear = front[front["shear_coef"] <= r["shear_coef"]][eps]
        at_eps = front[front[eps] >= r[eps]]["shear_coef"]
        out.append({"design": r["design"], eps: r[eps], "shear_coef": r["shear_coef"],
                    "feasible": bool(r["feasible"]), "dominated_by": len(dom),
                    "best_eps_at_same_shear": at_shear.max() if len(at_shear) else math.nan,
                    "least_shear_at_same_eps": at_eps.min() if len(at_eps) else math.nan})
    return pd.DataFrame(out)


def _fmt(x, nd=3):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def _finite(x) -> bool:
    return x is not None and not (isinstance(x, float) and math.isnan(x))


def _count(n: int, one: str, many: str | None = None) -> str:
    """``n`` with the noun in the number it takes ("1 design", "3 designs")."""
    return f"{n} {one if n == 1 else (many or one + 's')}"


def _standing_line(r, eps: str, label: str) -> str:
    """One thesis design against the front, in words (no 'n/a' where a value is missing)."""
    state = "feasible" if r["feasible"] else "infeasible"
    if not _finite(r["shear_coef"]):
        return (f"- **{r['design']}** (ε_{label} = {_fmt(r[eps])} N, {state}): no shear "
                "coefficient, so it cannot be placed against the front.")
    head = (f"- **{r['design']}** (ε_{label} = {_fmt(r[eps])} N, Q/(q a) = "
            f"{_fmt(r['shear_coef'])}, {state}): dominated by "
            f"{_count(int(r['dominated_by']), 'front design')}; ")
    at_shear = (f"the front reaches ε_{label} = {_fmt(r['best_eps_at_same_shear'])} N at no "
                "more shear" if _finite(r["best_eps_at_same_shear"])
                else "no front design has as little shear")
    at_eps = (f"Q/(q a) = {_fmt(r['least_shear_at_same_eps'])} at no less ε"
              if _finite(r["least_shear_at_same_eps"]) else f"none reaches its ε_{label}")
    return head + at_shear + ", and " + at_eps + "."


def standing_markdown(st: pd.DataFrame, eps: str, n: int, front_size: int) -> str:
    """Sentences stating where the thesis designs stand against the front."""
    label = eps[4:-2]
    verb = "is" if front_size == 1 else "are"
    lines = [f"Of {_count(n, 'sampled design')}, {front_size} {verb} on the feasible front of "
             f"ε_{label} against the shear coefficient Q/(q a)."]
    lines += [_standing_line(r, eps, label) for _, r in st.iterrows()]
    return "\n".join(lines)


def fronts_markdown(fronts: dict, eps: str) -> str:
    """One sentence per variant front: its size and its extremes."""
    label = eps[4:-2]
    out = []
    for name, f in fronts.items():
        if len(f):
            out.append(f"- {name}: {_count(len(f), 'front design')}, ε_{label} up to "
                       f"{_fmt(f[eps].max())} N, Q/(q a) from {_fmt(f['shear_coef'].min())}.")
        else:
            out.append(f"- {name}: no feasible design in the sample.")
    return "\n".join(out)


def best_rows(front: pd.DataFrame, eps: str, count: int = 3) -> pd.DataFrame:
    """``count`` front designs spread along it: largest ε, least shear, and the knee (the
    design nearest the ideal point after scaling both objectives to [0, 1])."""
    if not len(front):
        return front
    e, s = front[eps].to_numpy(), front["shear_coef"].to_numpy()
    en = (e - e.min()) / (np.ptp(e) or 1.0)
    sn = (s - s.min()) / (np.ptp(s) or 1.0)
    picks: dict[int, str] = {}         # row position: the first pick that chose it
    for name, i in zip(PICKS, (int(e.argmax()), int(s.argmin()),
                                int(np.hypot(1 - en, sn).argmin())), strict=True):
        picks.setdefault(i, name)
    idx = list(picks)[:count]
    return front.iloc[idx].assign(pick=[picks[i] for i in idx])


def best_configs(space: DesignSpace, best: pd.DataFrame) -> dict:
    """{name: GraspConfig} of chosen rows (names ``design_<pick>``)."""
    from ..design.candidates import from_row, grasp_config

    out = {}
    for _, r in best.iterrows():
        c = from_row(r)
        name = "design_" + r["pick"].replace(" ", "_").replace("ε", "epsilon")
        out[name] = grasp_config(space, c["sites"], c["tilt"], c["mu"], c["clearance"], name=name,
                                 source=f"gam design sweep of {space.name}, row {int(r['index'])}")
    return out


def write_and_recheck(space: DesignSpace, best: pd.DataFrame, out_dir) -> pd.DataFrame:
    """Write the chosen designs as grasp files and re-evaluate them with gam.gws (the code
    behind ``gam gws``): one row per design and subspace, sweep ε beside re-evaluated ε."""
    from ..design.candidates import write_grasp
    from ..gws import evaluate

    rows = []
    for (name, cfg), (_, r) in zip(best_configs(space, best).items(), best.iterrows(), strict=True):
        path = write_grasp(cfg, Path(out_dir) / f"{name}.toml")
        ev = evaluate(load_grasp(path), subspaces=space.epsilon)["epsilon"]
        for key in space.epsilon:
            rows.append({"design": name, "file": path.name, "subspace": key,
                         "sweep_epsilon_N": float(r[f"eps_{key}_N"]),
                         "gam_gws_epsilon_N": float(ev[key])})
    return pd.DataFrame(rows)


def recheck_markdown(df: pd.DataFrame) -> str:
    """One sentence: how far the re-evaluated ε of the written designs is from the sweep's."""
    k = df["design"].nunique() if len(df) else 0
    if k == 0:
        return "No design was chosen (the front is empty), so none was written or re-evaluated."
    d = (df["gam_gws_epsilon_N"] - df["sweep_epsilon_N"]).abs().max()
    what = "The chosen design was" if k == 1 else f"The {k} chosen designs were"
    return (f"{what} written as grasp files and re-evaluated by `gam gws`'s code: the largest "
            f"difference to the sweep's ε over {_count(len(df), 'value')} is {d:.3g} N.")


#: The picks of :func:`best_rows`, in the order they are tried.
PICKS = ("largest ε", "least shear", "knee")


def best_markdown(best: pd.DataFrame, front_size: int) -> str:
    """Which front designs the three picks chose, and which picks coincide, in words."""
    if not len(best):
        return "The front is empty: there is no design to draw."
    if len(best) == len(PICKS):
        return (f"The three picks are three different designs of the {front_size}-design "
                "front, drawn below.")
    chosen = ", ".join(f"*{p}*" for p in best["pick"])
    merged = [p for p in PICKS if p not in set(best["pick"])]
    return (f"The front has {_count(front_size, 'design')}; the three picks choose "
            f"{_count(len(best), 'distinct design')} ({chosen}): the "
            f"{' and '.join(merged)} {'pick is' if len(merged) == 1 else 'picks are'} the same "
            f"design as an earlier pick, so {_count(len(best), 'design')} "
            f"{'is' if len(best) == 1 else 'are'} drawn below.")


def fronts_table(fronts: dict, eps: str) -> pd.DataFrame:
    """Long table of variant fronts: variant, ε, shear, contacts, tilt."""
    cols = ["index", "k", "tilt_deg", "mu", "clearance_mm", eps, "shear_coef"]
    parts = [f[cols].assign(variant=name) for name, f in fronts.items() if len(f)]
    return pd.concat(parts, ignore_index=True)[["variant"] + cols] if parts else pd.DataFrame(
        columns=["variant"] + cols)
