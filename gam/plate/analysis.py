"""One-call plate analysis (series or FEM, with singularity detection), and the thesis grasps.

``analyse`` is what the CLI prints: the dimensionless maxima, with singular quantities
replaced by ``None`` and listed, their growth rates, and finite substitutes.

``grasp_plate`` turns a grasp name and a *reading* of Table 3.3 into a :class:`Plate`.
Table 3.3 and the text of §3.4 disagree:

=========== ============================================ ===========================================
grasp       Table 3.3 ("table")                           §3.4 text ("text")
=========== ============================================ ===========================================
surface     w = ∂w/∂x = 0 at x = ±a, free at y = ±b: CCFF  "simply supported": SSSS
three_point same as surface: CCFF                         "clamped along two edges, the remaining
                                                          edges free": CCFF
four_point  w = 0 at the corners, free edges: FFFF + 4 pts "simply supported at the corner points": same
=========== ============================================ ===========================================

(edges in the order x = 0, x = a, y = 0, y = b). The table's ±a is read as the plate's
half-width in a centred frame; the plate is the whole chip either way.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import InputError
from ..facts import THESIS_GRIPPERS as GRIPPERS
from .model import Plate, PlateSolution
from .series import levy
from .singular import QUANTITIES, RefinementStudy, refinement_study

GRASPS = GRIPPERS
READINGS = ("table", "text")
_EDGES = {("surface", "table"): "CCFF", ("surface", "text"): "SSSS",
          ("three_point", "table"): "CCFF", ("three_point", "text"): "CCFF",
          ("four_point", "table"): "FFFF", ("four_point", "text"): "FFFF"}
SUMMARY_KEYS = ("w_max", "Mx_max", "My_max", "Qx_max", "Qy_max", "Vx_max", "Vy_max",
                "corner_reaction")


def grasp_plate(grasp: str, reading: str = "table", **plate_kw) -> Plate:
    """The plate model of ``grasp`` under ``reading`` ('table' or 'text') of Table 3.3 / §3.4.

    ``plate_kw`` (a, b, t, E, nu, q) default to the thesis chip (see :class:`Plate`).
    """
    if grasp not in GRASPS:
        raise InputError(f"unknown grasp {grasp!r}; expected one of {GRASPS}", field="grasp")
    if reading not in READINGS:
        raise InputError(f"unknown reading {reading!r}; expected one of {READINGS}",
                         field="reading")
    base = Plate(**{**plate_kw, "edges": "SSSS", "points": ()})
    points = tuple(map(tuple, base.corners)) if grasp == "four_point" else ()
    return replace(base, edges=_EDGES[(grasp, reading)], points=points)


def choose_method(plate: Plate, method: str = "auto") -> str:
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
    """max |Q_n| over the four edge midpoints (SI, N/m): Qx at x = 0, a; Qy at y = 0, b.

    A finite number that exists for every layout here (the midpoints are far from corners).
    """
    p = sol.plate
    vals = [sol.at(0.0, p.b / 2, "Qx"), sol.at(p.a, p.b / 2, "Qx"),
            sol.at(p.a / 2, 0.0, "Qy"), sol.at(p.a / 2, p.b, "Qy")]
    return float(np.max(np.abs(vals)))


def analyse(plate: Plate, method: str = "auto", mesh: int = 16, n_terms: int = 200,
            radius: float | None = None) -> dict:
    """Solve ``plate`` and report dimensionless results.

    Series (Lévy) solutions are exact and never singular here. FEM solutions are computed on
    meshes ``mesh // 2`` and ``mesh``; a quantity whose maximum grows with refinement near a
    corner or point support (see :mod:`gam.plate.singular`) is reported as ``None`` and listed
    under ``singular``, with ``rates`` (p in max ∝ h^(−p)) and ``far`` (its maximum at distance ≥
    ``radius``, default t, from the singular points) as finite substitutes.

    Returns a dict with ``SUMMARY_KEYS`` (coefficients w D/(q a⁴), M/(q a²), Q/(q a), R/(q a²)),
    ``singular``, ``rates``, ``far``, ``edge_mid_shear`` (Q/(q a)), ``point_reactions``
    (R/(q a²)), ``equilibrium`` (total reaction / (q a b)), ``method`` and ``mesh``/``n_terms``.
    """
    method = choose_method(plate, method)
    if plate.q == 0:  # every coefficient divides by q
        raise InputError("q must be non-zero to form coefficients", field="q")
    if method == "series":
        sol = levy(plate, n_terms=n_terms)
        out = sol.summary()
        out.update(singular=[], rates={}, far={}, method="series", n_terms=n_terms)
    else:
        mesh = int(mesh)
        if mesh < 4:
            raise InputError(f"mesh density must be at least 4, got {mesh}", field="mesh")
        study = refinement_study(plate, meshes=(mesh // 2, mesh), radius=radius)
        sol = study.finest
        out = sol.summary()
        out.update(_singular_report(study))
        out.update(method="fem", mesh=mesh, n_dofs=sol.info["n_dofs"])
    out["edge_mid_shear"] = edge_midpoint_shear(sol) / plate.scale("Qx")
    out["point_reactions"] = [float(r) / plate.scale("R") for r in sol.point_reactions]
    out["equilibrium"] = sol.total_reaction / (plate.q * plate.a * plate.b)
    return out


def _singular_report(study: RefinementStudy) -> dict:
    p = study.plate
    out = {"singular": [], "rates": {}, "far": {}}
    for q in QUANTITIES:
        if q in study.singular:
            key = f"{q}_max"
            out[key] = None
            out["singular"].append(key)
            out["rates"][key] = study.rates[q]
            out["far"][key] = float(study.far_max[q][-1] / p.scale(q))
    out["far_radius_mm"] = study.radius * 1e3
    return out


def shear_table(reading: str = "text", meshes=(8, 16, 32), **plate_kw):
    """Table 3.4 recomputed for one reading: (DataFrame, {grasp: RefinementStudy}).

    Q is max(|Qx|, |Qy|). Columns: ``Q_max_coef`` (Q/(q a), NaN when singular), ``singular``,
    ``rate_p``, ``Q_far_coef`` (max at distance ≥ t from the singular points), ``Q_edge_mid_coef``
    (largest edge-midpoint normal shear), the same in N/mm for the plate's q, and the shear
    stress τ = 3Q/(2t) in kPa.
    """
    rows, studies = [], {}
    for grasp in GRASPS:
        plate = grasp_plate(grasp, reading, **plate_kw)
        st = refinement_study(plate, meshes=meshes)
        studies[grasp] = st
        sol = st.finest
        qa = plate.q * plate.a
        sing = any(n in st.singular for n in ("Qx", "Qy"))
        qmax = max(sol.max_abs("Qx"), sol.max_abs("Qy"))
        far = max(st.far_max["Qx"][-1], st.far_max["Qy"][-1])
        mid = edge_midpoint_shear(sol)
        rows.append({
            "grasp": grasp, "reading": reading, "edges": plate.edges,
            "point_supports": len(plate.points), "mesh": st.meshes[-1],
            "Q_max_coef": np.nan if sing else qmax / qa, "singular": sing,
            "rate_p": max(st.rates["Qx"], st.rates["Qy"]),
            "Q_mesh_max_coef": qmax / qa,
            "Q_far_coef": far / qa, "Q_edge_mid_coef": mid / qa,
            "far_radius_mm": st.radius * 1e3, "qa_N_per_mm": qa * 1e-3,
            "Q_max_N_per_mm": np.nan if sing else qmax * 1e-3,
            "Q_far_N_per_mm": far * 1e-3, "Q_edge_mid_N_per_mm": mid * 1e-3,
            "tau_far_kPa": 1.5 * far / plate.t * 1e-3,
            "tau_edge_mid_kPa": 1.5 * mid / plate.t * 1e-3,
        })
    import pandas as pd

    return pd.DataFrame(rows), studies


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
