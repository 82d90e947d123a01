"""Faithful ports of the thesis' own computations, kept apart from the corrected method.

The ports share only those building blocks of the corrected method that do what the listing
does (tilt rule, cone rays, skew matrix, Minkowski sum, ``unique … 'stable'``); everything the
corrected method changes (torque reference, signed ε, no jitter) is the listing's own here.

* :func:`listing_a1` — Listing A.1 (Appendix A.4, ``grasp_FC_Linf_vs_L1``), line by line:
  torques about the contacts' centroid, R = mean contact distance from it, L1 = union with the
  suction column (``unique … 'stable'``), Linf = Minkowski sum incl. the suction column, per
  3-D subspace ``convhulln`` then ε = min over facets of |distance of the facet plane to the
  origin|, and 0 when a subspace has fewer than 4 points. Its third subspace holds rows
  [5, 6, 3] = [Ty, Tz, Fz] although it is printed ``'FzTxTy'``; we keep the listing's labels.
* :func:`appendix_a2` — the 6×8 wrench matrix of Appendix A.2, from its stated parameters.
* :func:`listing_false_positive_example` — a grasp whose origin lies outside the hull while the
  listing reports a positive ε (it takes |distance|).

Known departures of the listing, reproduced on purpose:

* ``|distance|`` means the listing never reports a failed grasp (ε < 0); see
  :func:`listing_false_positive_example`.
* On a flat (lower-dimensional) subspace ``convhulln`` throws and the listing retries on
  ``P + 1e-12·randn(size(P))``. The retried hull is a sliver whose rim facets have essentially
  random orientation: when the flat set's plane/line contains the origin they pass (nearly)
  through it and the listing prints a tiny ε (~1e-12); when it does not (e.g. Linf FxFyFz at
  −90°, where every sum has the same Fz) it prints an arbitrary value between 0 and the
  distance to the plane. Either way the value changes from run to run instead of being 0. We port that branch with a
  seeded generator (``seed``), so our port is deterministic; MATLAB's is not. Which sets make
  qhull throw is decided by the same qhull library (``Qt``, MATLAB's ``convhulln`` default for
  3-D), so borderline-flat sets may differ from MATLAB's build.
* MATLAB's ``min`` skips NaN (degenerate triangle facets, zero normal); so does the port.
* Transcription note: line 26 reads ``r = t_pts(c,:) - cen`` with ``cen`` a column; taken
  literally, MATLAB's implicit expansion would make ``r`` a 3×3 matrix, which is not what
  Appendix A.2 describes. We port the evident intent ``r = t_pts(c,:)' - cen`` (a 3-vector).

Units: t_pts in m, F_norm in N, angle in rad; ε in N (torque rows are divided by R).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .contacts import friction_cone, tilted_normals
from .quality import epsilon
from .wrenches import contact_wrenches, reference_point, skew, torque_scale, wrench_set

# Listing A.1 lines 75–77 (MATLAB 1-based rows [1,2,3], [4,5,6], [5,6,3]).
LISTING_SUBSPACES = {"FxFyFz": (0, 1, 2), "TxTyTz": (3, 4, 5), "FzTxTy": (4, 5, 2)}
LISTING_JITTER = 1e-12  # listing line 89

# Stated parameters of Appendix A.2 (inputs, not results).
A2_POSITIONS = np.array([[2.2, 2.2, 0.25], [-2.2, 2.2, 0.25]]) * 1e-3  # m, top surface
A2_COM = np.zeros(3)                                                 # midplane centre of mass
A2_MU = 0.3
A2_N_RAYS = 4
A2_ANGLE = np.deg2rad(-90.0)
A2_F_NORM = -0.75  # N

# Stated parameters of Listing A.1 lines 9–16 (inputs, not results).
LISTING_T_PTS = np.array([[2.2, 2.2, 0.25], [-2.2, 2.2, 0.25],
                          [2.2, -2.2, 0.25], [-2.2, -2.2, 0.25]]) * 1e-3
LISTING_ANGLE = np.deg2rad(-90.0)
LISTING_MU = 0.3
LISTING_F_NORM = -0.75
LISTING_N_RAYS = 8


def _listing_primitives(t_pts, angle, mu, F_norm, n_rays):
    """Listing lines 18–55, vectorised over contacts (and a leading batch axis).

    The contact normals, tangents and cone rays (lines 26–51) are the corrected method's own
    building blocks, which follow the listing: :func:`gam.gws.contacts.tilted_normals` leaning
    towards the centroid, and :func:`gam.gws.contacts.friction_cone` with ``tol = 0`` — the
    listing's exact test ``|n_z| < 1`` for the tangent-frame fallback (line 34). What is the
    listing's own is kept here: torques about the centroid, R from it, and S(r) divided by R
    *before* it multiplies the force (lines 41–44, 52), as MATLAB does.

    Returns (..., n, 6, n_rays) primitive wrench blocks (``primitives{c}``).
    """

    t = np.asarray(t_pts, dtype=float)
    cen = t.mean(axis=-2)                                        # line 19
    r = t - cen[..., None, :]                                    # line 26 (see module note)
    R = torque_scale(t, cen)                                     # lines 20–21
    n1 = tilted_normals(t, cen, angle)                           # lines 27–33
    funit = friction_cone(n1, mu, n_rays, F_norm, tol=0.0)       # lines 34–51
    S = skew(r) / np.asarray(R)[..., None, None, None]           # lines 41–44: S/R first
    tau = np.einsum("...ij,...mj->...mi", S, funit)              # line 52, torque rows
    Wc = np.concatenate([funit, tau], axis=-1)                   # (..., n, m, 6)
    return np.swapaxes(Wc, -1, -2)                               # (..., n, 6, m)


def _assemble(prims, F_norm, norm):
    """Listing lines 57–72: prims (..., n, 6, m) → Wset (..., 6, M).

    L1: all columns then the suction column, de-duplicated ``unique … 'stable'`` for a single
    grasp (batched sets keep duplicates). Linf: Minkowski sum of the contacts' rays (every
    contact at full force) translated by the suction column — :func:`gam.gws.wrenches.wrench_set`
    with ``bounded=False``.
    """

    if norm not in ("L1", "Linf"):
        raise ValueError(f"norm must be 'L1' or 'Linf', got {norm!r}")
    prims = np.asarray(prims)
    return wrench_set([prims[..., c, :, :] for c in range(prims.shape[-3])], model=norm,
                      suction=F_norm, dedupe=(norm == "L1"), bounded=False)


def listing_a1_wrench_set(t_pts, angle=LISTING_ANGLE, mu=LISTING_MU, F_norm=LISTING_F_NORM,
                          n_rays=LISTING_N_RAYS, norm="L1") -> np.ndarray:
    """The listing's ``Wset`` (6, M) for contacts ``t_pts`` (n, 3) m; rows Fx..Tz (N)."""
    t = np.asarray(t_pts, dtype=float)
    if t.ndim != 2 or t.shape[1] != 3 or t.shape[0] < 1:
        raise ValueError(f"t_pts must be an n×3 array, got shape {t.shape}")
    return _assemble(_listing_primitives(t, angle, mu, F_norm, n_rays), F_norm, norm)


def _listing_simplices(P, rng_factory):
    """Listing lines 86–91: convhulln, or on failure the jittered retry. Returns (P, K)."""
    try:
        return P, ConvexHull(P, qhull_options="Qt").simplices                # line 87
    except QhullError:
        P = P + LISTING_JITTER * rng_factory().standard_normal(P.shape)      # line 89
        return P, ConvexHull(P, qhull_options="Qt").simplices                # line 90 (may throw)


def _facet_distances(tri):
    """Listing lines 92–97 for triangles tri (F, 3, 3): |n·v1|/‖n‖, NaN for degenerate ones."""
    nf = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.abs(np.einsum("fi,fi->f", nf, tri[:, 0])) / np.linalg.norm(nf, axis=1)


def _nanmin(d):
    d = d[~np.isnan(d)]                                          # MATLAB min omits NaN
    return float(d.min()) if d.size else float("nan")


def _listing_eps3(P, rng_factory):
    """Listing lines 84–101 for one subspace: P (M, 3) points."""
    if P.shape[0] < 4:                                           # lines 85, 99–100
        return 0.0
    P, K = _listing_simplices(P, rng_factory)
    return _nanmin(_facet_distances(P[K]))                       # line 98


class _LazyRng:
    """One generator per listing run (MATLAB's global randn stream), created on first use."""

    def __init__(self, seed):
        self.seed = seed
        self.rng = None

    def __call__(self):
        if self.rng is None:
            self.rng = np.random.default_rng(self.seed)
        return self.rng


def _listing_eps_all(W, seed):
    rng = _LazyRng(seed)
    return {name: _listing_eps3(np.ascontiguousarray(W[list(rows)].T), rng)
            for name, rows in LISTING_SUBSPACES.items()}


def listing_a1(t_pts=LISTING_T_PTS, angle=LISTING_ANGLE, mu=LISTING_MU, F_norm=LISTING_F_NORM,
               n_rays=LISTING_N_RAYS, norm="L1", seed=0) -> dict:
    """Listing A.1's three printed ε values (N), under its own labels.

    Parameters
    ----------
    t_pts : array_like
        (n, 3) contact positions, m.
    angle : float
        Tilt, rad (−90° = normals perpendicular to the face).
    mu : float
        Friction coefficient.
    F_norm : float
        Signed force, N (the listing: −0.75).
    n_rays : int
        Rays per cone.
    norm : {"L1", "Linf"}
        Wrench model.
    seed : int
        Seed of the 1e-12·randn jitter the listing applies when ``convhulln`` fails on a flat
        subspace (MATLAB's value there is random from run to run).

    Returns
    -------
    dict
        ``{"FxFyFz": ε, "TxTyTz": ε, "FzTxTy": ε}``, N; the last holds rows [Ty, Tz, Fz].
    """
    W = listing_a1_wrench_set(t_pts, angle, mu, F_norm, n_rays, norm)
    return _listing_eps_all(W, seed)


def _distinct_columns(Ws):
    """Number of distinct columns of each (6, M) set in Ws (B, 6, M), exact equality like
    MATLAB ``unique`` (−0 == 0, NaN never equal)."""
    eq = (Ws[:, :, :, None] == Ws[:, :, None, :]).all(axis=1)   # (B, M, M)
    dup = np.triu(eq, 1).any(axis=1)                             # equals an earlier column
    return Ws.shape[2] - dup.sum(axis=1)


def listing_a1_batch(t_pts, angle=LISTING_ANGLE, mu=LISTING_MU, F_norm=LISTING_F_NORM,
                     n_rays=LISTING_N_RAYS, norm="L1", seed=0) -> dict:
    """:func:`listing_a1` for B grasps at once: t_pts (B, n, 3) m; angle scalar or (B,) rad.

    Wrench sets and facet distances are computed for all grasps with NumPy; only the qhull
    calls run one by one. Result i equals ``listing_a1(t_pts[i], angle[i], ..., seed=seed)``
    exactly (each grasp restarts the seeded jitter stream). Returns a dict of (B,) arrays.
    """
    t = np.asarray(t_pts, dtype=float)
    if t.ndim != 3 or t.shape[2] != 3:
        raise ValueError(f"t_pts must be B×n×3, got shape {t.shape}")
    B = t.shape[0]
    ang = np.broadcast_to(np.asarray(angle, dtype=float), (B,))
    prims = _listing_primitives(t, ang[:, None], mu, F_norm, n_rays)   # (B, n, 6, m)
    Ws = _assemble(prims, F_norm, norm)                                  # (B, 6, M)
    # Duplicate columns never change a hull; only the L1 "< 4 points" rule needs the count.
    count = _distinct_columns(Ws) if norm == "L1" else np.full(B, Ws.shape[2])
    names = list(LISTING_SUBSPACES)
    tris, seg = [], np.zeros((B, len(names)), dtype=np.int64)
    for i in np.flatnonzero(count >= 4):
        rng = _LazyRng(seed)
        for j, rows in enumerate(LISTING_SUBSPACES.values()):
            P, K = _listing_simplices(np.ascontiguousarray(Ws[i, list(rows)].T), rng)
            tris.append(P[K])
            seg[i, j] = K.shape[0]
    eps = np.zeros((B, len(names)))
    if tris:
        d = _facet_distances(np.concatenate(tris))
        nan = np.isnan(d)
        d[nan] = np.inf
        flat = seg.ravel()
        used = flat > 0
        starts = np.r_[0, np.cumsum(flat[used])[:-1]]
        m = np.minimum.reduceat(d, starts)
        m[np.isinf(m) & np.minimum.reduceat(nan, starts).astype(bool)] = np.nan
        eps.ravel()[np.flatnonzero(used)] = m
    return {k: eps[:, j].copy() for j, k in enumerate(names)}


def appendix_a2(reference="com") -> np.ndarray:
    """Appendix A.2's 6×8 wrench matrix W, computed from its stated parameters.

    Two top-surface contacts (±2.2, 2.2, 0.25) mm, 4 rays, μ = 0.3, angle −90°,
    F = −0.75 N; torques about ``reference`` — ``"com"`` = midplane centre of mass (0, 0, 0),
    what A.2 states — or ``"centroid"`` = the contacts' centroid, what Listing A.1 does; R is
    the mean contact distance from that reference. Columns: contact then ray (θ = 0°, 90°,
    180°, 270°). Built with the corrected method's building blocks (gam.gws.contacts/wrenches).
    """

    p = A2_POSITIONS
    ref = reference_point(p, reference, com=A2_COM)
    n = tilted_normals(p, None, A2_ANGLE)
    f = friction_cone(n, A2_MU, A2_N_RAYS, A2_F_NORM)
    return contact_wrenches(f, p, ref, torque_scale(p, ref))


def listing_false_positive_example(norm="L1") -> dict:
    """A grasp where the listing prints ε > 0 although the origin lies outside the hull.

    ``norm="L1"``: the listing's own four corner contacts with the tilt sign flipped to +30°
    (normals lean up; every contact force and the suction column then push down, Fz < 0), so
    in FxFyFz the whole set lies below the origin. ``norm="Linf"``: the same contacts at −60°:
    every Minkowski sum has Fz = Σ f_z + F_norm > 0, again all on one side. (At the listing's
    −90° the Linf FxFyFz set is flat — every sum has the same Fz — so the listing's value there
    is the seeded-jitter artefact, and the signed ε is 0.)

    Returns
    -------
    dict with the listing inputs (t_pts m, angle rad, mu, F_norm N, n_rays, norm), the
    subspace name, the listing's wrench set ``W`` (6, M), the listing's printed value
    ``listing`` (N) and the signed ε of :func:`gam.gws.quality.epsilon` ``signed`` (N, < 0).
    """

    angle = np.deg2rad(30.0) if norm == "L1" else np.deg2rad(-60.0)
    args = dict(t_pts=LISTING_T_PTS.copy(), angle=float(angle), mu=LISTING_MU,
                F_norm=LISTING_F_NORM, n_rays=LISTING_N_RAYS, norm=norm)
    W = listing_a1_wrench_set(**args)
    listing = listing_a1(**args)["FxFyFz"]
    return dict(args, subspace="FxFyFz", W=W, listing=listing, signed=epsilon(W, "FxFyFz"))
