"""Recovering the unpublished grasp parameters behind Table 3.2 (thesis §3.3.2) by inversion.

The thesis prints the ε values of Table 3.2 and Listing A.1's parameters (μ 0.3, F_norm −0.75 N,
8 rays, L1, four corner contacts at (±2.2, ±2.2, 0.25) mm) but not the contact tilt of each
design, nor the three-point layout, nor how the surface grasp was modelled, nor which of the
listing's three subspaces Table 3.2 reports. Here we invert under the listing's own conventions
(:func:`gam.listing.listing_a1`): scan a parameter (the tilt, or a layout parameter), find every
value at which one of the listing's three printed values equals the target, refine it with
:func:`scipy.optimize.brentq`, and report the interval of the parameter over which the printed
4-decimal value is reproduced (|value − target| ≤ tol). Every solution in the scanned range is
reported, so non-uniqueness is visible.

Functions take and return SI units (m, rad, N); result tables carry ``_deg`` / ``_mm`` / ``_N``
columns for people.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd

from ..grasp import GraspConfig, replace
from . import listing
from .evaluate import LISTING_KEYS, epsilons, evaluate, listing_values, listing_wrench_set
from .quality import epsilon
from .wrenches import reference_point, torque_scale

#: Half the last printed digit of a 4-decimal value: the rounding tolerance, N.
ROUNDING_TOL = 5e-5
#: Tilts for which the physical contact force (the negated listing force) pushes into the chip:
#: down onto the top face (α = −90°) through horizontal-inward (α = 0°).
ADMISSIBLE_TILT_DEG = (-90.0, 0.0)


def listing_kwargs(cfg: GraspConfig | None = None, **over) -> dict:
    """Listing A.1 parameters (mu, F_norm, n_rays, norm): the listing's printed ones, or a config's."""
    if cfg is None:
        kw = dict(mu=listing.LISTING_MU, F_norm=listing.LISTING_F_NORM,
                  n_rays=listing.LISTING_N_RAYS, norm="L1")
    else:
        kw = dict(mu=cfg.mu, F_norm=cfg.F_norm, n_rays=cfg.n_rays, norm=cfg.wrench_model)
    kw.update(over)
    return kw


def listing_tilt_curve(positions, tilts_rad, **kw) -> dict:
    """The listing's three values (N) at each tilt: {key: (n,) array} (kw: mu, F_norm, n_rays, norm)."""
    kw = listing_kwargs(**kw)
    t = np.asarray(positions, dtype=float)
    a = np.atleast_1d(np.asarray(tilts_rad, dtype=float))
    out = listing.listing_a1_batch(np.broadcast_to(t, (a.size,) + t.shape), a, **kw)
    return {k: np.asarray(out[k], dtype=float) for k in LISTING_KEYS}


def _refine(g, a, b, xtol):
    """Root of continuous g in [a, b] with g(a)·g(b) ≤ 0."""
    from scipy.optimize import brentq

    ga, gb = g(a), g(b)
    if ga == 0:
        return a
    if gb == 0:
        return b
    return brentq(g, a, b, xtol=xtol)


def _runs(mask) -> list[np.ndarray]:
    """Index runs of consecutive True entries of a boolean array."""
    idx = np.flatnonzero(mask)
    return [r for r in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if r.size]


def scan_solutions(values, grid, target, tol=ROUNDING_TOL, keys=None, xtol=1e-10,
                   jump_tol=1e-9) -> list[dict]:
    """All solutions of ``values(x)[key] = target`` on a 1-D parameter grid.

    Parameters
    ----------
    values : callable x -> {key: value}; must accept a scalar.
    grid : (n,) increasing parameter grid (the scan; solutions narrower than a grid step with no
        sign change are not seen).
    target : the printed value. tol : rounding tolerance of the printed value.
    keys : which keys to solve for (default: all keys of ``values``).
    xtol : brentq tolerance on x. jump_tol : a sign change where the refined |value − target|
        stays above this is a discontinuity (e.g. the listing's tangent-frame switch), not a root.

    Returns
    -------
    list of dicts: key, kind ("root" — value crosses the target; "touch" — comes within tol
    without crossing; "undefined" — the value is NaN on a run of grid points, where the scan
    cannot tell whether a solution lies), x (the root, or the grid point closest to the target), value at x,
    x_lo / x_hi (the interval around x where |value − target| ≤ tol).
    """
    grid = np.asarray(grid, dtype=float)
    vals = [values(float(x)) for x in grid]
    keys = list(keys or vals[0].keys())
    out = []
    for key in keys:
        v = np.array([d[key] for d in vals], dtype=float)
        f = v - target

        def g(x, key=key):
            return float(values(float(x))[key]) - target

        def h(x, key=key):
            return abs(float(values(float(x))[key]) - target) - tol

        def edge(i, step, f=f):
            """Walk from grid index i in direction step while |f| ≤ tol; refine the crossing."""
            j = i
            while 0 <= j + step < len(grid) and abs(f[j + step]) <= tol:
                j += step
            if not (0 <= j + step < len(grid)):
                return float(grid[j])
            a, b = sorted((grid[j], grid[j + step]))
            if h(a) * h(b) > 0:  # a jump at the edge: keep the last grid point inside
                return float(grid[j])
            return float(_refine(h, a, b, xtol))

        covered = np.zeros(len(grid), dtype=bool)
        undefined = np.isnan(f)
        # where the value is undefined (e.g. every facet degenerate) the scan cannot decide:
        # report the run as such rather than crash in brentq or silently miss a root there
        for run in _runs(undefined):
            lo_i, hi_i = max(run[0] - 1, 0), min(run[-1] + 1, len(grid) - 1)
            out.append(dict(key=key, kind="undefined", x=float(grid[run].mean()),
                            value=math.nan, x_lo=float(grid[lo_i]), x_hi=float(grid[hi_i])))
        for i in range(len(grid) - 1):
            if undefined[i] or undefined[i + 1]:
                continue
            if f[i] == 0 or (np.sign(f[i]) != np.sign(f[i + 1]) and f[i + 1] != 0):
                x = _refine(g, grid[i], grid[i + 1], xtol)
                if abs(g(x)) > jump_tol:
                    continue  # discontinuity, not a root
                lo = edge(i, -1) if abs(f[i]) <= tol else float(_refine(h, grid[i], x, xtol))
                hi = edge(i + 1, +1) if abs(f[i + 1]) <= tol else float(_refine(h, x, grid[i + 1], xtol))
                covered |= (grid >= lo - 1e-12) & (grid <= hi + 1e-12)
                out.append(dict(key=key, kind="root", x=float(x), value=float(g(x) + target),
                                x_lo=lo, x_hi=hi))
        near = (np.abs(f) <= tol) & ~covered
        for run in _runs(near):
            i = int(run[np.argmin(np.abs(f[run]))])
            out.append(dict(key=key, kind="touch", x=float(grid[i]), value=float(v[i]),
                            x_lo=edge(int(run[0]), -1), x_hi=edge(int(run[-1]), +1)))
    return out


def tilt_solutions(positions, target, lo_deg=-90.0, hi_deg=90.0, step_deg=0.25,
                   tol=ROUNDING_TOL, keys=LISTING_KEYS, **kw) -> pd.DataFrame:
    """Every tilt in [lo_deg, hi_deg] at which a listing value equals ``target`` (N).

    ``kw``: mu, F_norm, n_rays, norm (default: the listing's printed parameters).
    Columns: subspace (the listing's label), kind, tilt_deg, tilt_lo_deg, tilt_hi_deg,
    epsilon_N (listing value at tilt_deg), admissible (tilt within :data:`ADMISSIBLE_TILT_DEG`).
    """
    kw = listing_kwargs(**kw)
    pos = np.asarray(positions, dtype=float)
    n = int(round((hi_deg - lo_deg) / step_deg)) + 1
    grid = np.linspace(lo_deg, hi_deg, n)

    def values(a_deg):
        return listing.listing_a1(pos, math.radians(a_deg), **kw)

    rows = scan_solutions(values, grid, target, tol=tol, keys=keys)
    lo_a, hi_a = ADMISSIBLE_TILT_DEG
    df = pd.DataFrame([dict(subspace=r["key"], kind=r["kind"], tilt_deg=r["x"],
                            tilt_lo_deg=r["x_lo"], tilt_hi_deg=r["x_hi"], epsilon_N=r["value"],
                            admissible=bool(lo_a - 1e-9 <= r["x"] <= hi_a + 1e-9)) for r in rows],
                      columns=["subspace", "kind", "tilt_deg", "tilt_lo_deg", "tilt_hi_deg",
                               "epsilon_N", "admissible"])
    return df.sort_values(["subspace", "tilt_deg"], kind="stable").reset_index(drop=True)


# --------------------------------------------------------------------------------------------
# Three-point layouts

def rim_points(inset=2.2e-3) -> dict[str, tuple[float, float]]:
    """The eight candidate contact sites at ``inset`` (m) from the centre lines: the four
    corners and four edge midpoints of the inset square (the listing's corners at 2.2 mm)."""
    c = float(inset)
    return {"C++": (c, c), "C-+": (-c, c), "C--": (-c, -c), "C+-": (c, -c),
            "E+x": (c, 0.0), "E-x": (-c, 0.0), "E+y": (0.0, c), "E-y": (0.0, -c)}


def three_point_layouts(inset=2.2e-3, z=0.25e-3) -> dict[str, np.ndarray]:
    """Non-collinear three-contact layouts on the :func:`rim_points`, one per class under the
    mirror symmetries x → −x and y → −y (which leave all three listing values unchanged; the
    90° rotation does not, because the listing's third subspace holds Ty but not Tx).

    Returns {name: (3, 3) positions m}; names join the site labels, e.g. ``"C++|C+-|E-x"``.
    """
    sites = rim_points(inset)
    seen, out = set(), {}
    for tri in itertools.combinations(sorted(sites), 3):
        xy = np.array([sites[s] for s in tri])
        area = (xy[1, 0] - xy[0, 0]) * (xy[2, 1] - xy[0, 1]) - (xy[1, 1] - xy[0, 1]) * (xy[2, 0] - xy[0, 0])
        if abs(area) < 1e-18:
            continue
        forms = [tuple(sorted((round(sx * x / inset) + 0, round(sy * y / inset) + 0) for x, y in xy))
                 for sx, sy in ((1, 1), (-1, 1), (1, -1), (-1, -1))]
        key = min(forms)
        if key in seen:
            continue
        seen.add(key)
        out["|".join(tri)] = np.column_stack([xy, np.full(3, z)])
    return out


def three_point_solutions(target, layouts=None, lo_deg=-90.0, hi_deg=0.0, step_deg=0.5,
                          tol=ROUNDING_TOL, **kw) -> pd.DataFrame:
    """Tilt solutions (:func:`tilt_solutions`) for every candidate three-point layout.

    Columns: layout, the contact positions (x{i}_mm, y{i}_mm), then those of tilt_solutions.
    """
    layouts = three_point_layouts() if layouts is None else layouts
    frames = []
    for name, pos in layouts.items():
        df = tilt_solutions(pos, target, lo_deg, hi_deg, step_deg, tol, **kw)
        df.insert(0, "layout", name)
        for i in range(3):
            df.insert(1 + 2 * i, f"x{i}_mm", 1e3 * pos[i, 0])
            df.insert(2 + 2 * i, f"y{i}_mm", 1e3 * pos[i, 1])
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


# --------------------------------------------------------------------------------------------
# Surface grasp: a face contact as the L1 union of point contacts over a patch

def patch_layouts(half=2.2e-3, z=0.25e-3) -> dict[str, np.ndarray]:
    """Candidate samplings of a square face-contact patch of half-size ``half`` (m):
    its corners, corners at other insets, an n×n grid over it, and its boundary ring."""
    out = {}
    for s in (2.0e-3, half, 2.5e-3):
        c = np.array([[s, s], [-s, s], [s, -s], [-s, -s]])
        out[f"corners {1e3 * s:.1f} mm"] = np.column_stack([c, np.full(4, z)])
    for n in (3, 5):
        g = np.linspace(-half, half, n)
        X, Y = np.meshgrid(g, g)
        P = np.column_stack([X.ravel(), Y.ravel(), np.full(n * n, z)])
        out[f"grid {n}x{n}"] = P
        ring = np.max(np.abs(P[:, :2]), axis=1) >= half - 1e-12
        out[f"ring {n}x{n}"] = P[ring]
    # a line contact on one edge, as two point contacts at its ends (§3.2, [44])
    out["edge line (2 points)"] = np.array([[half, half, z], [half, -half, z]])
    return out


def surface_candidates(tilt_rad=-math.pi / 2, layouts=None, **kw) -> pd.DataFrame:
    """Listing values (N) of each candidate patch sampling at ``tilt_rad`` (default −90°:
    normals perpendicular to the face). Columns: layout, n_contacts, R_mm, and the three keys."""
    kw = listing_kwargs(**kw)
    layouts = patch_layouts() if layouts is None else layouts
    rows = []
    for name, pos in layouts.items():
        v = listing.listing_a1(pos, tilt_rad, **kw)
        R = torque_scale(pos, reference_point(pos, "centroid"))  # the listing's R
        rows.append(dict(layout=name, n_contacts=len(pos), R_mm=1e3 * R,
                         **{f"{k}_N": float(v[k]) for k in LISTING_KEYS}))
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------------------------
# Table 4.1 versus Table 3.2

def single_parameter_changes(cfg: GraspConfig, target, key="FzTxTy", tol=ROUNDING_TOL,
                             rays=(8, 12, 16, 24, 32, 48, 64, 128, 256),
                             tilt_window_deg: tuple[float, float] = (-30.0, 0.0)) -> pd.DataFrame:
    """Which single change of the listing's inputs moves ``cfg``'s listing value ``key`` to
    ``target`` (N)? Columns: change, parameter, setting, epsilon_N, reproduces.

    Rows: the base; every tilt root in ``tilt_window_deg`` (other rays unchanged); the value
    for each ray count in ``rays``; the μ root in [μ, 2μ]; the force bound that scales to it
    (ε is proportional to the force); the Linf model; the other two listing subspaces; the
    subspace label taken at its word (rows Fz, Tx, Ty of the listing's own wrench set, where the
    listing computes rows Ty, Tz, Fz under the label "FzTxTy"); the corrected ε with torques about
    the centre of mass (rows Ty, Tz, Fz).
    """
    from scipy.optimize import brentq

    lv = listing_values(cfg)
    base = lv[key]
    rows = [dict(change="none (recovered config)", parameter="-", setting=float("nan"),
                 epsilon_N=base)]
    lo_deg, hi_deg = tilt_window_deg
    tilt = tilt_solutions(cfg.positions, target, lo_deg=lo_deg, hi_deg=hi_deg, step_deg=0.25,
                          tol=tol, keys=[key], **listing_kwargs(cfg))
    for r in tilt.itertuples():
        if r.kind == "root":
            rows.append(dict(change="tilt", parameter="tilt_deg", setting=r.tilt_deg,
                             epsilon_N=r.epsilon_N))
    for n in rays:
        rows.append(dict(change="rays", parameter="n_rays", setting=float(n),
                         epsilon_N=listing_values(cfg, n_rays=n)[key]))

    def fmu(m):
        return listing.listing_a1(cfg.positions, cfg.tilt, **listing_kwargs(cfg, mu=m))[key] - target

    if fmu(cfg.mu) * fmu(2 * cfg.mu) < 0:
        m = brentq(fmu, cfg.mu, 2 * cfg.mu, xtol=1e-12)
        rows.append(dict(change="friction", parameter="mu", setting=m, epsilon_N=fmu(m) + target))
    fb = cfg.force_bound * target / base
    rows.append(dict(change="force bound", parameter="force_bound_N", setting=fb,
                     epsilon_N=listing_values(replace(cfg, force_bound=fb))[key]))
    rows.append(dict(change="wrench model", parameter="Linf", setting=float("nan"),
                     epsilon_N=listing_values(cfg, model="Linf")[key]))
    for other in LISTING_KEYS:
        if other != key:
            rows.append(dict(change="subspace", parameter=other, setting=float("nan"),
                             epsilon_N=lv[other]))
    # the label taken at its word: rows Fz, Tx, Ty of the listing's own wrench set (centroid
    # torques, same tilt, rays, μ), not the rows [Ty, Tz, Fz] the listing computes under that label
    rows.append(dict(change="subspace label", parameter="rows Fz,Tx,Ty (listing's wrench set)",
                     setting=float("nan"), epsilon_N=epsilon(listing_wrench_set(cfg), "FzTxTy")))
    rows.append(dict(change="torque reference", parameter="com (rows Ty,Tz,Fz)",
                     setting=float("nan"),
                     epsilon_N=evaluate(cfg, reference="com", subspaces=("FzTyTz",))["epsilon"]["FzTyTz"]))
    df = pd.DataFrame(rows)
    df["reproduces"] = (df["epsilon_N"] - target).abs() <= tol
    return df


def ray_convergence(cfg: GraspConfig, rays=(4, 6, 8, 12, 16, 24, 32, 48, 64)) -> pd.DataFrame:
    """ε versus rays per cone: the listing's three values and the corrected ε (COM torques,
    signed) per subspace and 6-D. Columns: grasp, n_rays, listing_<key>_N, corrected_<key>_N."""
    rows = []
    for n in rays:
        lv = listing_values(cfg, n_rays=n)
        ev = epsilons(cfg, n_rays=n)
        rows.append(dict(grasp=cfg.name, n_rays=int(n),
                         **{f"listing_{k}_N": lv[k] for k in LISTING_KEYS},
                         **{f"corrected_{k}_N": v for k, v in ev.items()}))
    return pd.DataFrame(rows)


def corrected_vs_listing(cfgs) -> pd.DataFrame:
    """One row per grasp: the listing's three values beside the corrected, signed ε (COM
    torques) of every subspace and 6-D, and the corrected method with the centroid reference."""
    rows = []
    for cfg in cfgs:
        lv = listing_values(cfg)
        ev = evaluate(cfg, reference="com")["epsilon"]
        ec = evaluate(cfg, reference="centroid")["epsilon"]
        rows.append(dict(grasp=cfg.name, tilt_deg=math.degrees(cfg.tilt),
                         **{f"listing_{k}_N": lv[k] for k in LISTING_KEYS},
                         **{f"com_{k}_N": v for k, v in ev.items()},
                         **{f"centroid_{k}_N": v for k, v in ec.items()}))
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------------------------
# The inversion's result, used: each design's tilt at the run's μ and rays

#: The listing value Table 3.2 reports (its third, printed 'FzTxTy', rows Ty, Tz, Fz).
TABLE32_KEY = "FzTxTy"
#: Columns of :func:`tilt_solutions_table`.
SOLUTION_COLUMNS = ["grasp", "target_N", "subspace", "kind", "tilt_deg", "tilt_lo_deg",
                    "tilt_hi_deg", "epsilon_N", "admissible"]


def tilt_solutions_table(cfgs: dict, targets: dict, step_deg: float = 0.25,
                         tol: float = ROUNDING_TOL) -> pd.DataFrame:
    """:func:`tilt_solutions` over [−90°, 90°] for every design that has a target.

    Parameters
    ----------
    cfgs : dict of str to GraspConfig
        The designs, by name; each is scanned with its own μ, rays, force and model.
    targets : dict of str to float
        Target listing value per design name, N; designs without one are skipped.
    step_deg : float
        Scan step, deg.
    tol : float
        How close counts as reproducing the target, N.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`SOLUTION_COLUMNS`, one row per solution (none for a design with no
        solution).
    """
    frames = [tilt_solutions(cfg.positions, targets[name], step_deg=step_deg, tol=tol,
                             **listing_kwargs(cfg)).assign(grasp=name, target_N=targets[name])
              for name, cfg in cfgs.items() if name in targets]
    frames = [f for f in frames if len(f)]
    if not frames:
        return pd.DataFrame(columns=SOLUTION_COLUMNS)
    return pd.concat(frames, ignore_index=True)[SOLUTION_COLUMNS]


def choose_tilts(cfgs: dict, targets: dict, solutions: pd.DataFrame, key: str = TABLE32_KEY,
                 tol: float = ROUNDING_TOL) -> pd.DataFrame:
    """The tilt each design is evaluated with, chosen from the inversion's solutions.

    A design keeps its file's tilt when it has no target or when that tilt already reproduces
    the target in the listing value ``key``; otherwise it takes the admissible solution in
    ``key`` nearest to the file's tilt; with no such solution it keeps the file's tilt.

    Parameters
    ----------
    cfgs : dict of str to GraspConfig
        The designs (with the run's μ and rays).
    targets : dict of str to float
        Target listing value per design, N.
    solutions : pandas.DataFrame
        :func:`tilt_solutions_table` of the same designs and targets.
    key : str
        The listing value compared with the target.
    tol : float
        How close counts as reproducing, N.

    Returns
    -------
    pandas.DataFrame
        One row per design: grasp, file_tilt_deg, tilt_deg, target_N (NaN without a target),
        epsilon_N (the listing value ``key`` at tilt_deg), choice (``"no target"``,
        ``"file tilt reproduces"``, ``"recovered"``, ``"no solution"``).
    """
    rows = []
    for name, cfg in cfgs.items():
        file_tilt = math.degrees(cfg.tilt)
        value = listing_values(cfg)[key]
        target = targets.get(name, math.nan)
        cand = solutions[(solutions["grasp"] == name) & (solutions["subspace"] == key)
                         & solutions["admissible"].astype(bool)]
        if name not in targets:
            choice, tilt = "no target", file_tilt
        elif abs(value - target) <= tol:
            choice, tilt = "file tilt reproduces", file_tilt
        elif len(cand):
            choice = "recovered"
            tilt = float(cand["tilt_deg"].iloc[int(np.argmin(np.abs(cand["tilt_deg"] - file_tilt)))])
            value = listing_values(replace(cfg, tilt=math.radians(tilt)))[key]
        else:
            choice, tilt = "no solution", file_tilt
        rows.append(dict(grasp=name, file_tilt_deg=file_tilt, tilt_deg=tilt, target_N=target,
                         epsilon_N=value, choice=choice))
    return pd.DataFrame(rows, columns=["grasp", "file_tilt_deg", "tilt_deg", "target_N",
                                       "epsilon_N", "choice"])


def apply_tilts(cfgs: dict, choice: pd.DataFrame) -> dict:
    """The designs with the tilts of :func:`choose_tilts` (``{name: GraspConfig}``, same order)."""
    tilt = dict(zip(choice["grasp"], choice["tilt_deg"], strict=True))
    return {name: cfg if tilt[name] == math.degrees(cfg.tilt)
            else replace(cfg, tilt=math.radians(tilt[name])) for name, cfg in cfgs.items()}


def three_point_layout_solutions(targets: dict, name: str = "three_point", **kw) -> pd.DataFrame:
    """:func:`three_point_solutions` for ``targets[name]``; an empty table when there is no such
    target (the run does not include the thesis' three-point design). ``kw`` as for
    :func:`three_point_solutions` (step_deg, tol, mu, F_norm, n_rays, norm)."""
    if name not in targets:
        return pd.DataFrame(columns=["layout", "subspace", "kind", "tilt_deg", "admissible"])
    return three_point_solutions(targets[name], **kw)


def ray_convergence_table(cfgs: dict, rays=(4, 6, 8, 12, 16, 24, 32, 48, 64)) -> pd.DataFrame:
    """:func:`ray_convergence` for every design of ``cfgs`` ({name: GraspConfig}), one table."""
    return pd.concat([ray_convergence(cfg, rays) for cfg in cfgs.values()], ignore_index=True)
