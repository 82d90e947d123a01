"""Tables for the chapter-3 notebooks (Appendix A.2, Table 3.2, the listing's blind spot).

Thin builders so that the notebooks hold no algorithm code. Reference values come from
``data/thesis_values`` through :mod:`gam.ledger`; nothing here knows a thesis result.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from . import listing
from .contacts import tangent_frame, tilted_normals
from .evaluate import LISTING_KEYS, listing_values
from .quality import WRENCH_AXES, origin_in_hull
from .wrenches import reference_point, torque_scale

ROW_NAMES = ("Fx", "Fy", "Fz", "Tx/R", "Ty/R", "Tz/R")


def matrix_long(W, prefix: str = "A2.W") -> pd.DataFrame:
    """A 6×M matrix as a long table: id (``{prefix}.r{i}c{j}``, 1-based), row, col, axis, value_N
    (rounded to 1e-12 N so that round-off zeros print as 0 and tables are byte-stable)."""
    W = np.asarray(W, dtype=float)
    return pd.DataFrame([dict(id=f"{prefix}.r{i + 1}c{j + 1}", row=i + 1, col=j + 1,
                              axis=ROW_NAMES[i], value_N=float(np.round(W[i, j], 12)) + 0.0)
                         for i in range(W.shape[0]) for j in range(W.shape[1])])


def compare_matrix(W, refs: pd.DataFrame, prefix: str = "A2.W") -> pd.DataFrame:
    """:func:`matrix_long` with the reference value of each entry and the absolute difference."""
    df = matrix_long(W, prefix)
    df["thesis_value_N"] = [float(refs.loc[i, "thesis_value"]) for i in df["id"]]
    df["abs_diff_N"] = (df["value_N"] - df["thesis_value_N"]).abs()
    return df


def a2_quantities() -> dict:
    """The intermediate numbers of Appendix A.2 steps 2 and 4, computed from its parameters:
    ``A2.R`` (mm), ``A2.r_xy_over_R``, ``A2.r_z_over_R``, ``A2.fprime_norm`` (‖n + μ t1‖)."""
    p = listing.A2_POSITIONS
    ref = reference_point(p, "com", com=listing.A2_COM)
    R = torque_scale(p, ref)
    r = p - ref
    n = tilted_normals(p, None, listing.A2_ANGLE)
    t1, _ = tangent_frame(n)
    return {"A2.R": 1e3 * R, "A2.r_xy_over_R": float(abs(r[0, 0]) / R),
            "A2.r_z_over_R": float(r[0, 2] / R),
            "A2.fprime_norm": float(np.linalg.norm(n[0] + listing.A2_MU * t1[0]))}


def table32(cfgs) -> pd.DataFrame:
    """The listing's three values (N) for each config, with its tilt and status."""
    rows = []
    for cfg in cfgs:
        lv = listing_values(cfg)
        rows.append(dict(grasp=cfg.name, status=cfg.status, tilt_deg=math.degrees(cfg.tilt),
                         mu=cfg.mu, n_rays=cfg.n_rays, n_contacts=cfg.k,
                         **{f"listing_{k}_N": lv[k] for k in LISTING_KEYS}))
    return pd.DataFrame(rows)


def false_positive_table() -> pd.DataFrame:
    """The listing's blind spot (gam.listing.listing_false_positive_example), L1 and Linf:
    the listing's printed value next to the signed ε, where the set lies in Fz, and an
    independent linear-programming test of whether the origin is in the hull at all."""
    rows = []
    for norm in ("L1", "Linf"):
        ex = listing.listing_false_positive_example(norm)
        W = ex["W"]
        rows.append(dict(model=norm, tilt_deg=math.degrees(ex["angle"]), subspace=ex["subspace"],
                         n_wrenches=W.shape[1], Fz_min_N=float(W[2].min()),
                         Fz_max_N=float(W[2].max()), listing_N=float(ex["listing"]),
                         signed_epsilon_N=float(ex["signed"]),
                         origin_in_hull_lp=origin_in_hull(W, ex["subspace"])))
    return pd.DataFrame(rows)


__all__ = ["matrix_long", "compare_matrix", "a2_quantities", "table32", "false_positive_table",
           "WRENCH_AXES"]
