"""Resistance of a grasp to the pull test's actual load (beyond the thesis; §4.1).

§4.1's test: a pull on the right side of the chip, 2.5 mm from the centre of mass, while the
gripper holds the chip by suction. The thesis compares the measured peak with ε, the radius of
the largest ball in the listing's 'FzTxTy' subspace — a worst case over *all* directions, not the
test's. Here the question is asked directly.

Load wrench (chip frame, origin at the centre of mass, z up, gripper above the chip): a force
``P d`` applied at ``r_load``; per newton of pull

    w_load = [d ; r_load × d]        (N, N·m).

Default: d = −ẑ (pulling the chip out of the gripper, the out-of-plane direction the thesis
names: "vertical load", Fz and Ty), r_load = (+lever, 0, 0): Fz = −P and Ty = +lever·P, so the
torque is P × lever as in §4.1's quoted torques. The lab frame's "horizontal" is taken as
the chip normal (the gripper held sideways); ``direction`` and ``point`` are parameters.

Contact forces (the physical signs; the listing's columns are their negatives, −F_norm > 0):
contact i pushes with f_i = Σ_j λ_ij u_ij, λ_ij ≥ 0, u_ij the unit friction-cone rays about its
inward normal n_i (gam.gws.normals, the listing's tilt rule); the suction pulls the chip
towards the gripper with s ẑ, s ≥ 0, at ``suction_point`` (the listing's suction column has no
torque: it acts at the reference point, here the centre of mass). Bounds, as in the wrench-set
models: ``"L1"`` Σ_ij λ_ij + s ≤ F_b (the listing's union: one force budget), ``"Linf"``
Σ_j λ_ij ≤ F_b per contact and s ≤ F_b.

Linear program (scipy.optimize.linprog, HiGHS):

    maximise P  subject to  Σ_ij λ_ij w_ij + s w_s + P w_load = 0  (6 equilibrium rows),
                            bounds above, λ, s, P ≥ 0,

with w_ij = [u_ij ; (p_i − c) × u_ij], w_s = [ẑ ; (r_s − c) × ẑ]. Torques in N·m: equilibrium
does not depend on the listing's torque scale R.

:func:`directional_resistance` asks the same of the listing's own hull: how far along the
test's direction (in the listing's normalised coordinates, rows [Ty, Tz, Fz]) the hull extends,
compared with ε (the distance to its nearest facet) and the angle between the test's direction
and the facet normal that sets ε.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..facts import PULL_LEVER
from .contacts import force_rays
from .evaluate import listing_values, listing_wrench_set, normals
from .quality import epsilon, hull_quality, parse_axes
from .wrenches import torque_scale

Z = np.array([0.0, 0.0, 1.0])


def load_wrench(lever: float = PULL_LEVER, direction=(0.0, 0.0, -1.0), point=None,
                reference=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(6,) wrench of a unit pull: force along unit ``direction`` at ``point`` (m; default
    (lever, 0, 0)), torque about ``reference`` in N·m."""
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    r = np.array([lever, 0.0, 0.0]) if point is None else np.asarray(point, float)
    return np.concatenate([d, np.cross(r - np.asarray(reference, float), d)])


@dataclass(frozen=True)
class PullResistance:
    """Result of :func:`max_pull_force`.

    force : largest balanced pull P, N (0 if none; nan if the LP failed).
    torque : P × |lever arm component| = ‖r_load × d‖ P, N·m.
    contact_forces : (k, 3) contact forces at the optimum, N. suction : s, N.
    bound : "L1" or "Linf". status : linprog's message.
    """

    force: float
    torque: float
    contact_forces: np.ndarray
    suction: float
    bound: str
    status: str


def _rays(cfg) -> np.ndarray:
    """(k, m, 3) unit contact force rays (physical sign: along the inward normal)."""
    return force_rays(normals(cfg), cfg.contact_model, cfg.mu, cfg.n_rays, 1.0)


def max_pull_force(cfg, lever: float = PULL_LEVER, direction=(0.0, 0.0, -1.0), point=None,
                   bound: str = "L1", suction_point=(0.0, 0.0, 0.0),
                   com=(0.0, 0.0, 0.0)) -> PullResistance:
    """Largest pull the grasp ``cfg`` (gam.grasp.GraspConfig) balances; see the module text."""
    from scipy.optimize import linprog

    if bound not in ("L1", "Linf"):
        raise ValueError(f"bound must be 'L1' or 'Linf', not {bound!r}")
    c = np.asarray(com, float)
    u = _rays(cfg)                                            # (k, m, 3)
    k, m, _ = u.shape
    r = np.asarray(cfg.positions, float) - c
    cols = np.concatenate([u, np.cross(r[:, None, :], u)], axis=-1).reshape(k * m, 6).T
    blocks = [cols]
    if cfg.suction:
        blocks.append(np.concatenate([Z, np.cross(np.asarray(suction_point, float) - c, Z)])[:, None])
    w_load = load_wrench(lever, direction, point, c)
    A_eq = np.hstack(blocks + [w_load[:, None]])              # variables: λ (k·m), [s], P
    nv = A_eq.shape[1]
    ns = 1 if cfg.suction else 0
    Fb = float(cfg.force_bound)
    if bound == "L1":
        A_ub = np.ones((1, nv))
        A_ub[0, -1] = 0.0
        b_ub = [Fb]
    else:
        A_ub = np.zeros((k + ns, nv))
        for i in range(k):
            A_ub[i, i * m:(i + 1) * m] = 1.0
        if ns:
            A_ub[k, k * m] = 1.0
        b_ub = [Fb] * (k + ns)
    cost = np.zeros(nv)
    cost[-1] = -1.0
    # Torque rows are ~1e-3 of force rows; scale them to N (divide by a length: the lever, or
    # the grasp's size for a pull at the centre of mass) for HiGHS. Equilibrium is unchanged.
    ell = lever if lever > 0 else max(float(np.abs(r).max()), 1e-3)
    scale = np.array([1, 1, 1, 1 / ell, 1 / ell, 1 / ell])
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq * scale[:, None], b_eq=np.zeros(6),
                  bounds=[(0, None)] * nv, method="highs")
    if res.status != 0:
        nan = float("nan")
        return PullResistance(nan, nan, np.full((k, 3), nan), nan, bound, res.message)
    lam = res.x[:k * m].reshape(k, m)
    f = np.einsum("km,kmi->ki", lam, u)
    P = float(res.x[-1])
    arm = float(np.linalg.norm(w_load[3:]))
    return PullResistance(P, P * arm, f, float(res.x[k * m]) if ns else 0.0, bound, res.message)


def directional_extent(P, u) -> float:
    """Largest t with t·u/‖u‖ in conv(columns of P) (P (d, M)); −inf if the ray misses the hull.

    LP: maximise t s.t. P λ = t û, Σ λ = 1, λ ≥ 0 (t free).
    """
    from scipy.optimize import linprog

    P = np.asarray(P, float)
    d, M = P.shape
    uh = np.asarray(u, float) / np.linalg.norm(u)
    A_eq = np.vstack([np.hstack([P, -uh[:, None]]), np.r_[np.ones(M), 0.0][None, :]])
    b_eq = np.r_[np.zeros(d), 1.0]
    cost = np.r_[np.zeros(M), -1.0]
    res = linprog(cost, A_eq=A_eq, b_eq=b_eq, bounds=[(0, None)] * M + [(None, None)],
                  method="highs")
    return float(res.x[-1]) if res.status == 0 else float("-inf")


#: the listing's third subspace, printed 'FzTxTy', holds rows [Ty, Tz, Fz] (gam.gws.listing)
LISTING_FZTXTY = ("Ty", "Tz", "Fz")


def directional_resistance(cfg, lever: float = PULL_LEVER, direction=(0.0, 0.0, -1.0), point=None,
                           rows=LISTING_FZTXTY) -> dict:
    """The test's direction in the listing's own hull (Listing A.1 conventions).

    The listing's columns are −(contact wrenches), i.e. the disturbances the grasp resists,
    with torques about the contacts' centroid divided by R (mean contact distance). The test
    load per newton in those coordinates is v = [d ; (r_load − centroid) × d / R][rows].

    Returns dict: ``epsilon`` (listing ε of those rows, N), ``extent`` (how far the hull reaches
    along v̂, N), ``force`` = extent/‖v‖ (the pull that reaches the hull boundary, N),
    ``angle_deg`` between v̂ and the outward normal of the facet that sets ε, ``direction``
    v̂ and ``failure_direction`` (in ``rows`` order).
    """
    idx = list(parse_axes(list(rows)))
    pos = np.asarray(cfg.positions, float)
    W = listing_wrench_set(cfg)
    cen = pos.mean(axis=0)
    R = torque_scale(pos, cen)
    w = load_wrench(lever, direction, point, cen)
    v = np.concatenate([w[:3], w[3:] / R])[idx]
    q = hull_quality(W, list(rows))
    # The listing's ε is |distance| of the nearest facet plane (gam.gws.listing); equal to the signed
    # ε when the origin is inside, which :func:`hull_quality` reports.
    dists = np.abs(q.offsets)
    f = int(np.argmin(dists))
    normal = q.normals[f]
    ext = directional_extent(W[idx], v)
    vh = v / np.linalg.norm(v)
    return {"epsilon": float(dists[f]), "epsilon_signed": float(q.epsilon), "extent": ext,
            "force": ext / float(np.linalg.norm(v)),
            "angle_deg": float(np.degrees(np.arccos(np.clip(vh @ normal, -1, 1)))),
            "direction": vh, "failure_direction": normal, "rows": tuple(rows), "R": R}


def listing_epsilons(cfg, seed: int = 0) -> dict:
    """Table 4.1 candidates from the listing's hull (torques about the contacts' centroid / R):
    ``"listing_FzTxTy"`` — the listing's printed 'FzTxTy' value (rows [Ty, Tz, Fz], as Table 3.2),
    ``"rows_FzTxTy"`` — ε of the rows the label names (Fz, Tx, Ty). N."""
    W = listing_wrench_set(cfg)
    return {"listing_FzTxTy": listing_values(cfg, seed=seed)["FzTxTy"],
            "rows_FzTxTy": float(epsilon(W, ["Fz", "Tx", "Ty"]))}
