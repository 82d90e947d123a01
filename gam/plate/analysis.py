"""One-call plate analysis (series or FEM, with singularity detection) and Table 3.4.

:func:`plate_maxima` is what ``gam plate`` prints: the dimensionless maxima, with singular
quantities replaced by ``None`` and listed with the points where they are singular, their growth
rates, and finite substitutes; :func:`dimensional` turns them into N/mm, kPa, N and µm for a
given load. :func:`shear_table` recomputes Table 3.4 for any set of plates (the grasps' plate
models come from :mod:`gam.plate.grasps`).
"""

from __future__ import annotations

import numpy as np

from .. import limits
from ..errors import InputError
from .fem import graded_points
from .model import Plate, PlateSolution
from .series import levy
from .singular import QUANTITIES, RefinementStudy, refinement_study

SUMMARY_KEYS = ("w_max", "Mx_max", "My_max", "Qx_max", "Qy_max", "Vx_max", "Vy_max",
                "corner_reaction")
#: A coefficient smaller than this is floating-point round-off of a zero (coefficients of a
#: loaded plate are 1e-4 … 1), and is reported as 0.
ROUND_OFF = 1e-10


def choose_method(plate: Plate, method: str = "auto") -> str:
    """The solver for ``plate``: ``"series"`` (Lévy) where it applies, else ``"fem"``.

    Parameters
    ----------
    plate : Plate
    method : str
        ``"auto"``, ``"series"`` or ``"fem"``; asking for a series the plate has not is an error.

    Returns
    -------
    str

    Examples
    --------
    >>> free3 = Plate(edges="FFFF", points=((0, 0), (5e-3, 0), (0, 5e-3)))
    >>> choose_method(Plate(edges="SSFF")), choose_method(free3)
    ('series', 'fem')
    """
    if method not in ("auto", "series", "fem"):
        raise InputError(f"method must be auto, series or fem, got {method!r}", field="method")
    if method == "auto":
        return "series" if plate.is_levy() else "fem"
    if method == "series" and not plate.is_levy():
        raise InputError(f"no series solution for edges {plate.edges} with "
                         f"{len(plate.points)} point support(s): a Lévy series needs two opposite "
                         "edges simply supported and no point supports; use --method fem",
                         field="method")
    return method


def edge_midpoint_shear(sol: PlateSolution) -> float:
    """Max |Q_n| over the four edge midpoints (SI, N/m): Qx at x = 0, a; Qy at y = 0, b.

    A finite number that exists for every layout here (the midpoints are far from corners).
    """
    p = sol.plate
    vals = [sol.at(0.0, p.b / 2, "Qx"), sol.at(p.a, p.b / 2, "Qx"),
            sol.at(p.a / 2, 0.0, "Qy"), sol.at(p.a / 2, p.b, "Qy")]
    return float(np.max(np.abs(vals)))


def finite_shear(sol: PlateSolution, radius: float | None = None) -> float:
    """The finite substitute of the shear force: largest max(|Qx|, |Qy|) (N/m) at distance ≥
    ``radius`` (default t) from every plate corner and point support.

    The one value by which designs are compared (§3.4's Q, where Kirchhoff theory makes the
    maximum itself unbounded): ``gam plate``, notebook 03 and the design surrogate
    (:meth:`gam.plate.influence.ShearSurrogate.shear`) all report it.
    """
    p = sol.plate
    r = p.t if radius is None else float(radius)
    pts = graded_points(p)
    keep = np.all(np.hypot(sol.x[:, None] - pts[:, 0], sol.y[:, None] - pts[:, 1]) >= r, axis=1)
    if not keep.any():
        raise InputError(f"no sample point lies {r * 1e3:g} mm from the corners and supports",
                         field="radius")
    return float(sol.shear_force()[keep].max())


def round_off(value: float, tol: float = ROUND_OFF) -> float:
    """``value``, or 0.0 when |value| < ``tol`` (round-off of a zero).

    >>> round_off(6.9e-16), round_off(-0.25)
    (0.0, -0.25)
    """
    return 0.0 if abs(value) < tol else float(value)


#: Default mesh density of :func:`plate_maxima` (the finest of its three meshes; in
#: :mod:`gam.limits`, which the command's parser reads without importing the solvers).
MESH = limits.PLATE_DEFAULT_MESH
#: The least mesh density a refinement study can start from (its coarsest mesh is mesh/3).
MIN_MESH = limits.PLATE_MIN_MESH


def study_meshes(mesh: int) -> tuple:
    """The refinement sequence of :func:`plate_maxima`: mesh/3, 2 mesh/3, mesh (≥ 6).

    >>> study_meshes(24)
    (8, 16, 24)
    """
    mesh = int(mesh)
    if mesh < MIN_MESH:
        raise InputError(f"mesh density must be at least {MIN_MESH} (the refinement study solves "
                         f"mesh/3, 2 mesh/3 and mesh), got {mesh}", field="mesh")
    return (mesh // 3, (2 * mesh) // 3, mesh)


def plate_maxima(plate: Plate, method: str = "auto", mesh: int = MESH, n_terms: int = 200,
                 radius: float | None = None) -> dict:
    """Solve ``plate`` and report dimensionless maxima, singular quantities and reactions.

    Series (Lévy) solutions are exact and never singular here. FEM solutions are computed on
    the three meshes of :func:`study_meshes`; a quantity whose maximum grows with refinement near a
    corner or point support (see :mod:`gam.plate.singular`) is reported as ``None`` and listed
    under ``singular``, with ``rates`` (p in max ∝ h^(−p)) and ``far`` (its maximum at distance ≥
    ``radius``, default t, from the singular points) as finite substitutes.

    Parameters
    ----------
    plate : Plate
        The problem (SI); ``q`` must be non-zero (the coefficients divide by it).
    method : str
        ``"auto"``, ``"series"`` or ``"fem"`` (:func:`choose_method`).
    mesh : int
        FEM mesh density (cells per side) of the finest mesh, ≥ 6.
    n_terms : int
        Lévy series terms.
    radius : float, optional
        Exclusion radius around singular points for the finite substitutes, m; default t.

    Returns
    -------
    dict
        ``SUMMARY_KEYS`` (coefficients w D/(q a⁴), M/(q a²), Q/(q a), R/(q a²); round-off of
        zero reported as 0), ``singular``, ``singular_points`` (per singular key, the points
        [x, y] in mm), ``rates`` (None where the fit is not converged), ``rate_spread``,
        ``far``, ``edge_mid_shear`` (Q/(q a)), ``Q_far`` (:func:`finite_shear` / (q a), the
        value designs are compared by) with ``Q_far_radius_mm``, ``point_reactions``
        (R/(q a²)), ``equilibrium`` (total reaction / (q a b)), ``method`` and
        ``mesh``/``n_terms``.

    Examples
    --------
    >>> r = plate_maxima(Plate(edges="SSSS"))          # T&WK Table 8: Qx max = 0.338 q a
    >>> round(r["Qx_max"], 3), r["singular"], round(r["equilibrium"], 6)
    (0.338, [], 1.0)
    """
    method = choose_method(plate, method)
    if plate.q == 0:  # every coefficient divides by q
        raise InputError("q must be non-zero to form coefficients", field="q")
    if method == "series":
        sol = levy(plate, n_terms=n_terms)
        out = sol.summary()
        out.update(singular=[], singular_points={}, rates={}, rate_spread={}, far={},
                   method="series",
                   n_terms=n_terms)
    else:
        study = refinement_study(plate, meshes=study_meshes(mesh), radius=radius)
        sol = study.finest
        out = sol.summary()
        out.update(_singular_report(study))
        out.update(method="fem", mesh=mesh, n_dofs=sol.info["n_dofs"])
    out["edge_mid_shear"] = edge_midpoint_shear(sol) / plate.scale("Qx")
    out["Q_far"] = finite_shear(sol, radius) / plate.scale("Qx")
    out["Q_far_radius_mm"] = (plate.t if radius is None else float(radius)) * 1e3
    out["point_reactions"] = [float(r) / plate.scale("R") for r in sol.point_reactions]
    out["equilibrium"] = sol.total_reaction / (plate.q * plate.a * plate.b)
    for key in (*SUMMARY_KEYS, "edge_mid_shear", "Q_far"):
        if out[key] is not None:
            out[key] = round_off(out[key])
    out["point_reactions"] = [round_off(r) for r in out["point_reactions"]]
    return out


def _singular_report(study: RefinementStudy) -> dict:
    p = study.plate
    singular: list[str] = []
    points: dict[str, list[list[float]]] = {}
    rates: dict[str, float | None] = {}
    spread: dict[str, float] = {}
    far: dict[str, float] = {}
    out: dict[str, object] = {"singular": singular, "singular_points": points, "rates": rates,
                              "rate_spread": spread, "far": far}
    for q in QUANTITIES:
        if q in study.singular:
            key = f"{q}_max"
            out[key] = None
            singular.append(key)
            points[key] = [[float(v) * 1e3 for v in study.candidates[k]]
                           for k in study.singular_points[q]]
            rates[key] = study.rates[q] if study.rate_converged[q] else None
            spread[key] = study.rate_spread[q]
            far[key] = float(study.far_max[q][-1] / p.scale(q))
    out["far_radius_mm"] = study.radius * 1e3
    return out


def shear_table(plates: dict, reading: str = "", meshes=(8, 16, 32)):
    """Table 3.4 recomputed for a set of plates: (DataFrame, {name: RefinementStudy}).

    Parameters
    ----------
    plates : dict
        {grasp name: Plate}, e.g. from :func:`gam.plate.grasps.plate_for_grasp`.
    reading : str
        The reading of Table 3.3 the plates stand for (a label for the ``reading`` column).
    meshes : sequence of int
        FEM refinement sequence.

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per plate. Q is max(|Qx|, |Qy|). Columns: ``Q_max_coef`` (Q/(q a), NaN when
        singular), ``singular``, ``rate_p`` (NaN when the fit is not converged),
        ``rate_converged``, ``Q_far_coef`` (:func:`finite_shear`: max at distance ≥ t from the
        corners and point supports), ``supports``, ``Q_edge_mid_coef`` (largest edge-midpoint
        normal shear), the same in
        N/mm for the plate's q, and the shear stress τ = 3Q/(2t) in kPa.
    """
    import pandas as pd          # here: a solve builds no table (Dask workers import no pandas)

    rows, studies = [], {}
    for grasp, plate in plates.items():
        st = refinement_study(plate, meshes=meshes)
        studies[grasp] = st
        rows.append(_shear_row(grasp, reading, plate, st))
    return pd.DataFrame(rows), studies


def _shear_row(grasp: str, reading: str, plate: Plate, st: RefinementStudy) -> dict:
    sol = st.finest
    qa = plate.q * plate.a
    sing = any(n in st.singular for n in ("Qx", "Qy"))
    qmax = max(sol.max_abs("Qx"), sol.max_abs("Qy"))
    far = finite_shear(sol, st.radius)
    mid = edge_midpoint_shear(sol)
    conv = all(st.rate_converged[c] for c in ("Qx", "Qy") if c in st.singular)
    return {
        "grasp": grasp, "reading": reading, "edges": plate.edges,
        "point_supports": len(plate.points), "mesh": st.meshes[-1],
        "Q_max_coef": np.nan if sing else qmax / qa, "singular": sing,
        "rate_p": max(st.rates["Qx"], st.rates["Qy"]) if conv else np.nan,
        "rate_converged": conv,
        "Q_mesh_max_coef": qmax / qa,
        "Q_far_coef": far / qa, "Q_edge_mid_coef": mid / qa,
        "supports": _support_text(plate),
        "far_radius_mm": st.radius * 1e3, "qa_N_per_mm": qa * 1e-3,
        "Q_max_N_per_mm": np.nan if sing else qmax * 1e-3,
        "Q_far_N_per_mm": far * 1e-3, "Q_edge_mid_N_per_mm": mid * 1e-3,
        "tau_far_kPa": 1.5 * far / plate.t * 1e-3,
        "tau_edge_mid_kPa": 1.5 * mid / plate.t * 1e-3,
    }


def _support_text(plate: Plate) -> str:
    pts = " ".join(f"({x * 1e3:g}, {y * 1e3:g})" for x, y in plate.points)
    return plate.edges + (f" + points {pts} mm" if pts else "")


def mesh_size_for(study: RefinementStudy, target_coef: float, name: str = "Q") -> float:
    """Element size h_min (m) at which the mesh-dependent maximum of a singular quantity equals
    ``target_coef`` (coefficient Q/(q a)): log–log interpolation between the study's meshes, or
    the power law max = C h^(−p) of the two nearest meshes outside their range. ``name`` 'Q' uses
    max(|Qx|, |Qy|). NaN if the maximum does not grow with refinement.
    """
    p = study.plate
    if name == "Q":
        vals = np.maximum(study.global_max["Qx"], study.global_max["Qy"]) / p.scale("Qx")
    else:
        vals = study.global_max[name] / p.scale(name)
    lh, lv = np.log(study.h_min), np.log(vals)
    if not np.all(np.diff(lv) > 0):
        return float("nan")
    lt = np.log(target_coef)
    if lv[0] <= lt <= lv[-1]:
        return float(np.exp(np.interp(lt, lv, lh)))
    i = 0 if lt < lv[0] else len(lv) - 2
    slope = (lh[i + 1] - lh[i]) / (lv[i + 1] - lv[i])
    return float(np.exp(lh[i] + slope * (lt - lv[i])))


#: Dimensional unit of each reported coefficient: (name suffix, SI field scale, factor to unit).
_UNITS = {"w_max": ("um", "w", 1e6), "Mx_max": ("N", "Mx", 1.0), "My_max": ("N", "My", 1.0),
          "Qx_max": ("N_per_mm", "Qx", 1e-3), "Qy_max": ("N_per_mm", "Qy", 1e-3),
          "Vx_max": ("N_per_mm", "Vx", 1e-3), "Vy_max": ("N_per_mm", "Vy", 1e-3),
          "edge_mid_shear": ("N_per_mm", "Qx", 1e-3), "corner_reaction": ("N", "R", 1.0)}
_SHEAR = ("Qx_max", "Qy_max", "edge_mid_shear")


def _scaled(coef, plate: Plate, key: str):
    unit, field, factor = _UNITS[key]
    return None if coef is None else round_off(coef) * plate.scale(field) * factor


def dimensional(res: dict, plate: Plate) -> dict:
    """:func:`plate_maxima`'s coefficients in units, for the plate's load q.

    Parameters
    ----------
    res : dict
        The result of :func:`plate_maxima` for ``plate``.
    plate : Plate
        The plate, with its load ``q`` (Pa).

    Returns
    -------
    dict
        ``load`` (q in N/mm² and kPa, q·a in N/mm, the total force in N); each coefficient in its
        unit (``w_max_um``; moments per unit length in N (N·mm/mm); ``Qx_max_N_per_mm`` …;
        ``corner_reaction_N``); the transverse shear stress τ = 3Q/(2t) in kPa for the shear
        forces (``tau_Qx_max_kPa`` …); ``far`` (finite substitutes of singular quantities) in N/mm
        or its unit, with τ for the shear forces; ``point_reactions_N``. Singular maxima stay ``None``.

    Examples
    --------
    >>> p = Plate(q=0.03e6)                       # 0.03 N/mm² on the 5 × 5 mm chip: 0.75 N
    >>> d = dimensional(plate_maxima(p), p)
    >>> round(d["load"]["total_N"], 6), round(d["Qx_max_N_per_mm"] / d["load"]["qa_N_per_mm"], 3)
    (0.75, 0.338)
    """
    q = plate.q
    out: dict[str, object] = {"load": {"q_N_per_mm2": q * 1e-6, "q_kPa": q * 1e-3,
                                       "qa_N_per_mm": q * plate.a * 1e-3,
                                       "total_N": q * plate.a * plate.b}}
    scaled = {f"{key}_{unit}": _scaled(res[key], plate, key) for key, (unit, _, _) in _UNITS.items()}
    out.update(scaled)
    for key in _SHEAR:
        v = scaled[f"{key}_N_per_mm"]
        out[f"tau_{key}_kPa"] = None if v is None else 1.5 * v * 1e3 / plate.t * 1e-3
    far = {f"{k}_{_UNITS[k][0]}": _scaled(v, plate, k) for k, v in res["far"].items()}
    far.update({f"tau_{k}_kPa": 1.5 * _scaled(v, plate, k) / plate.t
                for k, v in res["far"].items() if k in _SHEAR})
    out["far"] = far
    out["point_reactions_N"] = [round_off(r) * plate.scale("R") for r in res["point_reactions"]]
    return out
